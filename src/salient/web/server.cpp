// SPDX-License-Identifier: GPL-3.0-or-later
// The HTTP routes of the retrieval user interface (server.h): thin
// handlers that parse the request, call the library and serialise the
// answer; every error leaves as {"error": "..."} with a status code.
#include "salient/web/server.h"

#include <sys/socket.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <limits>
#include <list>
#include <map>
#include <mutex>
#include <new>
#include <optional>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <utility>
#include <vector>

// Eigen first: httplib.h pulls in <resolv.h>, whose `_res` macro breaks
// Eigen headers included after it.
#include <Eigen/Core>
#include <httplib.h>

#include <nlohmann/json.hpp>

#include "salient/core/clock.h"
#include "salient/core/error.h"
#include "salient/decompose/decomposition.h"
#include "salient/mesh/io.h"
#include "salient/retrieval/indexer.h"
#include "salient/retrieval/search.h"
#include "salient/retrieval/store.h"
#include "salient/web/assets.h"
#include "salient/web/query_json.h"
#include "salient/web/thumbnail.h"

namespace salient::web {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace salient::retrieval;

constexpr int kBadRequest = 400;
// An upload's key: 28 hex digits of its bytes' hash, then 4 naming the
// format it was read as (the same bytes read otherwise are another mesh).
constexpr std::size_t kUploadKeyLength = 32;
constexpr int kNotFound = 404;
constexpr int kConflict = 409;
constexpr int kGone = 410;
constexpr int kPayloadTooLarge = 413;
constexpr int kUnprocessable = 422;
constexpr int kInternal = 500;
// Positions in the mesh endpoint are on the unit bounding sphere, rounded
// to this step: 1e-5 of the radius is far below a pixel of any view and
// keeps the JSON short.
constexpr double kPositionStep = 1e-5;

// An answer other than 200, raised inside a handler.
class HttpError : public std::runtime_error
{
public:
    HttpError(int status, const std::string& message)
        : std::runtime_error(message), status_(status)
    {}
    [[nodiscard]] int status() const { return status_; }

private:
    int status_;
};

void send_json(httplib::Response& res, int status, const json& body)
{
    res.status = status;
    res.set_header("Cache-Control", "no-store");
    // replace invalid UTF-8 (a file name, an upload's name) rather than throw
    res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace),
                    "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& what)
{
    send_json(res, status, json{{"error", what}});
}

std::string_view status_text(int status)
{
    switch (status)
    {
        case kBadRequest:
            return "bad request";
        case kNotFound:
            return "not found";
        case 405:
            return "method not allowed";
        case kPayloadTooLarge:
            return "request body too large";
        case 414:
            return "URI too long";
        default:
            return status >= kInternal ? "internal error" : "request refused";
    }
}

// Runs a handler and turns every exception into a JSON error: nothing
// escapes to httplib, whose own answer would not be JSON.
template <class F>
void guarded(httplib::Response& res, F&& handler)
{
    try
    {
        handler();
    }
    catch (const HttpError& e)
    {
        send_error(res, e.status(), e.what());
    }
    catch (const InvalidOptions& e)
    {
        send_error(res, kBadRequest, e.what());
    }
    catch (const InputError& e)
    {
        send_error(res, kUnprocessable, e.what());
    }
    catch (const std::bad_alloc&)
    {
        send_error(res, kInternal, "out of memory");
    }
    catch (const std::exception& e)
    {
        send_error(res, kInternal, e.what());
    }
}

// A whole decimal integer in [lo, hi], or a 400 naming the parameter.
template <class T>
T parse_integer(std::string_view name, std::string_view text, T lo, T hi)
{
    T value{};
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, value);
    if (text.empty() || ec != std::errc{} || ptr != end || value < lo ||
        value > hi)
        throw HttpError(kBadRequest,
                        std::string(name) + " '" + std::string(text) +
                            "' is not an integer in [" + std::to_string(lo) +
                            ", " + std::to_string(hi) + "]");
    return value;
}

double parse_number(std::string_view name, std::string_view text)
{
    double value = 0.0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, value);
    if (text.empty() || ec != std::errc{} || ptr != end ||
        !std::isfinite(value))
        throw HttpError(
            kBadRequest,
            std::string(name) + " '" + std::string(text) + "' is not a number");
    return value;
}

