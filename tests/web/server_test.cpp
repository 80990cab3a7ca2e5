// SPDX-License-Identifier: GPL-3.0-or-later
// The HTTP API of the retrieval user interface, over real HTTP
// (salient/web/server.h): the model list against the store, queries against
// `salient query --json`, thumbnails, the mesh endpoint, and every error
// status.
#include <png.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/run_program.h"
#include "salient/core/error.h"
#include "salient/retrieval/indexer.h"
#include "salient/retrieval/search.h"
#include "salient/retrieval/store.h"
#include "salient/web/query_json.h"
#include "web/web_fixture.h"

namespace salient::test {
namespace {

using nlohmann::json;

// The timing fields differ from run to run; everything else must not.
json without_times(json j)
{
    j.erase("load_seconds");
    j.erase("query_seconds");
    return j;
}

struct Rgba
{
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> pixels;
};

Rgba decode_png(const std::string& bytes)
{
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    Rgba out;
    if (png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()) ==
        0)
        return out;
    image.format = PNG_FORMAT_RGBA;
    out.pixels.resize(PNG_IMAGE_SIZE(image));
    if (png_image_finish_read(&image, nullptr, out.pixels.data(), 0, nullptr) ==
        0)
    {
        png_image_free(&image);
        out.pixels.clear();
        return out;
    }
    out.width = static_cast<int>(image.width);
    out.height = static_cast<int>(image.height);
    return out;
}

TEST(WebServer, ListsTheModelsOfTheStore)
{
    WebEnvironment& env = WebEnvironment::get();
    const auto r = env.client()->Get("/api/models");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
    const json j = body_json(r);
    const retrieval::ShapeStore store(env.database(),
                                      retrieval::StoreMode::ReadOnly);
    const std::vector<retrieval::ModelRecord> models =
        store.load_all(retrieval::LoadParts::WithoutArrays);
    ASSERT_EQ(j["count"], models.size());
    ASSERT_EQ(j["models"].size(), models.size());
    // the strategies a query may name, in the library's order, and the
    // default of a query that names none
    const auto strategies = retrieval::all_strategies();
    ASSERT_EQ(j["strategies"].size(), strategies.size());
    for (std::size_t i = 0; i < strategies.size(); ++i)
    {
        EXPECT_EQ(j["strategies"][i]["name"],
                  retrieval::to_string(strategies[i]));
        EXPECT_EQ(j["strategies"][i]["description"],
                  retrieval::describe(strategies[i]));
    }
    EXPECT_EQ(j["default_strategy"], web::QueryParameters{}.strategy);
    EXPECT_EQ(j["indexed"], models.size() - 1) << "broken.off failed";
    for (std::size_t i = 0; i < models.size(); ++i)
    {
        const json& m = j["models"][i];
        EXPECT_EQ(m["id"], models[i].id);
        EXPECT_EQ(m["path"], models[i].path);
        EXPECT_EQ(m["face_count"], models[i].face_count);
        EXPECT_EQ(m["part_count"], models[i].parts.size());
        EXPECT_EQ(m["sphere_path"], models[i].sphere_path);
        const bool is_failed =
            models[i].status == retrieval::ModelStatus::Failed;
        EXPECT_EQ(m["status"], is_failed ? "failed" : "indexed");
        if (is_failed)
        {
            EXPECT_EQ(m["failure"], models[i].failure);
            EXPECT_FALSE(models[i].failure.empty());
        }
        else
            EXPECT_TRUE(m["failure"].is_null());
        if (models[i].label)
            EXPECT_EQ(m["label"], *models[i].label);
        else
            EXPECT_TRUE(m["label"].is_null());
    }
}

TEST(WebServer, DescribesOneModelWithItsPartSalience)
{
    WebEnvironment& env = WebEnvironment::get();
    const std::int64_t id = env.id_of("star3.off");
    const json j =
        body_json(env.client()->Get("/api/models/" + std::to_string(id)));
    const retrieval::ShapeStore store(env.database(),
                                      retrieval::StoreMode::ReadOnly);
    const auto m = store.load(id, retrieval::LoadParts::WithoutArrays);
    ASSERT_TRUE(m.has_value());
    ASSERT_EQ(j["parts"].size(), m->parts.size());
    EXPECT_GE(m->parts.size(), 4U) << "a body and three limbs";
    for (std::size_t i = 0; i < m->parts.size(); ++i)
    {
        const json& p = j["parts"][i];
        EXPECT_EQ(p["is_body"], m->parts[i].is_body);
        EXPECT_EQ(p["face_count"], m->parts[i].face_count);
        EXPECT_DOUBLE_EQ(p["protrusion"].get<double>(), m->parts[i].protrusion);
        EXPECT_DOUBLE_EQ(p["boundary_strength"].get<double>(),
                         m->parts[i].boundary_strength);
        EXPECT_DOUBLE_EQ(p["relative_size"].get<double>(),
                         m->parts[i].relative_size);
        EXPECT_EQ(p["colour"].get<std::string>().size(), 7U);
    }
    EXPECT_EQ(j["label"], "Three");
}

TEST(WebServer, QueryByIdAnswersWhatTheCommandLinePrints)
{
    WebEnvironment& env = WebEnvironment::get();
    const std::int64_t id = env.id_of("star3.off");
    const auto r = env.client()->Get(
        "/api/query?id=" + std::to_string(id) +
        "&strategy=relation&rotation=accurate&top=4&refine=3");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    const json served = body_json(r);
    EXPECT_EQ(served["schema"], "salient.query/1");
    ASSERT_EQ(served["results"].size(), 4U);
    // the turned copy of the query is the same shape: it comes first
    EXPECT_EQ(served["results"][0]["id"], env.id_of("star3_turned.off"))
        << served.dump(2);
    for (std::size_t i = 1; i < served["results"].size(); ++i)
        EXPECT_GE(served["results"][i - 1]["score"].get<double>(),
                  served["results"][i]["score"].get<double>());

    // the program itself, on the same database
    const ProgramResult cli =
        run_salient({"query", "--id", std::to_string(id), "--db",
                     env.database(), "--strategy", "relation", "--rotation",
                     "accurate", "--top", "4", "--refine", "3", "--json"});
    ASSERT_EQ(cli.exit_code, 0) << cli.err;
    EXPECT_EQ(without_times(served), without_times(json::parse(cli.out)));

    // and the library path the program takes, dumped as it dumps it
    const retrieval::ShapeStore store(env.database(),
                                      retrieval::StoreMode::ReadOnly);
    const retrieval::DescribeOptions settings = retrieval::read_settings(store);
    const retrieval::SearchIndex index = retrieval::SearchIndex::from_store(
        store, settings.spread, settings.anchor, settings.include_body);
    const web::QueryParameters p{
        .strategy = "relation", .rotation = "accurate", .top = 4, .refine = 3};
    const auto entry = web::find_entry(index, id);
    ASSERT_TRUE(entry.has_value());
    const web::QueryOutcome outcome =
        web::query_by_entry(index, *entry, p.search_options());
    json direct = web::query_json(p, env.database(), index, outcome,
                                  served["load_seconds"].get<double>(),
                                  served["query_seconds"].get<double>());
    EXPECT_EQ(direct.dump(2), served.dump(2));
    EXPECT_TRUE(served["rerank"].is_null());
}

// Slow under the sanitizers (the hybrid search builds the n = 8
// correspondence tables): the suite name ends in Slow so that the
// sanitizer pass skips it; Release runs it.
TEST(WebServerSlow, HybridQueryAnswersWhatTheCommandLinePrints)
{
    WebEnvironment& env = WebEnvironment::get();
    const std::int64_t id = env.id_of("star3.off");
    // the tables' best 3 ranked again accurately: the same answer from
    // the server and the program
    const auto h =
        env.client()->Get("/api/query?id=" + std::to_string(id) +
                          "&strategy=relation&rotation=hybrid&rerank=3&top=4");
    ASSERT_TRUE(h);
    ASSERT_EQ(h->status, 200) << h->body;
    const json hybrid = body_json(h);
    EXPECT_EQ(hybrid["rotation"], "hybrid");
    EXPECT_EQ(hybrid["rerank"], 3);
    EXPECT_EQ(hybrid["results"][0]["id"], env.id_of("star3_turned.off"));
    const ProgramResult hybrid_cli =
        run_salient({"query", "--id", std::to_string(id), "--db",
                     env.database(), "--strategy", "relation", "--rotation",
                     "hybrid", "--rerank", "3", "--top", "4", "--json"});
    ASSERT_EQ(hybrid_cli.exit_code, 0) << hybrid_cli.err;
    EXPECT_EQ(without_times(hybrid),
              without_times(json::parse(hybrid_cli.out)));
}

TEST(WebServer, QueryByUploadedMesh)
{
    // one upload: describing it is most of the test's time under the
    // sanitizers
    WebEnvironment& env = WebEnvironment::get();
    const auto r = env.client()->Post(
        "/api/query?name=query&format=off&strategy=relation&rotation=accurate&"
        "top=3",
        star_off(4, 600), "application/octet-stream");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    const json j = body_json(r);
    EXPECT_EQ(j["schema"], "salient.query/1");
    EXPECT_EQ(j["query"]["path"], "query.off")
        << "the format parameter names the extension";
    EXPECT_GE(j["query"]["parts"].get<int>(), 5) << "a body and four limbs";
    ASSERT_EQ(j["results"].size(), 3U);
    EXPECT_EQ(j["candidates"], 7) << "every indexed model";
    // a 4-limb star comes first: star4.off, or changed.off as indexed
    const json& first = j["results"][0];
    EXPECT_TRUE(first["label"] == "Four" ||
                first["id"] == env.id_of("changed.off"))
        << j.dump(2);

    // the server keeps the description: its key repeats the query from a
    // link, with the same answer
    ASSERT_TRUE(j["query"]["upload"].is_string()) << j.dump(2);
    const std::string key = j["query"]["upload"];
    EXPECT_EQ(key.size(), 32U);
    EXPECT_EQ(key.find_first_not_of("0123456789abcdef"), std::string::npos);
    const auto again =
        env.client()->Get("/api/query?upload=" + key +
                          "&strategy=relation&rotation=accurate&top=3");
    ASSERT_TRUE(again);
    ASSERT_EQ(again->status, 200) << again->body;
    const json k = body_json(again);
    EXPECT_EQ(k["query"]["upload"], key);
    EXPECT_EQ(k["query"]["parts"], j["query"]["parts"]);
    EXPECT_EQ(k["results"], j["results"]);
    // other options on the same upload
    const auto other = env.client()->Get("/api/query?upload=" + key +
                                         "&strategy=d2-mu-ratio&top=2");
    ASSERT_TRUE(other);
    ASSERT_EQ(other->status, 200) << other->body;
    EXPECT_EQ(body_json(other)["results"].size(), 2U);
    // the same bytes again: the same key, described once
    const auto twice = env.client()->Post(
        "/api/query?name=again.off&strategy=relation&rotation=accurate&top=3",
        star_off(4, 600), "application/octet-stream");
    ASSERT_TRUE(twice);
    ASSERT_EQ(twice->status, 200) << twice->body;
    const json t = body_json(twice);
    EXPECT_EQ(t["query"]["upload"], key);
    EXPECT_EQ(t["query"]["path"], "again.off") << "this request's name";
    EXPECT_EQ(t["results"], j["results"]);
}

TEST(WebServerSlow, UploadsBeyondTheCacheAreForgottenOldestFirst)
{
    WebEnvironment& env = WebEnvironment::get();
    web::ServerOptions opt;
    opt.port = 0;
    opt.cached_uploads = 1;
    web::Server server(env.database(), opt);
    const int port = server.bind();
    std::thread serving([&] { server.listen(); });
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(600, 0);
    const auto upload = [&](int limbs) {
        const auto r = c.Post("/api/query?format=off&strategy=d2&top=1",
                              star_off(limbs, 600), "application/octet-stream");
        EXPECT_TRUE(r && r->status == 200) << (r ? r->body : "no answer");
        return r ? body_json(r)["query"]["upload"].get<std::string>()
                 : std::string();
    };
    const std::string first = upload(3);
    const std::string second = upload(5);
    EXPECT_NE(first, second);
    const auto gone = c.Get("/api/query?upload=" + first);
    const auto kept = c.Get("/api/query?upload=" + second + "&strategy=d2");
    server.stop();
    serving.join();
    ASSERT_TRUE(gone);
    EXPECT_EQ(gone->status, 404);
    EXPECT_NE(gone->body.find("upload the mesh again"), std::string::npos)
        << gone->body;
    ASSERT_TRUE(kept);
    EXPECT_EQ(kept->status, 200) << kept->body;
}

TEST(WebServer, ThumbnailOfASphereIsACentredDisc)
{
    WebEnvironment& env = WebEnvironment::get();
    const std::int64_t id = env.id_of("sphere.off");
    const auto r = env.client()->Get("/api/models/" + std::to_string(id) +
                                     "/thumbnail.png?size=96");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "image/png");
    const Rgba img = decode_png(r->body);
    ASSERT_EQ(img.width, 96);
    ASSERT_EQ(img.height, 96);
    double count = 0.0;
    double sx = 0.0;
    double sy = 0.0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            if (img.pixels[static_cast<std::size_t>(4 * (y * img.width + x) +
                                                    3)] != 0)
            {
                count += 1.0;
                sx += x + 0.5;
                sy += y + 0.5;
            }
    // a sphere seen from any side is a disc of its radius: kThumbnailFill
    // of the half-edge (the polygonised sphere is a little inside it)
    const double r_px = 0.92 * 48.0;
    const double disc = std::numbers::pi * r_px * r_px;
    EXPECT_NEAR(count, disc, 0.06 * disc);
    EXPECT_NEAR(sx / count, 48.0, 1.0);
    EXPECT_NEAR(sy / count, 48.0, 1.0);
    // the second answer comes from the cache, byte for byte
    const auto again = env.client()->Get("/api/models/" + std::to_string(id) +
                                         "/thumbnail.png?size=96");
    ASSERT_TRUE(again);
    EXPECT_EQ(again->body, r->body);
    // other sizes
    const auto wide = env.client()->Get("/api/models/" + std::to_string(id) +
                                        "/thumbnail.png?width=64&height=32");
    ASSERT_TRUE(wide);
    const Rgba w = decode_png(wide->body);
    EXPECT_EQ(w.width, 64);
    EXPECT_EQ(w.height, 32);
}

