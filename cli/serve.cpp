// SPDX-License-Identifier: GPL-3.0-or-later
// `salient serve`: the retrieval user interface of seed §3.3 (thumbnail,
// model and operating views) over HTTP, on a shape database written by
// `salient index` (salient/web/server.h; endpoints in docs/retrieval.md).
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <ctime>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "salient/web/server.h"

namespace salient::cli {
namespace {

struct ServeArgs
{
    std::string db;
    std::string host = web::kDefaultHost;
    int port = web::kDefaultPort;
    std::size_t threads = web::kDefaultServerThreads;
    std::size_t max_upload_mb = web::kDefaultMaxUploadBytes >> 20;
    std::size_t cached_uploads = web::kDefaultCachedUploads;
};

int run_serve(const ServeArgs& a)
{
    web::ServerOptions opt;
    opt.host = a.host;
    opt.port = a.port;
    opt.threads = a.threads;
    opt.max_upload_bytes = a.max_upload_mb << 20;
    opt.cached_uploads = a.cached_uploads;
    opt.validate();

    // SIGINT and SIGTERM are taken by one thread with sigtimedwait(). They are
    // blocked before any other thread starts (the database load starts TBB
    // workers), so that every thread inherits the mask and the signal
    // reaches only the waiter, which stops the server.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    std::mutex mutex;
    web::Server* running = nullptr;
    bool is_stop_requested = false;
    std::atomic<bool> is_done{false};
    std::thread waiter([&] {
        // wakes up now and then to notice that the server stopped by itself
        const timespec tick{.tv_sec = 0, .tv_nsec = 200'000'000};
        while (!is_done)
        {
            if (sigtimedwait(&stop_signals, nullptr, &tick) < 0)
                continue;
            const std::lock_guard lock(mutex);
            is_stop_requested = true;
            if (running != nullptr)
                running->stop();
            return;
        }
    });
    // ends and joins the waiter on every way out
    struct WaiterGuard
    {
        std::thread& thread;
        std::atomic<bool>& is_done;
        ~WaiterGuard()
        {
            is_done = true;
            thread.join();
        }
    } guard{waiter, is_done};

    web::Server server(a.db, opt);
    const int port = server.bind();
    {
        const std::lock_guard lock(mutex);
        if (is_stop_requested)
            return kExitOk;
        running = &server;
    }
    std::printf("listening on http://%s:%d/\n", server.host().c_str(), port);
    std::fflush(stdout);
    server.listen();
    {
        const std::lock_guard lock(mutex);
        running = nullptr;
    }
    std::fprintf(stderr, "salient: serve: stopped\n");
    return kExitOk;
}

}  // namespace

Runner add_serve_command(CLI::App& root)
{
    auto a = std::make_shared<ServeArgs>();
    CLI::App* cmd = root.add_subcommand(
        "serve",
        "Serve the retrieval user interface (thumbnail, model and operating "
        "views) over HTTP");
    cmd->add_option("--db", a->db, "Database file (read only)")->required();
    cmd->add_option("--host", a->host,
                    "Address to bind (default this machine only)")
        ->capture_default_str();
    cmd->add_option("--port", a->port, "TCP port; 0 picks a free one")
        ->capture_default_str()
        ->check(CLI::Range(0, 65535));
    cmd->add_option("--threads", a->threads, "Worker threads")
        ->capture_default_str()
        ->check(CLI::Range(1, 256));
    cmd->add_option("--max-upload-mb", a->max_upload_mb,
                    "Largest mesh upload, MiB")
        ->capture_default_str()
        ->check(CLI::Range(1, 4096));
    cmd->add_option("--cached-uploads", a->cached_uploads,
                    "Uploads kept in memory for their links "
                    "(/?upload=KEY)")
        ->capture_default_str()
        ->check(CLI::Range(1, 1 << 20));
    return [cmd, a] { return cmd->parsed() ? run_serve(*a) : kExitUsage; };
}

}  // namespace salient::cli
