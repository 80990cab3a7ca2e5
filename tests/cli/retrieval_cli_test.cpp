// SPDX-License-Identifier: GPL-3.0-or-later
// End-to-end tests of `salient index`, `salient query` and `salient eval
// retrieval`.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/run_program.h"
#include "salient/core/error.h"
#include "salient/mesh/io.h"
#include "salient/retrieval/store.h"
#include "salient/shapes/shapes.h"
#include "support/temp_dir.h"

extern char** environ;

namespace salient::test {
namespace {

using nlohmann::json;

// Small meshes and D2 samples keep these fast under sanitizers.
const std::string kD2Pairs = "4096";

void write_star(const std::filesystem::path& path, int limbs, int faces)
{
    shapes::StarOptions o;
    o.limb_count = limbs;
    o.resolution = {.target_faces = static_cast<std::size_t>(faces)};
    mesh::write_mesh(path, shapes::star(o).mesh);
}

// A folder with four stars (two classes) and their labels.
void make_collection(const TempDir& dir)
{
    std::filesystem::create_directories(dir / "meshes");
    write_star(dir / "meshes/a2.off", 2, 1200);
    write_star(dir / "meshes/b2.off", 2, 1500);
    write_star(dir / "meshes/a4.off", 4, 1200);
    write_star(dir / "meshes/b4.off", 4, 1500);
    write_bytes(
        dir / "labels.csv",
        "mesh,class\na2.off,Two\nb2.off,Two\na4.off,Four\nb4.off,Four\n");
}

// The whole cycle with a given rotation search: the seed's tables take about
// 2 s of CPU to build in each process (minutes under the sanitizers), so the
// fast suite uses the accurate search and RetrievalCliSlow the tables.
void index_query_and_evaluate(const std::string& rotation)
{
    TempDir dir;
    make_collection(dir);
    const std::string db = (dir / "shapes.db").string();
    ProgramResult r =
        run_salient({"index", (dir / "meshes").string(), "--db", db, "--labels",
                     (dir / "labels.csv").string(), "--d2-pairs", kD2Pairs});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("4 indexed, 0 unchanged, 0 failed"), std::string::npos)
        << r.out;
    r = run_salient({"index", (dir / "meshes").string(), "--db", db,
                     "--d2-pairs", kD2Pairs});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("0 indexed, 4 unchanged"), std::string::npos) << r.out;