TEST(WebServer, SimultaneousFirstRequestsForAModelAllGetIt)
{
    // the first requests for a model wait for one decomposition of it and
    // all get the same answer
    WebEnvironment& env = WebEnvironment::get();
    const std::string path =
        "/api/models/" + std::to_string(env.id_of("star2.off")) + "/mesh";
    constexpr int kClients = 4;
    std::vector<std::string> bodies(kClients);
    std::vector<int> statuses(kClients, 0);
    std::vector<std::thread> threads;
    for (int i = 0; i < kClients; ++i)
        threads.emplace_back([&, i] {
            const auto r = env.client()->Get(path);
            if (r)
            {
                statuses[static_cast<std::size_t>(i)] = r->status;
                bodies[static_cast<std::size_t>(i)] = r->body;
            }
        });
    for (std::thread& t : threads)
        t.join();
    for (int i = 0; i < kClients; ++i)
    {
        EXPECT_EQ(statuses[static_cast<std::size_t>(i)], 200) << "client " << i;
        EXPECT_EQ(bodies[static_cast<std::size_t>(i)], bodies[0])
            << "client " << i;
    }
    EXPECT_NE(bodies[0].find("\"parts\""), std::string::npos) << bodies[0];
}

TEST(WebServer, MeshEndpointCarriesFacesAndTheirParts)
{
    WebEnvironment& env = WebEnvironment::get();
    const std::int64_t id = env.id_of("star4.off");
    const json j = body_json(
        env.client()->Get("/api/models/" + std::to_string(id) + "/mesh"));
    const retrieval::ShapeStore store(env.database(),
                                      retrieval::StoreMode::ReadOnly);
    const auto m = store.load(id, retrieval::LoadParts::WithoutArrays);
    ASSERT_TRUE(m.has_value());
    ASSERT_EQ(j["face_count"], m->face_count);
    ASSERT_EQ(j["triangles"].size(), 3 * m->face_count);
    ASSERT_EQ(j["positions"].size(), 3 * m->vertex_count);
    ASSERT_EQ(j["parts"].size(), m->face_count);
    ASSERT_EQ(j["part_colours"].size(), m->parts.size());
    // every face's part, counted, gives the stored parts' face counts
    std::vector<std::uint32_t> faces_per_part(m->parts.size(), 0);
    for (const json& label : j["parts"])
    {
        const int l = label.get<int>();
        ASSERT_GE(l, 0);
        ASSERT_LT(static_cast<std::size_t>(l), m->parts.size());
        ++faces_per_part[static_cast<std::size_t>(l)];
    }
    for (std::size_t i = 0; i < m->parts.size(); ++i)
        EXPECT_EQ(faces_per_part[i], m->parts[i].face_count) << "part " << i;
    // positions on the unit bounding sphere
    double largest = 0.0;
    for (std::size_t v = 0; v < m->vertex_count; ++v)
        largest = std::max(largest,
                           std::hypot(j["positions"][3 * v].get<double>(),
                                      j["positions"][3 * v + 1].get<double>(),
                                      j["positions"][3 * v + 2].get<double>()));
    EXPECT_NEAR(largest, 1.0, 1e-4);
}