bool parse_flag(std::string_view name, std::string_view text)
{
    if (text == "1" || text == "true" || text == "yes" || text == "include")
        return true;
    if (text == "0" || text == "false" || text == "no" || text == "exclude")
        return false;
    throw HttpError(kBadRequest, std::string(name) + " '" + std::string(text) +
                                     "' is not one of 1, 0, true, false");
}

std::optional<std::string> param(const httplib::Request& req, const char* name)
{
    if (!req.has_param(name))
        return std::nullopt;
    return req.get_param_value(name);
}

// The query parameters of GET and POST /api/query (strategy, rotation,
// mirror, top, refine, rerank, d2_weight), defaults as `salient query`.
QueryParameters query_parameters(const httplib::Request& req)
{
    QueryParameters p;
    if (auto v = param(req, "strategy"))
        p.strategy = *v;
    if (auto v = param(req, "rotation"))
        p.rotation = *v;
    if (auto v = param(req, "mirror"))
        p.mirroring = parse_flag("mirror", *v);
    if (auto v = param(req, "top"))
        p.top = parse_integer<std::size_t>("top", *v, 1, kMaxQueryResults);
    if (auto v = param(req, "refine"))
        p.refine =
            parse_integer<std::size_t>("refine", *v, 1, kMaxQueryResults);
    if (auto v = param(req, "rerank"))
        p.rerank =
            parse_integer<std::size_t>("rerank", *v, 1, kMaxQueryResults);
    if (auto v = param(req, "d2_weight"))
        p.d2_weight = parse_number("d2_weight", *v);
    return p;
}

// Four hex digits naming a mesh format, the tail of an upload's key.
std::string format_tag(mesh::MeshFormat format)
{
    switch (format)
    {
        case mesh::MeshFormat::Off:
            return "0001";
        case mesh::MeshFormat::Obj:
            return "0002";
        case mesh::MeshFormat::Ply:
            return "0003";
        case mesh::MeshFormat::Stl:
            return "0004";
    }
    return "0000";
}

std::string hex_colour(const Colour& c)
{
    std::array<char, 8> buf{};
    std::snprintf(buf.data(), buf.size(), "#%02x%02x%02x", c.r, c.g, c.b);
    return buf.data();
}

std::string_view status_name(ModelStatus s)
{
    return s == ModelStatus::Indexed ? "indexed" : "failed";
}

json model_summary_json(const ModelRecord& m)
{
    json j = {{"id", m.id},
              {"path", m.path},
              {"name", fs::path(m.path).filename().string()},
              {"status", status_name(m.status)},
              {"vertex_count", m.vertex_count},
              {"face_count", m.face_count},
              {"part_count", m.parts.size()},
              {"sphere_path", m.sphere_path},
              {"thumbnail",
               "/api/models/" + std::to_string(m.id) + "/thumbnail.png"}};
    j["label"] = m.label ? json(*m.label) : json(nullptr);
    j["failure"] =
        m.status == ModelStatus::Failed ? json(m.failure) : json(nullptr);
    return j;
}

json model_json(const ModelRecord& m)
{
    json j = model_summary_json(m);
    j["content_hash"] = m.content_hash;
    j["file_size"] = m.file_size;
    j["component_count"] = m.component_count;
    j["genus"] = m.genus ? json(*m.genus) : json(nullptr);
    j["area"] = m.area;
    j["diagonal"] = m.diagonal;
    json parts = json::array();
    for (std::size_t i = 0; i < m.parts.size(); ++i)
    {
        const PartRecord& p = m.parts[i];
        parts.push_back({{"index", i},
                         {"is_body", p.is_body},
                         {"face_count", p.face_count},
                         {"area_fraction", p.area_fraction},
                         {"protrusion", p.protrusion},
                         {"boundary_strength", p.boundary_strength},
                         {"relative_size", p.relative_size},
                         {"colour", hex_colour(part_colour(
                                        static_cast<std::int32_t>(i)))}});
    }
    j["parts"] = parts;
    return j;
}

// A model's mesh and its face labels, as decomposed now from its file.
struct ModelGeometry
{
    mesh::TriangleMesh mesh{};
    std::vector<std::int32_t> labels{};
    // the file's size and modification time when it was checked
    std::uint64_t file_size = 0;
    std::int64_t mtime_ns = 0;
};