    // by id: the other star with the same limb count comes first
    const retrieval::ShapeStore store(db, retrieval::StoreMode::ReadOnly);
    const auto a2 =
        store.find(std::filesystem::absolute(dir / "meshes/a2.off").string());
    ASSERT_TRUE(a2.has_value());
    r = run_salient({"query", "--id", std::to_string(a2->id), "--db", db,
                     "--strategy", "relation", "--rotation", rotation,
                     "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json q = json::parse(r.out);
    EXPECT_EQ(q["schema"], "salient.query/1");
    ASSERT_EQ(q["results"].size(), 3U) << "the query itself is left out";
    EXPECT_EQ(q["results"][0]["label"], "Two");
    EXPECT_EQ(q["results"][0]["rank"], 1);
    EXPECT_GE(q["results"][0]["score"].get<double>(),
              q["results"][1]["score"].get<double>());

    // by mesh: described with the database's settings
    write_star(dir / "query.off", 4, 1800);
    r = run_salient({"query", (dir / "query.off").string(), "--db", db,
                     "--strategy", "combined", "--rotation", rotation, "--top",
                     "2"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("Four"), std::string::npos) << r.out;
    // the fused strategy: the 4-limb star first, its score in [0, 1]
    r = run_salient({"query", (dir / "query.off").string(), "--db", db,
                     "--strategy", "combined-d2-mu-ratio", "--rotation",
                     rotation, "--top", "2", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json fused = json::parse(r.out);
    ASSERT_EQ(fused["results"].size(), 2U);
    EXPECT_EQ(fused["results"][0]["label"], "Four");
    EXPECT_GT(fused["results"][0]["score"].get<double>(), 0.0);
    EXPECT_LE(fused["results"][0]["score"].get<double>(), 1.0);
    // the default strategy (with the query's spectrum) likewise
    r = run_salient({"query", (dir / "query.off").string(), "--db", db,
                     "--rotation", rotation, "--top", "2", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json by_default = json::parse(r.out);
    EXPECT_EQ(by_default["strategy"], "combined-d2-mu-ratio-spectrum");
    ASSERT_EQ(by_default["results"].size(), 2U);
    EXPECT_EQ(by_default["results"][0]["label"], "Four");

    // evaluation: JSON, CSV and SVG
    r = run_salient({"eval", "retrieval", "--db", db, "--strategies",
                     "relation,d2", "--rotation", rotation, "--csv",
                     (dir / "e.csv").string(), "--svg",
                     (dir / "e.svg").string(), "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json e = json::parse(r.out);
    EXPECT_EQ(e["schema"], "salient.eval.retrieval/1");
    ASSERT_EQ(e["strategies"].size(), 2U);
    EXPECT_EQ(e["strategies"][0]["overall"]["queries"], 4);
    // stars are genus 0: one sphere-map path, every query in it
    ASSERT_EQ(e["strategies"][0]["sphere_paths"].size(), 1U);
    EXPECT_EQ(e["strategies"][0]["sphere_paths"][0]["sphere_path"], "genus0");
    EXPECT_EQ(e["strategies"][0]["sphere_paths"][0]["scores"]["queries"], 4);
    EXPECT_NE(read_bytes(dir / "e.csv").find("relation,all,4,"),
              std::string::npos);
    EXPECT_NE(read_bytes(dir / "e.csv").find("relation,path:genus0,4,"),
              std::string::npos);
    EXPECT_EQ(read_bytes(dir / "e.svg").rfind("<svg", 0), 0U);
}

TEST(RetrievalCli, IndexesQueriesAndSkipsUnchangedFiles)
{
    index_query_and_evaluate("accurate");
}

TEST(RetrievalCliSlow, IndexesQueriesAndSkipsUnchangedFilesWithTables)
{
    index_query_and_evaluate("table");
}

TEST(RetrievalCli, RecordsBadFilesAndGoesOn)
{
    TempDir dir;
    std::filesystem::create_directories(dir / "meshes");
    write_star(dir / "meshes/good.off", 3, 1200);
    write_bytes(dir / "meshes/bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n");
    const std::string db = (dir / "shapes.db").string();
    const ProgramResult r = run_salient({"index", (dir / "meshes").string(),
                                         "--db", db, "--d2-pairs", kD2Pairs});
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_NE(r.err.find("salient: warning: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("bad.off"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("1 indexed, 0 unchanged, 1 failed"), std::string::npos)
        << r.out;
    const retrieval::ShapeStore store(db, retrieval::StoreMode::ReadOnly);
    const auto bad =
        store.find(std::filesystem::absolute(dir / "meshes/bad.off").string());
    ASSERT_TRUE(bad.has_value());
    EXPECT_EQ(bad->status, retrieval::ModelStatus::Failed);

    // a query mesh that cannot be read says why
    const ProgramResult q =
        run_salient({"query", (dir / "meshes/bad.off").string(), "--db", db});
    EXPECT_EQ(q.exit_code, 3);
    EXPECT_NE(q.err.find("bad.off"), std::string::npos) << q.err;
}

TEST(RetrievalCli, RefusesForeignFilesAndASecondWriter)
{
    TempDir dir;
    write_star(dir / "s.off", 2, 1000);
    write_bytes(dir / "notes.db", "just some notes, not a database\n");
    ProgramResult r = run_salient({"index", (dir / "s.off").string(), "--db",
                                   (dir / "notes.db").string()});
    EXPECT_EQ(r.exit_code, 4);
    EXPECT_NE(r.err.find("not a salient database"), std::string::npos) << r.err;
    EXPECT_EQ(read_bytes(dir / "notes.db"),
              "just some notes, not a database\n");

    const std::string db = (dir / "shapes.db").string();
    const retrieval::ShapeStore writer(db, retrieval::StoreMode::ReadWrite);
    r = run_salient({"index", (dir / "s.off").string(), "--db", db});
    EXPECT_EQ(r.exit_code, 4);
    EXPECT_NE(r.err.find("another process is writing"), std::string::npos)
        << r.err;
    r = run_salient({"query", "--id", "1", "--db", db});
    EXPECT_EQ(r.exit_code, 3) << "no such model, but the database opens";
    r = run_salient({"query", "--db", db});
    EXPECT_EQ(r.exit_code, 2);
}

TEST(RetrievalCli, AKilledIndexRunResumesWithWholeModels)
{
    TempDir dir;
    std::filesystem::create_directories(dir / "meshes");
    for (int i = 0; i < 6; ++i)
        write_star(dir / ("meshes/s" + std::to_string(i) + ".off"), 2 + i % 3,
                   1000 + 100 * i);
    const std::string db = (dir / "shapes.db").string();
    std::vector<std::string> args = {SALIENT_CLI_PATH,
                                     "index",
                                     (dir / "meshes").string(),
                                     "--db",
                                     db,
                                     "-j",
                                     "1",
                                     "--d2-pairs",
                                     kD2Pairs,
                                     "-q"};
    std::vector<char*> argv;
    for (std::string& a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t child = 0;
    ASSERT_EQ(posix_spawn(&child, SALIENT_CLI_PATH, nullptr, nullptr,
                          argv.data(), environ),
              0);
    // kill it once the first model is committed
    bool is_started = false;
    for (int tries = 0; tries < 3000 && !is_started; ++tries)
    {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        if (!std::filesystem::exists(db))
            continue;
        try
        {
            const retrieval::ShapeStore r(db, retrieval::StoreMode::ReadOnly);
            is_started = r.model_count() >= 1;
        }
        catch (const Error&)
        {
            // the schema may not exist yet
        }
    }
    ASSERT_TRUE(is_started);
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    std::size_t stored_before = 0;
    {
        const retrieval::ShapeStore r(db, retrieval::StoreMode::ReadOnly);
        EXPECT_EQ(r.check_integrity(), "");
        stored_before = r.model_count();
        for (const retrieval::ModelRecord& m : r.load_all())
        {
            EXPECT_FALSE(m.parts.empty()) << m.path;
            // four descriptors, D2, mu, ratio and the spectrum
            EXPECT_EQ(m.arrays.size(), 8U) << m.path;
        }
    }
    const ProgramResult r = run_salient({"index", (dir / "meshes").string(),
                                         "--db", db, "--d2-pairs", kD2Pairs});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find(std::to_string(stored_before) + " unchanged"),
              std::string::npos)
        << r.out << " (" << stored_before << " stored before the kill)";
    EXPECT_NE(r.out.find("(6 models in the database)"), std::string::npos)
        << r.out;
}

}  // namespace
}  // namespace salient::test
