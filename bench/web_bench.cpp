// SPDX-License-Identifier: GPL-3.0-or-later
// Speed of the retrieval web interface (salient/web): the software
// thumbnail rasteriser on a 20k-face star, and, over real HTTP against a
// shape database, GET /api/query latency per strategy and the first
// (decomposing) and cached thumbnail. Prints the table kept in
// docs/performance.md.
//
//   web_bench [--db DB] [--queries N] [--rotation table|accurate]
#include <algorithm>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
// Eigen before httplib.h, whose <resolv.h> defines a `_res` macro that
// breaks Eigen headers included after it.
#include <Eigen/Core>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include "bench/bench_support.h"
#include "salient/shapes/shapes.h"
#include "salient/web/server.h"
#include "salient/web/thumbnail.h"

namespace {

using namespace salient;
using bench::Clock;
using bench::seconds_since;

void thumbnail_table()
{
    shapes::StarOptions o;
    o.limb_count = 5;
    o.resolution = {.target_faces = 20'000};
    const mesh::TriangleMesh m = shapes::star(o).mesh;
    std::vector<std::int32_t> labels(m.face_count());
    for (std::size_t f = 0; f < labels.size(); ++f)
        labels[f] = static_cast<std::int32_t>(f % 6);
    std::printf("thumbnail of a %zu-face star (median of 20)\n",
                m.face_count());
    std::printf("%-8s %12s %12s %10s\n", "size", "render ms", "png ms",
                "png bytes");
    for (const int size : {96, 160, 320})
    {
        std::vector<double> render;
        std::vector<double> png;
        std::size_t bytes = 0;
        for (int rep = 0; rep < 20; ++rep)
        {
            const auto t0 = Clock::now();
            const web::Image img = web::render_thumbnail(
                m, labels, {.width = size, .height = size});
            render.push_back(seconds_since(t0));
            const auto t1 = Clock::now();
            bytes = web::encode_png(img).size();
            png.push_back(seconds_since(t1));
        }
        std::printf("%-8d %12.2f %12.2f %10zu\n", size,
                    1e3 * bench::median(render), 1e3 * bench::median(png),
                    bytes);
    }
}

double percentile(std::vector<double> v, double p)
{
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    const auto i =
        static_cast<std::size_t>(p * static_cast<double>(v.size() - 1));
    return v[i];
}

void http_table(const std::string& db, std::size_t queries,
                const std::string& rotation)
{
    web::ServerOptions opt;
    opt.port = 0;
    opt.threads = 2;
    web::Server server(db, opt);
    server.bind();
    std::thread thread([&] { server.listen(); });
    httplib::Client client("127.0.0.1", server.port());
    client.set_read_timeout(600, 0);

    const auto list = client.Get("/api/models");
    const nlohmann::json models = nlohmann::json::parse(list->body)["models"];
    std::vector<std::int64_t> ids;
    for (const auto& m : models)
        if (m["status"] == "indexed" && ids.size() < queries)
            ids.push_back(m["id"].get<std::int64_t>());
    std::printf(
        "\n%s: %zu models, index loaded in %.2f s; %zu queries by id, "
        "rotation %s, top 10, over HTTP\n",
        db.c_str(), models.size(), server.load_seconds(), ids.size(),
        rotation.c_str());
    // the first query builds the rotation tables once per process
    (void)client.Get("/api/query?id=" + std::to_string(ids.front()) +
                     "&strategy=relation&rotation=" + rotation);
    std::printf("%-12s %10s %10s %10s\n", "strategy", "median ms", "p90 ms",
                "max ms");
    for (const std::string strategy :
         {"relation", "protrusion", "combined", "d2", "combined-d2",
          "combined-d2-mu-ratio", "combined-d2-mu-ratio-spectrum"})
    {
        std::vector<double> t;
        for (const std::int64_t id : ids)
        {
            const auto t0 = Clock::now();
            const auto r = client.Get("/api/query?id=" + std::to_string(id) +
                                      "&strategy=" + strategy +
                                      "&rotation=" + rotation + "&top=10");
            t.push_back(seconds_since(t0));
            if (!r || r->status != 200)
                std::fprintf(stderr, "query %lld failed\n",
                             static_cast<long long>(id));
        }
        std::printf("%-12s %10.1f %10.1f %10.1f\n", strategy.c_str(),
                    1e3 * bench::median(t), 1e3 * percentile(t, 0.9),
                    1e3 * percentile(t, 1.0));
    }
    // thumbnails: the first one decomposes the model's file again
    std::vector<double> first;
    std::vector<double> cached;
    for (const std::int64_t id : ids)
    {
        const std::string url =
            "/api/models/" + std::to_string(id) + "/thumbnail.png";
        auto t0 = Clock::now();
        (void)client.Get(url);
        first.push_back(seconds_since(t0));
        t0 = Clock::now();
        (void)client.Get(url);
        cached.push_back(seconds_since(t0));
    }
    std::printf("%-12s %10.1f %10.1f %10.1f\n", "thumb first",
                1e3 * bench::median(first), 1e3 * percentile(first, 0.9),
                1e3 * percentile(first, 1.0));
    std::printf("%-12s %10.1f %10.1f %10.1f\n", "thumb cached",
                1e3 * bench::median(cached), 1e3 * percentile(cached, 0.9),
                1e3 * percentile(cached, 1.0));
    // the model view's geometry (decomposition cached by the thumbnails)
    std::vector<double> mesh_seconds;
    std::vector<double> bytes_per_face;
    for (const std::int64_t id : ids)
    {
        const auto t0 = Clock::now();
        const auto r =
            client.Get("/api/models/" + std::to_string(id) + "/mesh");
        mesh_seconds.push_back(seconds_since(t0));
        if (r && r->status == 200)
        {
            const auto faces =
                nlohmann::json::parse(r->body)["face_count"].get<double>();
            bytes_per_face.push_back(static_cast<double>(r->body.size()) /
                                     faces);
        }
    }
    std::printf(
        "%-12s %10.1f %10.1f %10.1f   (%.1f bytes per face)\n", "mesh json",
        1e3 * bench::median(mesh_seconds), 1e3 * percentile(mesh_seconds, 0.9),
        1e3 * percentile(mesh_seconds, 1.0), bench::median(bytes_per_face));
    server.stop();
    thread.join();
}

}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"Speed of the retrieval web interface"};
    std::string db;
    std::size_t queries = 20;
    std::string rotation = "table";
    app.add_option("--db", db, "Shape database for the HTTP measurements");
    app.add_option("--queries", queries, "Models queried")
        ->capture_default_str();
    app.add_option("--rotation", rotation, "table or accurate")
        ->capture_default_str();
    CLI11_PARSE(app, argc, argv);
    thumbnail_table();
    if (!db.empty())
        http_table(db, queries, rotation);
    return 0;
}