// Size and modification time of a file, nullopt if it is not a regular file.
std::optional<std::pair<std::uint64_t, std::int64_t>> file_stamp(
    const std::string& path)
{
    struct stat st
    {};
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
        return std::nullopt;
    return std::pair<std::uint64_t, std::int64_t>{
        static_cast<std::uint64_t>(st.st_size),
        static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 +
            st.st_mtim.tv_nsec};
}

}  // namespace

void ServerOptions::validate() const
{
    if (host.empty())
        throw InvalidOptions("server host is empty");
    if (port < 0 || port > 65535)
        throw InvalidOptions("server port " + std::to_string(port) +
                             " outside [0, 65535]");
    if (threads < 1 || threads > 256)
        throw InvalidOptions("server threads " + std::to_string(threads) +
                             " outside [1, 256]");
    if (max_upload_bytes < 1)
        throw InvalidOptions("server max_upload_bytes must be >= 1");
    if (max_upload_faces < 1 || max_upload_faces >= (std::uint64_t{1} << 32))
        throw InvalidOptions("server max_upload_faces " +
                             std::to_string(max_upload_faces) +
                             " outside [1, 2^32)");
    if (cached_models < 1)
        throw InvalidOptions("server cached_models must be >= 1");
    if (cached_uploads < 1)
        throw InvalidOptions("server cached_uploads must be >= 1");
}

struct Server::Impl
{
    std::string database;
    ServerOptions options;
    DescribeOptions settings;
    std::vector<ModelRecord> models;
    std::unordered_map<std::int64_t, std::size_t> by_id;
    SearchIndex index;
    double load_seconds = 0.0;
    httplib::Server http;
    int port = -1;
    std::atomic<bool> is_stop_requested{false};
    std::atomic<bool> is_listening{false};

    // caches: decomposed models (least recently used last) and thumbnails
    std::mutex cache_mutex;
    std::list<std::pair<std::int64_t, std::shared_ptr<const ModelGeometry>>>
        geometry_lru;
    std::map<std::tuple<std::int64_t, int, int>, std::string> thumbnails;
    // models being decomposed now, for the requests that want them too
    std::map<std::int64_t,
             std::shared_future<std::shared_ptr<const ModelGeometry>>>
        in_flight;
    // described uploads by key (least recently used last), so that a query
    // by upload can be repeated from a link
    mutable std::mutex upload_mutex;
    mutable std::list<
        std::pair<std::string, std::shared_ptr<const SearchEntry>>>
        upload_lru;

    // The upload with this key, most recently used now; null if not held.
    std::shared_ptr<const SearchEntry> find_upload(const std::string& key) const
    {
        const std::lock_guard lock(upload_mutex);
        const auto it =
            std::find_if(upload_lru.begin(), upload_lru.end(),
                         [&](const auto& kv) { return kv.first == key; });
        if (it == upload_lru.end())
            return nullptr;
        upload_lru.splice(upload_lru.begin(), upload_lru, it);
        return it->second;
    }

    void keep_upload(const std::string& key,
                     std::shared_ptr<const SearchEntry> entry) const
    {
        const std::lock_guard lock(upload_mutex);
        std::erase_if(upload_lru,
                      [&](const auto& kv) { return kv.first == key; });
        upload_lru.emplace_front(key, std::move(entry));
        while (upload_lru.size() > options.cached_uploads)
            upload_lru.pop_back();
    }

    Impl(const fs::path& db, const ServerOptions& opt)
        : database(db.string()), options(opt)
    {
        const auto t0 = Clock::now();
        const ShapeStore store(db, StoreMode::ReadOnly);
        settings = read_settings(store);
        models = store.load_all(LoadParts::WithoutArrays);
        for (std::size_t i = 0; i < models.size(); ++i)
            by_id[models[i].id] = i;
        index = SearchIndex::from_store(store, settings.spread, settings.anchor,
                                        settings.include_body);
        load_seconds = seconds_since(t0);
    }

    const ModelRecord& model(const std::string& id_text) const
    {
        const auto id = parse_integer<std::int64_t>(
            "model id", id_text, std::numeric_limits<std::int64_t>::min(),
            std::numeric_limits<std::int64_t>::max());
        const auto it = by_id.find(id);
        if (it == by_id.end())
            throw HttpError(kNotFound,
                            "no model with id " + std::to_string(id));
        return models[it->second];
    }

