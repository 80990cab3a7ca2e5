// SPDX-License-Identifier: GPL-3.0-or-later
#include "salient/retrieval/store.h"

#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "salient/core/error.h"
#include "support/temp_dir.h"

namespace salient::retrieval {
namespace {

using test::TempDir;

ModelRecord sample_model(const std::string& path, int parts, int values)
{
    ModelRecord m;
    m.path = path;
    m.content_hash = std::string(64, 'a');
    m.file_size = static_cast<std::uint64_t>(parts);  // checked after kills
    m.label = "Ant";
    m.vertex_count = 100;
    m.face_count = 196;
    m.component_count = 1;
    m.genus = 0;
    m.area = 12.5;
    m.diagonal = 3.25;
    m.sphere_path = "genus0";
    m.index_seconds = 0.125;
    for (int i = 0; i < parts; ++i)
    {
        PartRecord p;
        p.is_body = i == 0;
        p.face_count = static_cast<std::uint32_t>(10 + i);
        p.area_fraction = 0.1 * i;
        p.protrusion = 0.01 * i;
        p.boundary_strength = 0.5;
        p.relative_size = 0.25;
        p.representative_on_sphere = Eigen::Vector3d(0.0, 0.0, 1.0);
        p.centroid_on_sphere = Eigen::Vector3d(1.0, 0.0, 0.0);
        m.parts.push_back(p);
    }
    NamedArray a{"descriptor.re", {}};
    for (int i = 0; i < values; ++i)
        a.values.push_back(static_cast<float>(i) * 0.5F);
    m.arrays.push_back(a);
    m.arrays.push_back({"empty", {}});
    return m;
}

// Runs SQL on a database file directly, bypassing ShapeStore.
void raw_exec(const std::filesystem::path& path, const std::string& sql)
{
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    char* err = nullptr;
    const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
    const std::string msg = err != nullptr ? err : "";
    sqlite3_free(err);
    sqlite3_close(db);
    ASSERT_EQ(rc, SQLITE_OK) << msg;
}

template <typename F>
std::string store_error_of(F&& f)
{
    try
    {
        f();
    }
    catch (const StoreError& e)
    {
        return e.what();
    }
    return "";
}

TEST(ShapeStore, RoundTripsEveryField)
{
    TempDir dir;
    const auto db = dir / "shapes.db";
    ModelRecord m = sample_model("/data/ant.off", 4, 1280);
    m.genus.reset();
    {
        ShapeStore store(db, StoreMode::ReadWrite);
        EXPECT_EQ(store.schema_version(), kStoreSchemaVersion);
        m.id = store.put(m);
        EXPECT_GT(m.id, 0);
    }
    ShapeStore store(db, StoreMode::ReadOnly);
    const auto all = store.load_all();
    ASSERT_EQ(all.size(), 1U);
    // Arrays come back sorted by name, as sample_model() lists them.
    EXPECT_EQ(all[0], m);
    const auto one = store.load(m.id, LoadParts::WithoutArrays);
    ASSERT_TRUE(one.has_value());
    EXPECT_TRUE(one->arrays.empty());
    EXPECT_EQ(one->parts, m.parts);
    EXPECT_FALSE(store.load(m.id + 1).has_value());
    const auto found = store.find("/data/ant.off");
    ASSERT_TRUE(found.has_value());
    EXPECT_EQ(found->id, m.id);
    EXPECT_EQ(found->content_hash, m.content_hash);
    EXPECT_FALSE(store.find("/data/bee.off").has_value());
    EXPECT_EQ(store.check_integrity(), "");
}

TEST(ShapeStore, PutReplacesTheModelWithTheSamePath)
{
    TempDir dir;
    ShapeStore store(dir / "s.db", StoreMode::ReadWrite);
    store.put(sample_model("/a.off", 5, 10));
    ModelRecord again = sample_model("/a.off", 2, 3);
    again.content_hash = std::string(64, 'b');
    store.put(again);
    store.put(sample_model("/b.off", 1, 1));
    const auto all = store.load_all();
    ASSERT_EQ(all.size(), 2U);
    EXPECT_EQ(store.model_count(), 2U);
    const auto a = store.find("/a.off");
    ASSERT_TRUE(a.has_value());
    EXPECT_EQ(a->content_hash, std::string(64, 'b'));
    const auto loaded = store.load(a->id);
    ASSERT_TRUE(loaded.has_value());
    EXPECT_EQ(loaded->parts.size(), 2U) << "old parts must be gone";
    EXPECT_EQ(loaded->arrays[0].values.size(), 3U);
}

TEST(ShapeStore, StoresFailuresLabelsAndMetadata)
{
    TempDir dir;
    ShapeStore store(dir / "s.db", StoreMode::ReadWrite);
    ModelRecord bad;
    bad.path = "/broken.off";
    bad.content_hash = std::string(64, 'c');
    bad.status = ModelStatus::Failed;
    bad.failure = "/broken.off:3: face 0 uses vertex 9";
    store.put(bad);
    EXPECT_TRUE(store.set_label("/broken.off", "Cup"));
    EXPECT_FALSE(store.set_label("/missing.off", "Cup"));
    const auto s = store.summaries();
    ASSERT_EQ(s.size(), 1U);
    EXPECT_EQ(s[0].status, ModelStatus::Failed);
    EXPECT_EQ(s[0].label, std::optional<std::string>("Cup"));
    const auto m = store.load(s[0].id);
    ASSERT_TRUE(m.has_value());
    EXPECT_EQ(m->failure, bad.failure);

    EXPECT_FALSE(store.metadata("frequency").has_value());
    store.set_metadata("frequency", "8");
    store.set_metadata("frequency", "4");
    EXPECT_EQ(store.metadata("frequency"), std::optional<std::string>("4"));
    EXPECT_TRUE(store.remove("/broken.off"));
    EXPECT_FALSE(store.remove("/broken.off"));
    EXPECT_EQ(store.model_count(), 0U);
}

TEST(ShapeStore, RejectsInvalidRecordsWithoutWriting)
{
    TempDir dir;
    ShapeStore store(dir / "s.db", StoreMode::ReadWrite);
    ModelRecord m = sample_model("/a.off", 2, 4);
    m.arrays.push_back({"descriptor.re", {1.0F}});
    EXPECT_THROW(store.put(m), InvalidOptions);
    m = sample_model("/a.off", 2, 4);
    m.arrays[0].values[1] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(store.put(m), InvalidOptions);
    m = sample_model("", 2, 4);
    EXPECT_THROW(store.put(m), InvalidOptions);
    m = sample_model("/a.off", 2, 4);
    m.parts[1].protrusion = std::numeric_limits<double>::infinity();
    EXPECT_THROW(store.put(m), InvalidOptions);
    EXPECT_EQ(store.model_count(), 0U);
}

TEST(ShapeStore, ReadOnlyStoreRefusesWritesAndMissingFiles)
{
    TempDir dir;
    const auto db = dir / "s.db";
    EXPECT_NE(store_error_of([&] {
                  ShapeStore s(db, StoreMode::ReadOnly);
              }).find("no such database"),
              std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(db));
    {
        ShapeStore s(db, StoreMode::ReadWrite);
    }
    ShapeStore ro(db, StoreMode::ReadOnly);
    EXPECT_THROW(ro.put(sample_model("/a.off", 1, 1)), StoreError);
    EXPECT_THROW(ro.set_metadata("k", "v"), StoreError);
}

TEST(ShapeStore, RefusesAFileThatIsNotADatabaseAndLeavesIt)
{
    TempDir dir;
    const auto path = dir / "notes.db";
    const std::string bytes(4096, 'x');
    test::write_bytes(path, bytes);
    const std::string msg =
        store_error_of([&] { ShapeStore s(path, StoreMode::ReadWrite); });
    EXPECT_NE(msg.find("notes.db"), std::string::npos) << msg;
    EXPECT_NE(msg.find("not a salient database"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line";
    EXPECT_EQ(test::read_bytes(path), bytes);
}

TEST(ShapeStore, RefusesAnotherApplicationsDatabase)
{
    TempDir dir;
    const auto path = dir / "other.db";
    raw_exec(path, "CREATE TABLE t(x); INSERT INTO t VALUES (1);");
    const std::string msg =
        store_error_of([&] { ShapeStore s(path, StoreMode::ReadWrite); });
    EXPECT_NE(msg.find("another application"), std::string::npos) << msg;
}

TEST(ShapeStore, RefusesANewerSchema)
{
    TempDir dir;
    const auto path = dir / "s.db";
    {
        ShapeStore s(path, StoreMode::ReadWrite);
        s.put(sample_model("/a.off", 1, 1));
    }
    raw_exec(path, "PRAGMA user_version=" +
                       std::to_string(kStoreSchemaVersion + 1) + ";");
    for (const StoreMode mode : {StoreMode::ReadOnly, StoreMode::ReadWrite})
    {
        const std::string msg =
            store_error_of([&] { ShapeStore s(path, mode); });
        EXPECT_NE(msg.find("newer"), std::string::npos) << msg;
    }
}

TEST(ShapeStore, ReadOnlyOpenOfAnEmptyFileIsRefused)
{
    TempDir dir;
    const auto path = dir / "empty.db";
    test::write_bytes(path, "");
    const std::string msg =
        store_error_of([&] { ShapeStore s(path, StoreMode::ReadOnly); });
    EXPECT_NE(msg.find("empty file"), std::string::npos) << msg;
}

TEST(ShapeStore, OneWriterAtATimeWhileReadersRead)
{
    TempDir dir;
    const auto path = dir / "s.db";
    ShapeStore writer(path, StoreMode::ReadWrite);
    writer.put(sample_model("/a.off", 1, 1));
    const std::string msg =
        store_error_of([&] { ShapeStore s(path, StoreMode::ReadWrite); });
    EXPECT_NE(msg.find("another process is writing"), std::string::npos) << msg;
    ShapeStore reader(path, StoreMode::ReadOnly);
    EXPECT_EQ(reader.model_count(), 1U);
    writer.put(sample_model("/b.off", 1, 1));
    EXPECT_EQ(reader.model_count(), 2U) << "WAL reader sees new commits";
}

TEST(ShapeStore, AKilledWriterLeavesOnlyWholeModels)
{
    TempDir dir;
    const auto path = dir / "s.db";
    {
        ShapeStore s(path, StoreMode::ReadWrite);  // create the schema
    }
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0)
    {
        try
        {
            ShapeStore s(path, StoreMode::ReadWrite);
            for (int i = 0;; ++i)
                s.put(sample_model("/m" + std::to_string(i % 50) + ".off",
                                   1 + i % 7, 2000));
        }
        catch (...)
        {}
        _exit(1);
    }
    // Wait until the child has committed something, then kill it mid-run.
    for (int tries = 0; tries < 500; ++tries)
    {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        ShapeStore r(path, StoreMode::ReadOnly);
        if (r.model_count() >= 3)
            break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(17));
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status));

