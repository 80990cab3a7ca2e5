// SPDX-License-Identifier: GPL-3.0-or-later
// The retrieval user interface of §3.3 (Fig. 3.10) over HTTP: the operating
// view picks a query (a stored model or an uploaded mesh) and a strategy,
// the thumbnail view lists the ranked models as pictures, and the model
// view lets the user turn one model and read its parts' salience (§3.2.2).
// The Server opens a shape database read-only, loads its SearchIndex once,
// and answers the JSON API and the embedded single-page UI (docs/retrieval.md
// "Web interface" lists every endpoint).
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace salient::web {

/// Address the server binds to by default: this machine only.
inline constexpr const char* kDefaultHost = "127.0.0.1";
/// Default TCP port.
inline constexpr int kDefaultPort = 8080;
/// Default worker threads answering requests.
inline constexpr std::size_t kDefaultServerThreads = 8;
/// Largest mesh upload accepted by POST /api/query, bytes.
inline constexpr std::size_t kDefaultMaxUploadBytes = std::size_t{64} << 20;
/// Most faces (and vertices) an uploaded mesh may have. Choice: describing
/// a mesh costs about linear time in its faces (docs/performance.md); half
/// a million faces keeps one query within seconds to a minute.
inline constexpr std::uint64_t kDefaultMaxUploadFaces = 500'000;
/// Decomposed models (face labels, for thumbnails and the model view) kept
/// in memory.
inline constexpr std::size_t kDefaultCachedModels = 64;
/// Default number of uploaded meshes whose descriptions the server keeps,
/// so that a query by upload can be linked (GET /api/query?upload=KEY).
/// A description is a few KB (parts and three 64- or 128-bin histograms).
inline constexpr std::size_t kDefaultCachedUploads = 256;
/// Largest `top` and `refine` a query may ask for.
inline constexpr std::size_t kMaxQueryResults = 10'000;

/// Options of Server.
struct ServerOptions
{
    /// Address to bind; kDefaultHost serves this machine only.
    std::string host = kDefaultHost;
    /// TCP port, [0, 65535]; 0 picks a free port (see Server::port()).
    int port = kDefaultPort;
    /// Worker threads, [1, 256].
    std::size_t threads = kDefaultServerThreads;
    /// Largest request body (mesh upload), bytes, >= 1; larger gets 413.
    std::size_t max_upload_bytes = kDefaultMaxUploadBytes;
    /// Most faces and vertices of an uploaded mesh, >= 1; more gets 413.
    std::uint64_t max_upload_faces = kDefaultMaxUploadFaces;
    /// Decomposed models kept in memory, >= 1.
    std::size_t cached_models = kDefaultCachedModels;
    /// Described uploads kept in memory (least recently used dropped
    /// first), >= 1.
    std::size_t cached_uploads = kDefaultCachedUploads;

    /// \throw InvalidOptions naming the field and value out of range
    void validate() const;
};

/// An HTTP server over one shape database.
///
/// The database is read once, at construction: the models (without their
/// arrays) and the SearchIndex stay in memory and are never changed, so
/// requests run concurrently on the worker threads; models indexed later are
/// seen after a restart. Face labels (per-face parts) are not stored, so a
/// thumbnail or the model view decomposes the model's file again with the
/// database's settings (read_settings()) and caches the result; a file that
/// is gone or whose content no longer matches its stored hash is answered
/// with an error (410, 409), never with data the database does not describe.
class Server
{
public:
    /// Opens `database` read-only and loads it.
    /// \param database [in] the database file; reported in query answers as
    ///                 given
    /// \throw InvalidOptions for bad options
    /// \throw StoreError if the file is missing, not a salient database,
    ///        corrupt, or of another schema version (as ShapeStore)
    explicit Server(const std::filesystem::path& database,
                    const ServerOptions& options = {});
    ~Server();
    Server(const Server&) = delete;
    Server& operator=(const Server&) = delete;
    Server(Server&&) = delete;
    Server& operator=(Server&&) = delete;

    /// Binds the listening socket (connections queue from here on).
    /// \return the port bound (the chosen one if options.port is 0)
    /// \throw IoError naming host and port if it cannot bind
    int bind();

    /// Answers requests until stop(); binds first if bind() was not called.
    /// Call from one thread only.
    /// \throw IoError if it cannot bind or the listener fails
    void listen();

    /// Makes listen() return. Thread-safe; may be called before listen()
    /// starts (it then returns at once) and more than once.
    void stop();

    /// The port bound, or -1 before bind().
    [[nodiscard]] int port() const;
    /// The address bound (options.host).
    [[nodiscard]] const std::string& host() const;
    /// Models in the database (indexed and failed).
    [[nodiscard]] std::size_t model_count() const;
    /// Wall time spent loading the database and its index, seconds.
    [[nodiscard]] double load_seconds() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace salient::web