    // The model's geometry and face labels, checked against its file.
    std::shared_ptr<const ModelGeometry> geometry(const ModelRecord& m)
    {
        const std::string who =
            "model " + std::to_string(m.id) + " (" + m.path + ")";
        if (m.status != ModelStatus::Indexed)
            throw HttpError(kUnprocessable,
                            who + " was not indexed: " + m.failure);
        const auto stamp = file_stamp(m.path);
        if (!stamp)
            throw HttpError(kGone, who + ": the file is gone");
        {
            const std::lock_guard lock(cache_mutex);
            for (auto it = geometry_lru.begin(); it != geometry_lru.end(); ++it)
                if (it->first == m.id)
                {
                    if (it->second->file_size == stamp->first &&
                        it->second->mtime_ns == stamp->second)
                    {
                        geometry_lru.splice(geometry_lru.begin(), geometry_lru,
                                            it);
                        return geometry_lru.front().second;
                    }
                    // the file was touched: check it again below
                    geometry_lru.erase(it);
                    break;
                }
        }
        // Decomposed outside the lock, once: a request for a model that
        // another request is decomposing waits for that result (only for
        // that model's work, never for another model's).
        std::promise<std::shared_ptr<const ModelGeometry>> promise;
        std::shared_future<std::shared_ptr<const ModelGeometry>> pending;
        bool is_ours = false;
        {
            const std::lock_guard lock(cache_mutex);
            if (const auto it = in_flight.find(m.id); it != in_flight.end())
            {
                pending = it->second;
            }
            else
            {
                pending = promise.get_future().share();
                in_flight.emplace(m.id, pending);
                is_ours = true;
            }
        }
        if (!is_ours)
            return pending.get();  // rethrows that request's error
        try
        {
            auto g = load_geometry(m, who, *stamp);
            {
                const std::lock_guard lock(cache_mutex);
                geometry_lru.emplace_front(m.id, g);
                while (geometry_lru.size() > options.cached_models)
                    geometry_lru.pop_back();
                // thumbnails of an older geometry are stale
                std::erase_if(thumbnails, [&](const auto& kv) {
                    return std::get<0>(kv.first) == m.id;
                });
                in_flight.erase(m.id);
            }
            promise.set_value(g);
            return g;
        }
        catch (...)
        {
            {
                const std::lock_guard lock(cache_mutex);
                in_flight.erase(m.id);
            }
            promise.set_exception(std::current_exception());
            throw;
        }
    }

    // Reads, checks and decomposes a model's file (no lock held).
    std::shared_ptr<const ModelGeometry> load_geometry(
        const ModelRecord& m, const std::string& who,
        const std::pair<std::uint64_t, std::int64_t>& stamp) const
    {
        auto g = std::make_shared<ModelGeometry>();
        g->file_size = stamp.first;
        g->mtime_ns = stamp.second;
        // the bytes read once: the ones hashed are the ones parsed
        mesh::MeshFile file;
        try
        {
            const mesh::ReadOptions read_options;
            const std::string bytes =
                mesh::read_file_bytes(m.path, read_options.max_bytes);
            if (hash_bytes(bytes).hex != m.content_hash)
                throw HttpError(kConflict,
                                who +
                                    ": the file changed since it was indexed "
                                    "(content hash differs); index it again");
            file = mesh::read_mesh_from_bytes(
                bytes, mesh::format_from_path(m.path), m.path, read_options);
        }
        catch (const Error& e)
        {
            throw HttpError(kConflict, who + ": " + e.what());
        }
        decompose::DecompositionOptions dopt = settings.decomposition;
        dopt.compute_salience = false;
        decompose::Decomposition dec =
            decompose::decompose_mesh(file.mesh, dopt);
        // the stored parts must be the ones found now (same settings, same
        // file, deterministic decomposition)
        bool is_same = dec.parts.size() == m.parts.size() &&
                       file.mesh.face_count() == m.face_count;
        for (std::size_t i = 0; is_same && i < m.parts.size(); ++i)
            is_same = dec.parts[i].face_count == m.parts[i].face_count;
        if (!is_same)
            throw HttpError(kConflict,
                            who +
                                ": decomposing the file again does not give "
                                "the stored parts; index it again");
        g->mesh = std::move(file.mesh);
        g->labels = std::move(dec.labels);
        return g;
    }