    // The lock died with the process; every stored model is complete.
    ShapeStore s(path, StoreMode::ReadWrite);
    EXPECT_EQ(s.check_integrity(), "");
    const auto all = s.load_all();
    EXPECT_GE(all.size(), 3U);
    for (const ModelRecord& m : all)
    {
        EXPECT_EQ(m.parts.size(), m.file_size) << m.path;
        ASSERT_EQ(m.arrays.size(), 2U) << m.path;
        EXPECT_EQ(m.arrays[0].values.size(), 2000U) << m.path;
    }
    s.put(sample_model("/after.off", 1, 1));
    EXPECT_TRUE(s.find("/after.off").has_value());
}

TEST(HashFile, MatchesBlake2bKnownAnswer)
{
    TempDir dir;
    test::write_bytes(dir / "abc", "abc");
    const FileHash h = hash_file(dir / "abc");
    EXPECT_EQ(
        h.hex,
        "bddd813c634239723171ef3fee98579b94964e3bb1cb3e427262c8c068d52319");
    EXPECT_EQ(h.size, 3U);
    EXPECT_THROW((void)hash_file(dir / "missing"), IoError);
    // the same hash of the bytes in memory, and of a file larger than the
    // streaming buffer
    EXPECT_EQ(hash_bytes("abc").hex, h.hex);
    EXPECT_EQ(hash_bytes("abc").size, 3U);
    std::string big(200000, '\0');
    for (std::size_t i = 0; i < big.size(); ++i)
        big[i] = static_cast<char>((i * 7919) % 251);
    test::write_bytes(dir / "big", big);
    EXPECT_EQ(hash_bytes(big).hex, hash_file(dir / "big").hex);
    EXPECT_NE(hash_bytes(big.substr(1)).hex, hash_file(dir / "big").hex);
}

}  // namespace
}  // namespace salient::retrieval