TEST(WebServer, ServesTheEmbeddedPages)
{
    WebEnvironment& env = WebEnvironment::get();
    for (const auto& [path, type] :
         std::map<std::string, std::string>{{"/", "text/html"},
                                            {"/index.html", "text/html"},
                                            {"/app.js", "text/javascript"},
                                            {"/style.css", "text/css"}})
    {
        const auto r = env.client()->Get(path);
        ASSERT_TRUE(r) << path;
        EXPECT_EQ(r->status, 200) << path;
        EXPECT_EQ(r->get_header_value("Content-Type").rfind(type, 0), 0U)
            << path;
        EXPECT_GT(r->body.size(), 500U) << path;
    }
    EXPECT_NE(env.client()->Get("/")->body.find("thumbnail-view"),
              std::string::npos);
}

// status and the error message's gist of one request
void expect_error(const httplib::Result& r, int status, const std::string& gist,
                  const std::string& what)
{
    ASSERT_TRUE(r) << what;
    EXPECT_EQ(r->status, status) << what << ": " << r->body;
    const json j = body_json(r);
    ASSERT_TRUE(j.is_object()) << what;
    ASSERT_TRUE(j.contains("error")) << what << ": " << r->body;
    EXPECT_NE(j["error"].get<std::string>().find(gist), std::string::npos)
        << what << ": " << j["error"];
}