    void get_models(httplib::Response& res) const
    {
        json list = json::array();
        for (const ModelRecord& m : models)
            list.push_back(model_summary_json(m));
        // the strategies a query may name, for the page's choice (one list,
        // the library's)
        json strategies = json::array();
        for (const retrieval::Strategy st : retrieval::all_strategies())
            strategies.push_back({{"name", retrieval::to_string(st)},
                                  {"description", retrieval::describe(st)}});
        send_json(res, 200,
                  {{"database", database},
                   {"count", models.size()},
                   {"indexed", index.size()},
                   {"strategies", strategies},
                   {"default_strategy", QueryParameters{}.strategy},
                   {"models", list}});
    }

    void get_thumbnail(const httplib::Request& req, httplib::Response& res)
    {
        const ModelRecord& m = model(req.matches[1]);
        ThumbnailOptions topt;
        if (auto v = param(req, "size"))
            topt.width = topt.height = parse_integer<int>(
                "size", *v, kMinThumbnailSize, kMaxThumbnailSize);
        if (auto v = param(req, "width"))
            topt.width = parse_integer<int>("width", *v, kMinThumbnailSize,
                                            kMaxThumbnailSize);
        if (auto v = param(req, "height"))
            topt.height = parse_integer<int>("height", *v, kMinThumbnailSize,
                                             kMaxThumbnailSize);
        const std::shared_ptr<const ModelGeometry> g = geometry(m);
        const auto key = std::make_tuple(m.id, topt.width, topt.height);
        std::string png;
        {
            const std::lock_guard lock(cache_mutex);
            if (const auto it = thumbnails.find(key); it != thumbnails.end())
                png = it->second;
        }
        if (png.empty())
        {
            png = encode_png(render_thumbnail(g->mesh, g->labels, topt));
            const std::lock_guard lock(cache_mutex);
            // a bounded cache: forget everything rather than track use
            if (thumbnails.size() >= 8 * options.cached_models)
                thumbnails.clear();
            thumbnails.emplace(key, png);
        }
        res.status = 200;
        res.set_header("Cache-Control", "no-cache");
        res.set_content(png, "image/png");
    }

    void get_mesh(const httplib::Request& req, httplib::Response& res)
    {
        const ModelRecord& m = model(req.matches[1]);
        const std::shared_ptr<const ModelGeometry> g = geometry(m);
        const mesh::TriangleMesh& mesh = g->mesh;
        // normalise to the bounding sphere about the box centre
        const ViewSphere view = view_sphere(mesh);
        const Eigen::Vector3d& centre = view.centre;
        const double radius = view.radius;
        const double inv = radius > 0.0 ? 1.0 / radius : 1.0;
        std::vector<double> positions;
        positions.reserve(3 * mesh.vertex_count());
        for (const Eigen::Vector3d& p : mesh.positions)
            for (int k = 0; k < 3; ++k)
                positions.push_back(
                    std::round((p[k] - centre[k]) * inv / kPositionStep) *
                    kPositionStep);
        std::vector<std::uint32_t> triangles;
        triangles.reserve(3 * mesh.face_count());
        for (const mesh::Triangle& t : mesh.faces)
            for (const VertexId v : t)
                triangles.push_back(v.value());
        json colours = json::array();
        for (std::size_t i = 0; i < m.parts.size(); ++i)
            colours.push_back(
                hex_colour(part_colour(static_cast<std::int32_t>(i))));
        send_json(res, 200,
                  {{"id", m.id},
                   {"vertex_count", mesh.vertex_count()},
                   {"face_count", mesh.face_count()},
                   {"centre", {centre.x(), centre.y(), centre.z()}},
                   {"radius", radius},
                   {"positions", positions},
                   {"triangles", triangles},
                   {"parts", g->labels},
                   {"part_colours", colours}});
    }

