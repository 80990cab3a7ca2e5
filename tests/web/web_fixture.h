// SPDX-License-Identifier: GPL-3.0-or-later
// A small shape database indexed from procedural stars and a sphere, and a
// Server answering it over real HTTP on a free port, shared by the web
// tests. The collection: stars with 2, 3 and 4 limbs, a rotated copy of the
// 3-limb star, a sphere, a file that is moved away after indexing (410), a
// file changed after indexing (409) and a file that fails to index.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

// Eigen before httplib.h: <resolv.h>, which httplib.h includes, defines a
// `_res` macro that breaks Eigen headers included after it.
#include <Eigen/Core>
#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include "salient/web/server.h"
#include "support/temp_dir.h"

namespace salient::test {

/// The shared database and server (set up once per test process): the
/// collection built by the WebFixtureSetup test when $SALIENT_WEB_FIXTURE
/// names its folder (as ctest does), otherwise one built here.
class WebEnvironment
{
public:
    /// The environment, created on first use.
    static WebEnvironment& get();

    /// The folder of the meshes and the database.
    [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }
    [[nodiscard]] std::string database() const;
    [[nodiscard]] int port() const { return server_->port(); }
    /// The store id of the model indexed from `name` (a file in dir()).
    [[nodiscard]] std::int64_t id_of(const std::string& name) const;
    /// A client of the server, with generous timeouts.
    [[nodiscard]] std::unique_ptr<httplib::Client> client() const;

    /// Upload limit the server was started with, bytes.
    static constexpr std::size_t kMaxUploadBytes = std::size_t{1} << 20;

    WebEnvironment(const WebEnvironment&) = delete;
    WebEnvironment& operator=(const WebEnvironment&) = delete;
    ~WebEnvironment();

private:
    WebEnvironment();
    /// Set when the collection is built by this process (no shared one).
    std::optional<TempDir> own_dir_;
    std::filesystem::path dir_;
    std::unique_ptr<web::Server> server_;
    std::thread thread_;
};

/// The body of a response as JSON; fails the test if it is not JSON.
nlohmann::json body_json(const httplib::Result& r);

/// The OFF bytes of a star with `limbs` limbs and about `faces` faces.
std::string star_off(int limbs, int faces);

}  // namespace salient::test
