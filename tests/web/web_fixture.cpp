// SPDX-License-Identifier: GPL-3.0-or-later
#include "web/web_fixture.h"

#include <cmath>
#include <cstdlib>
#include <vector>

#include <Eigen/Geometry>

#include "salient/mesh/io.h"
#include "salient/retrieval/indexer.h"
#include "salient/retrieval/store.h"
#include "salient/shapes/shapes.h"

namespace salient::test {
namespace {

namespace fs = std::filesystem;

mesh::TriangleMesh star_mesh(int limbs, int faces)
{
    shapes::StarOptions o;
    o.limb_count = limbs;
    o.resolution = {.target_faces = static_cast<std::size_t>(faces)};
    return shapes::star(o).mesh;
}

}  // namespace

std::string star_off(int limbs, int faces)
{
    return mesh::mesh_to_bytes(star_mesh(limbs, faces), {},
                               mesh::MeshFormat::Off);
}

WebEnvironment& WebEnvironment::get()
{
    static WebEnvironment env;
    return env;
}

namespace {

// The collection of the header comment, indexed into d / "shapes.db".
void build_collection(const fs::path& d)
{
    write_bytes(d / "star2.off", star_off(2, 1000));
    write_bytes(d / "star3.off", star_off(3, 1000));
    write_bytes(d / "star4.off", star_off(4, 1000));
    // the 3-limb star turned about an oblique axis: the same shape
    mesh::TriangleMesh turned = star_mesh(3, 1000);
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, 3).normalized())
            .toRotationMatrix();
    for (Eigen::Vector3d& p : turned.positions)
        p = R * p;
    mesh::write_mesh(d / "star3_turned.off", turned);
    shapes::SphereOptions sphere;
    sphere.resolution = {.target_faces = 600};
    mesh::write_mesh(d / "sphere.off", shapes::sphere(sphere).mesh);
    write_bytes(d / "moved.off", star_off(2, 600));
    write_bytes(d / "changed.off", star_off(4, 600));
    write_bytes(d / "broken.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n");

    const std::vector<fs::path> files = {
        d / "star2.off",        d / "star3.off",  d / "star4.off",
        d / "star3_turned.off", d / "sphere.off", d / "moved.off",
        d / "changed.off",      d / "broken.off"};
    {
        retrieval::ShapeStore store(d / "shapes.db",
                                    retrieval::StoreMode::ReadWrite);
        retrieval::IndexOptions opt;
        opt.describe.d2.pairs = 4096;  // small, to stay fast under sanitizers
        opt.jobs = 1;
        opt.labels = {{"star2.off", "Two"},
                      {"star3.off", "Three"},
                      {"star3_turned.off", "Three"},
                      {"star4.off", "Four"}};
        (void)retrieval::index_files(store, files, opt);
    }
    // after indexing: one file leaves, one changes
    fs::rename(d / "moved.off", d / "moved-away.off");
    write_bytes(d / "changed.off", star_off(3, 600));
}

// Indexing takes most of a test's time under the sanitizers, so ctest runs
// this once (the WebFixture.Setup test, tests/CMakeLists.txt) into
// $SALIENT_WEB_FIXTURE, and every test process then serves that collection.
TEST(WebFixtureSetup, DISABLED_Build)
{
    const char* dir = std::getenv("SALIENT_WEB_FIXTURE");
    ASSERT_NE(dir, nullptr) << "set SALIENT_WEB_FIXTURE";
    fs::remove_all(dir);
    fs::create_directories(dir);
    build_collection(dir);
    write_bytes(fs::path(dir) / "ready", "");
}

}  // namespace

WebEnvironment::WebEnvironment()
{
    const char* shared = std::getenv("SALIENT_WEB_FIXTURE");
    if (shared != nullptr && *shared != 0 &&
        fs::exists(fs::path(shared) / "ready"))
        dir_ = fs::absolute(shared);
    else
    {
        own_dir_.emplace();
        dir_ = own_dir_->path();
        build_collection(dir_);
    }

    web::ServerOptions sopt;
    sopt.port = 0;
    sopt.threads = 4;
    sopt.max_upload_bytes = kMaxUploadBytes;
    server_ = std::make_unique<web::Server>(database(), sopt);
    server_->bind();
    thread_ = std::thread([this] { server_->listen(); });
}

WebEnvironment::~WebEnvironment()
{
    server_->stop();
    thread_.join();
}

std::string WebEnvironment::database() const
{
    return (dir_ / "shapes.db").string();
}

std::int64_t WebEnvironment::id_of(const std::string& name) const
{
    const retrieval::ShapeStore store(database(),
                                      retrieval::StoreMode::ReadOnly);
    const auto found =
        store.find(fs::absolute(dir_ / name).lexically_normal().string());
    if (!found)
        throw std::runtime_error("not indexed: " + name);
    return found->id;
}

std::unique_ptr<httplib::Client> WebEnvironment::client() const
{
    auto c = std::make_unique<httplib::Client>("127.0.0.1", port());
    c->set_read_timeout(120, 0);
    c->set_write_timeout(30, 0);
    return c;
}

nlohmann::json body_json(const httplib::Result& r)
{
    EXPECT_TRUE(r) << "no answer";
    if (!r)
        return nullptr;
    const nlohmann::json j = nlohmann::json::parse(r->body, nullptr, false);
    EXPECT_FALSE(j.is_discarded())
        << "status " << r->status << ", not JSON: " << r->body.substr(0, 200);
    return j;
}

}  // namespace salient::test