    void get_query(const httplib::Request& req, httplib::Response& res) const
    {
        const QueryParameters p = query_parameters(req);
        const SearchOptions opt = p.search_options();
        if (const auto key = param(req, "upload"))
        {
            // a query by an earlier upload, from its link
            if (key->size() != kUploadKeyLength ||
                key->find_first_not_of("0123456789abcdef") != std::string::npos)
                throw HttpError(kBadRequest,
                                "upload key '" + *key + "' is not " +
                                    std::to_string(kUploadKeyLength) +
                                    " lowercase hexadecimal digits");
            const std::shared_ptr<const SearchEntry> entry = find_upload(*key);
            if (!entry)
                throw HttpError(
                    kNotFound,
                    "upload " + *key +
                        " is not held by this server (the last " +
                        std::to_string(options.cached_uploads) +
                        " uploads are kept in memory until it stops): "
                        "upload the mesh again");
            const auto t0 = Clock::now();
            QueryOutcome outcome = query_by_description(index, *entry, opt);
            outcome.query["upload"] = *key;
            send_json(res, 200,
                      query_json(p, database, index, outcome, load_seconds,
                                 seconds_since(t0)));
            return;
        }
        const auto id_text = param(req, "id");
        if (!id_text)
            throw HttpError(kBadRequest,
                            "missing id or upload (GET /api/query?id=ID or "
                            "?upload=KEY; POST a mesh to query by example)");
        const auto id = parse_integer<std::int64_t>(
            "id", *id_text, std::numeric_limits<std::int64_t>::min(),
            std::numeric_limits<std::int64_t>::max());
        const std::optional<std::size_t> entry = find_entry(index, id);
        if (!entry)
            throw HttpError(
                kNotFound,
                database + ": no indexed model with id " + std::to_string(id));
        const auto t0 = Clock::now();
        const QueryOutcome outcome = query_by_entry(index, *entry, opt);
        send_json(res, 200,
                  query_json(p, database, index, outcome, load_seconds,
                             seconds_since(t0)));
    }

    void post_query(const httplib::Request& req, httplib::Response& res) const
    {
        const QueryParameters p = query_parameters(req);
        const SearchOptions opt = p.search_options();
        if (req.body.size() > options.max_upload_bytes)
            throw HttpError(kPayloadTooLarge,
                            "upload of " + std::to_string(req.body.size()) +
                                " bytes exceeds the limit of " +
                                std::to_string(options.max_upload_bytes));
        if (req.body.empty())
            throw HttpError(kBadRequest,
                            "empty body: POST the mesh file's bytes");
        // the upload's name: only its last component, for messages
        std::string name = "upload";
        if (auto v = param(req, "name"); v && !v->empty())
            name = fs::path(*v).filename().string();
        mesh::MeshFormat format = mesh::MeshFormat::Off;
        if (auto v = param(req, "format"))
        {
            try
            {
                format = mesh::format_from_path("x." + *v);
            }
            catch (const InputError&)
            {
                throw HttpError(kBadRequest, "format '" + *v +
                                                 "' is not off, obj, ply "
                                                 "or stl");
            }
            if (fs::path(name).extension().empty())
                name += "." + *v;
        }
        else
        {
            try
            {
                format = mesh::format_from_path(name);
            }
            catch (const InputError&)
            {
                throw HttpError(kBadRequest,
                                "give format=off|obj|ply|stl or a name "
                                "with one of those extensions");
            }
        }
        const auto t0 = Clock::now();
        // the key: the bytes' hash and the format they are read as
        const std::string key =
            hash_bytes(req.body).hex.substr(0, kUploadKeyLength - 4) +
            format_tag(format);
        std::shared_ptr<const SearchEntry> entry = find_upload(key);
        if (!entry)
        {
            mesh::ReadOptions ropt;
            ropt.max_faces = options.max_upload_faces;
            ropt.max_vertices = options.max_upload_faces;
            ropt.max_bytes = options.max_upload_bytes;
            mesh::MeshFile file;
            try
            {
                file = mesh::read_mesh_from_bytes(req.body, format, name, ropt);
            }
            catch (const InputError& e)
            {
                // the reader names the limit it hit
                const bool is_limit =
                    e.problem().find("limit") != std::string::npos;
                throw HttpError(is_limit ? kPayloadTooLarge : kUnprocessable,
                                e.what());
            }
            entry = std::make_shared<const SearchEntry>(
                describe_query(file.mesh, name, settings));
            keep_upload(key, entry);
        }
        QueryOutcome outcome = query_by_description(index, *entry, opt);
        outcome.query["path"] = name;  // this request's name for it
        outcome.query["upload"] = key;
        send_json(res, 200,
                  query_json(p, database, index, outcome, load_seconds,
                             seconds_since(t0)));
    }

    void get_static(const httplib::Request& req, httplib::Response& res) const
    {
        if (req.path.rfind("/api/", 0) == 0 || req.path == "/api")
            throw HttpError(kNotFound, "no such endpoint: " + req.path);
        const Asset* a = find_asset(req.path);
        if (a == nullptr)
            throw HttpError(kNotFound, "no such page: " + req.path);
        res.status = 200;
        res.set_header("Cache-Control", "no-cache");
        res.set_content(a->bytes.data(), a->bytes.size(),
                        std::string(a->content_type));
    }