TEST(WebServer, AnswersEveryErrorWithItsStatus)
{
    WebEnvironment& env = WebEnvironment::get();
    const auto c = env.client();
    const std::string star3 = std::to_string(env.id_of("star3.off"));

    // 400: bad parameters
    expect_error(c->Get("/api/query?id=" + star3 + "&strategy=best"), 400,
                 "unknown strategy 'best'", "bad strategy");
    expect_error(c->Get("/api/query?id=" + star3 + "&rotation=spin"), 400,
                 "unknown rotation search", "bad rotation");
    expect_error(c->Get("/api/query?id=" + star3 + "&rotation=hybrid&rerank=0"),
                 400, "rerank", "rerank 0");
    expect_error(c->Get("/api/query?id=" + star3 + "&top=0"), 400, "top",
                 "top 0");
    expect_error(c->Get("/api/query?id=" + star3 + "&top=ten"), 400, "top",
                 "top not a number");
    expect_error(c->Get("/api/query?id=" + star3 + "&refine=-1"), 400, "refine",
                 "negative refine");
    expect_error(c->Get("/api/query?id=" + star3 + "&mirror=maybe"), 400,
                 "mirror", "bad mirror");
    expect_error(c->Get("/api/query?id=" + star3 + "&d2_weight=2"), 400, "d2",
                 "d2 weight out of range");
    expect_error(c->Get("/api/query"), 400, "missing id", "no id");
    expect_error(c->Get("/api/query?id=x1"), 400, "id", "id not a number");
    expect_error(c->Get("/api/models/abc"), 400, "model id", "id text");
    expect_error(c->Get("/api/query?upload=xyz"), 400, "hexadecimal",
                 "malformed upload key");
    expect_error(c->Get("/api/query?upload=" + std::string(32, '0')), 404,
                 "is not held by this server", "unknown upload key");
    expect_error(c->Get("/api/models/" + star3 + "/thumbnail.png?size=4"), 400,
                 "size", "tiny thumbnail");
    expect_error(c->Post("/api/query?rotation=accurate", star_off(2, 1000),
                         "application/octet-stream"),
                 400, "format", "upload without a format");
    expect_error(c->Post("/api/query?format=dwg", star_off(2, 1000),
                         "application/octet-stream"),
                 400, "format 'dwg'", "unknown format");
    expect_error(
        c->Post("/api/query?format=off", "", "application/octet-stream"), 400,
        "empty body", "empty upload");

    // 404: unknown ids and routes
    expect_error(c->Get("/api/models/987654"), 404, "no model with id",
                 "unknown model");
    expect_error(c->Get("/api/models/987654/mesh"), 404, "no model",
                 "unknown model mesh");
    expect_error(c->Get("/api/query?id=987654"), 404, "no indexed model",
                 "unknown query id");
    expect_error(c->Get("/api/nothing"), 404, "no such endpoint",
                 "unknown endpoint");
    expect_error(c->Get("/favicon.ico"), 404, "no such page", "unknown page");
    expect_error(c->Delete("/api/models"), 404, "not found", "wrong method");
    // a failed model is listed but cannot be queried
    expect_error(
        c->Get("/api/query?id=" + std::to_string(env.id_of("broken.off"))), 404,
        "no indexed model", "failed model as query");

    // 413: over the upload limit
    expect_error(c->Post("/api/query?format=off",
                         std::string(WebEnvironment::kMaxUploadBytes + 1, ' '),
                         "application/octet-stream"),
                 413, "too large", "oversized upload");
    expect_error(c->Post("/api/query?format=off",
                         "OFF\n3 600000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                         "application/octet-stream"),
                 413, "max_faces", "more faces than an upload may have");

    // 422: bytes that are no mesh, a mesh that cannot be described, a model
    // that failed to index
    expect_error(c->Post("/api/query?format=off",
                         std::string("\x7f"
                                     "ELF\x02\x01\x01\0\0\0",
                                     10),
                         "application/octet-stream"),
                 422, "upload.off", "garbage upload");
    expect_error(c->Post("/api/query?format=ply&name=x.ply",
                         "ply\nformat ascii 1.0\nend_header\n",
                         "application/octet-stream"),
                 422, "x.ply", "empty PLY");
    expect_error(
        c->Get("/api/models/" + std::to_string(env.id_of("broken.off")) +
               "/thumbnail.png"),
        422, "was not indexed", "thumbnail of a failed model");

    // 410 and 409: the file is gone, or no longer what was indexed
    const std::string moved = std::to_string(env.id_of("moved.off"));
    expect_error(c->Get("/api/models/" + moved + "/mesh"), 410, "gone",
                 "moved file, mesh");
    expect_error(c->Get("/api/models/" + moved + "/thumbnail.png"), 410, "gone",
                 "moved file, thumbnail");
    const std::string changed = std::to_string(env.id_of("changed.off"));
    expect_error(c->Get("/api/models/" + changed + "/mesh"), 409,
                 "content hash", "changed file");
    // the stored description is still served: it is the database's
    EXPECT_EQ(c->Get("/api/models/" + moved)->status, 200);
}

TEST(WebServer, NoPathReachesBeyondTheEmbeddedFiles)
{
    WebEnvironment& env = WebEnvironment::get();
    const auto c = env.client();
    for (const std::string path :
         {"/../../../../etc/passwd", "/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
          "/..%2f..%2f..%2fetc%2fpasswd", "/style.css/../../../etc/passwd",
          "//etc/passwd", "/web/../CMakeLists.txt", "/index.html%00.png",
          "/api/models/..%2f..%2fetc%2fpasswd/mesh",
          "/api/models/1/../../../etc/passwd", "/.%2e/.%2e/etc/shadow",
          "/%252e%252e/etc/passwd", "/\\..\\..\\etc\\passwd"})
    {
        const auto r = c->Get(path);
        ASSERT_TRUE(r) << path;
        EXPECT_TRUE(r->status == 400 || r->status == 404)
            << path << ": " << r->status;
        EXPECT_EQ(r->body.find("root:"), std::string::npos) << path;
        const json j = body_json(r);
        EXPECT_TRUE(j.is_object() && j.contains("error")) << path;
    }
}

TEST(WebServer, ASecondServerCannotTakeAPortInUse)
{
    WebEnvironment& env = WebEnvironment::get();
    web::ServerOptions opt;
    opt.port = env.port();
    web::Server second(env.database(), opt);
    EXPECT_THROW((void)second.bind(), IoError);
    EXPECT_EQ(env.client()->Get("/api/models")->status, 200);
    EXPECT_THROW(web::Server(env.dir() / "no-such.db", opt), StoreError);
    opt.threads = 0;
    EXPECT_THROW(web::Server(env.database(), opt), InvalidOptions);
}

}  // namespace
}  // namespace salient::test