    void add_routes()
    {
        http.set_payload_max_length(options.max_upload_bytes);
        // SO_REUSEADDR only: cpp-httplib's default also sets SO_REUSEPORT,
        // which lets a second server bind a port in use and share its
        // connections instead of failing
        http.set_socket_options([](socket_t sock) {
            const int yes = 1;
            ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
        });
        const std::size_t threads = options.threads;
        http.new_task_queue = [threads] {
            return new httplib::ThreadPool(threads);
        };
        http.Get("/api/models", [this](const auto&, auto& res) {
            guarded(res, [&] { get_models(res); });
        });
        http.Get(R"(/api/models/([^/]+))",
                 [this](const httplib::Request& req, httplib::Response& res) {
                     guarded(res, [&] {
                         send_json(res, 200, model_json(model(req.matches[1])));
                     });
                 });
        http.Get(R"(/api/models/([^/]+)/thumbnail\.png)",
                 [this](const httplib::Request& req, httplib::Response& res) {
                     guarded(res, [&] { get_thumbnail(req, res); });
                 });
        http.Get(R"(/api/models/([^/]+)/mesh)",
                 [this](const httplib::Request& req, httplib::Response& res) {
                     guarded(res, [&] { get_mesh(req, res); });
                 });
        http.Get("/api/query",
                 [this](const httplib::Request& req, httplib::Response& res) {
                     guarded(res, [&] { get_query(req, res); });
                 });
        http.Post("/api/query",
                  [this](const httplib::Request& req, httplib::Response& res) {
                      guarded(res, [&] { post_query(req, res); });
                  });
        http.Get(R"(/.*)",
                 [this](const httplib::Request& req, httplib::Response& res) {
                     guarded(res, [&] { get_static(req, res); });
                 });
        // httplib's own refusals (unknown route or method, body over the
        // limit, malformed request) answer in JSON too
        http.set_error_handler(
            [](const httplib::Request& req, httplib::Response& res) {
                if (!res.body.empty())
                    return;
                std::string what(status_text(res.status));
                // cpp-httplib caps form-encoded bodies at 8 KiB whatever
                // the payload limit
                if (res.status == kPayloadTooLarge &&
                    req.get_header_value("Content-Type")
                            .rfind("application/x-www-form-urlencoded", 0) == 0)
                    what +=
                        " (a form-encoded body is limited to 8192 "
                        "bytes: send the mesh as "
                        "application/octet-stream)";
                send_error(res, res.status, what);
            });
        http.set_exception_handler([](const httplib::Request&,
                                      httplib::Response& res,
                                      const std::exception_ptr&) {
            send_error(res, kInternal, "internal error");
        });
    }
};

Server::Server(const fs::path& database, const ServerOptions& options)
{
    options.validate();
    impl_ = std::make_unique<Impl>(database, options);
    impl_->add_routes();
}

Server::~Server()
{
    stop();
}

int Server::bind()
{
    if (impl_->port >= 0)
        return impl_->port;
    const std::string& host = impl_->options.host;
    int port = impl_->options.port;
    if (port == 0)
        port = impl_->http.bind_to_any_port(host);
    else if (!impl_->http.bind_to_port(host, port))
        port = -1;
    if (port <= 0)
        throw IoError("cannot listen on " + host + ":" +
                      std::to_string(impl_->options.port) +
                      " (address in use, or not an address of this machine)");
    impl_->port = port;
    return port;
}

void Server::listen()
{
    bind();
    impl_->is_listening = true;
    if (!impl_->is_stop_requested)
        impl_->http.listen_after_bind();
    impl_->is_listening = false;
}

void Server::stop()
{
    impl_->is_stop_requested = true;
    // listen() may be between its check and httplib's loop: wait until the
    // loop runs (then stop() reaches it) or listen() has returned
    for (int i = 0;
         i < 5000 && impl_->is_listening && !impl_->http.is_running(); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    impl_->http.stop();
}

int Server::port() const
{
    return impl_->port;
}

const std::string& Server::host() const
{
    return impl_->options.host;
}

std::size_t Server::model_count() const
{
    return impl_->models.size();
}

double Server::load_seconds() const
{
    return impl_->load_seconds;
}

}  // namespace salient::web
