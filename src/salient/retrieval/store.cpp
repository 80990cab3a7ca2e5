// SPDX-License-Identifier: GPL-3.0-or-later
// SQLite shape database (store.h): schema, migrations, writer lock, one
// transaction per model.
#include "salient/retrieval/store.h"

#include <fcntl.h>
#include <sodium.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <span>
#include <unordered_set>
#include <utility>

#include "salient/core/error.h"
#include "salient/mesh/triangle_mesh.h"

namespace salient::retrieval {
namespace {

static_assert(std::endian::native == std::endian::little,
              "arrays are stored as little-endian float32");

// Migration i takes a database from schema version i to i + 1. Version 0 is
// an empty file. Each runs inside the transaction that also bumps
// user_version, so an interrupted migration leaves the old version intact.
constexpr std::array<std::string_view, kStoreSchemaVersion> kMigrations = {
    R"sql(
CREATE TABLE models(
  id INTEGER PRIMARY KEY,
  path TEXT NOT NULL UNIQUE,
  content_hash TEXT NOT NULL,
  file_size INTEGER NOT NULL,
  label TEXT,
  status TEXT NOT NULL CHECK(status IN ('indexed', 'failed')),
  failure TEXT NOT NULL DEFAULT '',
  vertex_count INTEGER NOT NULL,
  face_count INTEGER NOT NULL,
  component_count INTEGER NOT NULL,
  genus INTEGER,
  area REAL NOT NULL,
  diagonal REAL NOT NULL,
  sphere_path TEXT NOT NULL,
  index_seconds REAL NOT NULL
);
CREATE TABLE parts(
  model_id INTEGER NOT NULL REFERENCES models(id) ON DELETE CASCADE,
  idx INTEGER NOT NULL,
  is_body INTEGER NOT NULL,
  face_count INTEGER NOT NULL,
  area_fraction REAL NOT NULL,
  protrusion REAL NOT NULL,
  boundary_strength REAL NOT NULL,
  relative_size REAL NOT NULL,
  rep_x REAL NOT NULL, rep_y REAL NOT NULL, rep_z REAL NOT NULL,
  com_x REAL NOT NULL, com_y REAL NOT NULL, com_z REAL NOT NULL,
  PRIMARY KEY(model_id, idx)
) WITHOUT ROWID;
CREATE TABLE arrays(
  model_id INTEGER NOT NULL REFERENCES models(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  data BLOB NOT NULL,
  PRIMARY KEY(model_id, name)
) WITHOUT ROWID;
CREATE TABLE metadata(
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL
) WITHOUT ROWID;
)sql",
};

// Milliseconds a reader waits for a writer's commit (and vice versa) before
// SQLite reports the database as busy. Choice: commits are one model each,
// milliseconds long, so 10 s only expires when something is wrong.
constexpr int kBusyTimeoutMs = 10000;

std::string sqlite_message(sqlite3* db, int rc)
{
    const char* msg = db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
    return msg != nullptr ? msg : sqlite3_errstr(rc);
}

// RAII prepared statement with positional binding.
class Statement
{
public:
    Statement(sqlite3* db, std::string_view sql, const std::string& where)
        : db_(db), where_(where)
    {
        const int rc = sqlite3_prepare_v2(
            db, sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr);
        if (rc != SQLITE_OK)
            fail(rc);
    }
    Statement(const Statement&) = delete;
    Statement& operator=(const Statement&) = delete;
    ~Statement() { sqlite3_finalize(stmt_); }

    void bind(int i, std::int64_t v) { check(sqlite3_bind_int64(stmt_, i, v)); }
    void bind(int i, double v) { check(sqlite3_bind_double(stmt_, i, v)); }
    void bind(int i, std::string_view v)
    {
        check(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()),
                                SQLITE_TRANSIENT));
    }
    void bind_null(int i) { check(sqlite3_bind_null(stmt_, i)); }
    void bind_blob(int i, std::span<const float> v)
    {
        // A zero-length blob must not be bound as NULL (NOT NULL column).
        static constexpr char kEmpty = 0;
        const void* data = v.empty() ? static_cast<const void*>(&kEmpty)
                                     : static_cast<const void*>(v.data());
        check(sqlite3_bind_blob64(stmt_, i, data, v.size_bytes(),
                                  SQLITE_TRANSIENT));
    }

    // True while a row is available.
    bool step()
    {
        const int rc = sqlite3_step(stmt_);
        if (rc == SQLITE_ROW)
            return true;
        if (rc == SQLITE_DONE)
            return false;
        fail(rc);
    }
    void run()
    {
        while (step())
        {}
    }
    void reset()
    {
        sqlite3_reset(stmt_);
        sqlite3_clear_bindings(stmt_);
    }

    [[nodiscard]] std::int64_t integer(int c) const
    {
        return sqlite3_column_int64(stmt_, c);
    }
    [[nodiscard]] double real(int c) const
    {
        return sqlite3_column_double(stmt_, c);
    }
    [[nodiscard]] bool is_null(int c) const
    {
        return sqlite3_column_type(stmt_, c) == SQLITE_NULL;
    }
    [[nodiscard]] std::string text(int c) const
    {
        const auto* p = sqlite3_column_text(stmt_, c);
        const int n = sqlite3_column_bytes(stmt_, c);
        return p != nullptr ? std::string(reinterpret_cast<const char*>(p),
                                          static_cast<std::size_t>(n))
                            : std::string();
    }
    [[nodiscard]] std::span<const std::byte> blob(int c) const
    {
        const void* p = sqlite3_column_blob(stmt_, c);
        const int n = sqlite3_column_bytes(stmt_, c);
        if (p == nullptr || n <= 0)
            return {};
        return {static_cast<const std::byte*>(p), static_cast<std::size_t>(n)};
    }

private:
    void check(int rc) const
    {
        if (rc != SQLITE_OK)
            fail(rc);
    }
    [[noreturn]] void fail(int rc) const
    {
        throw StoreError(where_ + ": " + sqlite_message(db_, rc));
    }

    sqlite3* db_ = nullptr;
    sqlite3_stmt* stmt_ = nullptr;
    std::string where_;
};

const char* status_name(ModelStatus s)
{
    return s == ModelStatus::Indexed ? "indexed" : "failed";
}

void check_finite(double v, const char* what)
{
    if (!std::isfinite(v))
        throw InvalidOptions(std::string("ShapeStore::put: ") + what +
                             " is not finite");
}

void validate_record(const ModelRecord& m)
{
    if (m.path.empty())
        throw InvalidOptions("ShapeStore::put: the model path is empty");
    if (m.content_hash.empty())
        throw InvalidOptions("ShapeStore::put: " + m.path +
                             ": the content hash is empty");
    check_finite(m.area, "area");
    check_finite(m.diagonal, "diagonal");
    check_finite(m.index_seconds, "index_seconds");
    for (const PartRecord& p : m.parts)
    {
        check_finite(p.area_fraction, "a part's area_fraction");
        check_finite(p.protrusion, "a part's protrusion");
        check_finite(p.boundary_strength, "a part's boundary_strength");
        check_finite(p.relative_size, "a part's relative_size");
        if (!mesh::all_finite(p.representative_on_sphere) ||
            !mesh::all_finite(p.centroid_on_sphere))
            throw InvalidOptions("ShapeStore::put: " + m.path +
                                 ": a part's sphere position is not finite");
    }
    std::unordered_set<std::string_view> names;
    for (const NamedArray& a : m.arrays)
    {
        if (a.name.empty())
            throw InvalidOptions("ShapeStore::put: " + m.path +
                                 ": an array has an empty name");
        if (!names.insert(a.name).second)
            throw InvalidOptions("ShapeStore::put: " + m.path +
                                 ": array name '" + a.name + "' repeated");
        for (const float v : a.values)
            if (!std::isfinite(v))
                throw InvalidOptions("ShapeStore::put: " + m.path +
                                     ": array '" + a.name +
                                     "' holds a non-finite value");
    }
}

}  // namespace

struct ShapeStore::Impl
{
    std::filesystem::path path;
    std::string where;  // path as text, the prefix of every message
    StoreMode mode = StoreMode::ReadOnly;
    sqlite3* db = nullptr;
    int lock_fd = -1;
    int schema = 0;

    ~Impl() { close(); }

    void close() noexcept
    {
        // The connection first: closing another descriptor of the file while
        // SQLite holds POSIX locks on it would drop those locks.
        if (db != nullptr)
            sqlite3_close_v2(db);
        db = nullptr;
        if (lock_fd >= 0)
            ::close(lock_fd);
        lock_fd = -1;
    }

    [[noreturn]] void fail(const std::string& problem) const
    {
        throw StoreError(where + ": " + problem);
    }

    void exec(std::string_view sql) const
    {
        char* err = nullptr;
        const std::string s(sql);
        const int rc = sqlite3_exec(db, s.c_str(), nullptr, nullptr, &err);
        if (rc != SQLITE_OK)
        {
            std::string msg = err != nullptr ? err : sqlite_message(db, rc);
            sqlite3_free(err);
            fail(msg);
        }
    }

    [[nodiscard]] std::int64_t pragma_integer(std::string_view name) const
    {
        Statement s(db, "PRAGMA " + std::string(name), where);
        return s.step() ? s.integer(0) : 0;
    }

    void require_writable() const
    {
        if (mode != StoreMode::ReadWrite)
            fail("opened read-only");
    }

    // Takes the writer lock: an flock on the database file itself, so it
    // vanishes with the process (a killed indexer never leaves a stale lock).
    void take_writer_lock()
    {
        lock_fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (lock_fd < 0)
            throw StoreError(
                where + ": cannot open for writing: " + std::strerror(errno));
        if (::flock(lock_fd, LOCK_EX | LOCK_NB) != 0)
        {
            const int e = errno;
            ::close(lock_fd);
            lock_fd = -1;
            if (e == EWOULDBLOCK)
                throw StoreError(where +
                                 ": another process is writing to this "
                                 "database; wait for it to finish");
            throw StoreError(where + ": cannot lock: " + std::strerror(e));
        }
    }

    void open_connection()
    {
        const int flags = mode == StoreMode::ReadWrite
                              ? SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE
                              : SQLITE_OPEN_READONLY;
        const int rc = sqlite3_open_v2(path.c_str(), &db,
                                       flags | SQLITE_OPEN_NOMUTEX, nullptr);
        if (rc != SQLITE_OK)
        {
            const std::string msg = sqlite_message(db, rc);
            fail("cannot open: " + msg);
        }
        sqlite3_extended_result_codes(db, 1);
        sqlite3_busy_timeout(db, kBusyTimeoutMs);
    }

    // Reads the header pragmas; the first read of a non-SQLite file fails
    // here with "file is not a database".
    void check_identity_and_migrate()
    {
        std::int64_t app = 0;
        std::int64_t version = 0;
        std::int64_t tables = 0;
        try
        {
            app = pragma_integer("application_id");
            version = pragma_integer("user_version");
            Statement s(db, "SELECT count(*) FROM sqlite_master", where);
            tables = s.step() ? s.integer(0) : 0;
        }
        catch (const StoreError&)
        {
            fail(std::string("not a salient database, or corrupt (") +
                 sqlite3_errmsg(db) + ")");
        }
        const bool is_empty = app == 0 && version == 0 && tables == 0;
        if (!is_empty && app != kStoreApplicationId)
            fail(
                "not a salient database (an SQLite file of another "
                "application)");
        if (version > kStoreSchemaVersion)
            fail("schema version " + std::to_string(version) +
                 " is newer than this salient supports (" +
                 std::to_string(kStoreSchemaVersion) + "); upgrade salient");
        if (version < kStoreSchemaVersion)
        {
            if (mode != StoreMode::ReadWrite)
                fail(is_empty ? std::string("empty file, not a salient "
                                            "database")
                              : "schema version " + std::to_string(version) +
                                    " needs a migration to " +
                                    std::to_string(kStoreSchemaVersion) +
                                    "; open it for writing (salient index) "
                                    "to migrate");
            migrate(static_cast<int>(version));
        }
        schema = kStoreSchemaVersion;
        if (mode == StoreMode::ReadWrite)
        {
            Statement wal(db, "PRAGMA journal_mode=WAL", where);
            if (!wal.step() || wal.text(0) != "wal")
                fail("cannot switch to WAL journal mode");
            exec("PRAGMA synchronous=NORMAL");
        }
        exec("PRAGMA foreign_keys=ON");
    }

    void migrate(int from)
    {
        exec("BEGIN IMMEDIATE");
        try
        {
            for (int v = from; v < kStoreSchemaVersion; ++v)
                exec(kMigrations[static_cast<std::size_t>(v)]);
            exec("PRAGMA application_id=" +
                 std::to_string(kStoreApplicationId));
            exec("PRAGMA user_version=" + std::to_string(kStoreSchemaVersion));
            exec("COMMIT");
        }
        catch (...)
        {
            sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
            throw;
        }
    }

    // Runs `body` in one IMMEDIATE (write) transaction, rolled back on any
    // throw.
    template <typename F>
    auto transaction(F&& body)
    {
        return in_transaction("BEGIN IMMEDIATE", body);
    }

    // Runs `body` in one read transaction: a single snapshot even while a
    // writer commits.
    template <typename F>
    auto snapshot(F&& body) const
    {
        return in_transaction("BEGIN", body);
    }

    template <typename F>
    auto in_transaction(std::string_view begin, F& body) const
    {
        exec(begin);
        try
        {
            auto r = body();
            exec("COMMIT");
            return r;
        }
        catch (...)
        {
            sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
            throw;
        }
    }

    void read_parts(std::int64_t id, ModelRecord& m) const
    {
        Statement s(db,
                    "SELECT is_body, face_count, area_fraction, protrusion, "
                    "boundary_strength, relative_size, rep_x, rep_y, rep_z, "
                    "com_x, com_y, com_z FROM parts WHERE model_id = ? "
                    "ORDER BY idx",
                    where);
        s.bind(1, id);
        while (s.step())
        {
            PartRecord p;
            p.is_body = s.integer(0) != 0;
            p.face_count = static_cast<std::uint32_t>(s.integer(1));
            p.area_fraction = s.real(2);
            p.protrusion = s.real(3);
            p.boundary_strength = s.real(4);
            p.relative_size = s.real(5);
            p.representative_on_sphere = {s.real(6), s.real(7), s.real(8)};
            p.centroid_on_sphere = {s.real(9), s.real(10), s.real(11)};
            m.parts.push_back(p);
        }
    }

    void read_arrays(std::int64_t id, ModelRecord& m) const
    {
        Statement s(db,
                    "SELECT name, data FROM arrays WHERE model_id = ? ORDER "
                    "BY name",
                    where);
        s.bind(1, id);
        while (s.step())
        {
            NamedArray a;
            a.name = s.text(0);
            const std::span<const std::byte> bytes = s.blob(1);
            if (bytes.size() % sizeof(float) != 0)
                fail("model " + std::to_string(id) + ": array '" + a.name +
                     "' has " + std::to_string(bytes.size()) +
                     " bytes, not a whole number of float32 values");
            a.values.resize(bytes.size() / sizeof(float));
            if (!bytes.empty())
                std::memcpy(a.values.data(), bytes.data(), bytes.size());
            m.arrays.push_back(std::move(a));
        }
    }

    static constexpr std::string_view kModelColumns =
        "id, path, content_hash, file_size, label, status, failure, "
        "vertex_count, face_count, component_count, genus, area, diagonal, "
        "sphere_path, index_seconds";

    ModelRecord read_model_row(const Statement& s) const
    {
        ModelRecord m;
        m.id = s.integer(0);
        m.path = s.text(1);
        m.content_hash = s.text(2);
        m.file_size = static_cast<std::uint64_t>(s.integer(3));
        if (!s.is_null(4))
            m.label = s.text(4);
        const std::string status = s.text(5);
        if (status != "indexed" && status != "failed")
            fail("model " + std::to_string(m.id) + ": unknown status '" +
                 status + "'");
        m.status =
            status == "indexed" ? ModelStatus::Indexed : ModelStatus::Failed;
        m.failure = s.text(6);
        m.vertex_count = static_cast<std::uint64_t>(s.integer(7));
        m.face_count = static_cast<std::uint64_t>(s.integer(8));
        m.component_count = static_cast<std::uint32_t>(s.integer(9));
        if (!s.is_null(10))
            m.genus = static_cast<std::int32_t>(s.integer(10));
        m.area = s.real(11);
        m.diagonal = s.real(12);
        m.sphere_path = s.text(13);
        m.index_seconds = s.real(14);
        return m;
    }
};

ShapeStore::ShapeStore(const std::filesystem::path& path, StoreMode mode)
    : impl_(std::make_unique<Impl>())
{
    impl_->path = path;
    impl_->where = path.string();
    impl_->mode = mode;
    if (mode == StoreMode::ReadOnly && !std::filesystem::exists(path))
        impl_->fail("no such database");
    if (mode == StoreMode::ReadWrite)
        impl_->take_writer_lock();
    impl_->open_connection();
    impl_->check_identity_and_migrate();
}

ShapeStore::ShapeStore(ShapeStore&&) noexcept = default;
ShapeStore& ShapeStore::operator=(ShapeStore&&) noexcept = default;
ShapeStore::~ShapeStore() = default;

const std::filesystem::path& ShapeStore::path() const
{
    return impl_->path;
}
StoreMode ShapeStore::mode() const
{
    return impl_->mode;
}
int ShapeStore::schema_version() const
{
    return impl_->schema;
}

std::int64_t ShapeStore::put(const ModelRecord& model)
{
    validate_record(model);
    Impl& s = *impl_;
    s.require_writable();
    return s.transaction([&] {
        {
            Statement del(s.db, "DELETE FROM models WHERE path = ?", s.where);
            del.bind(1, model.path);
            del.run();
        }
        Statement ins(s.db,
                      "INSERT INTO models(path, content_hash, file_size, "
                      "label, status, failure, vertex_count, face_count, "
                      "component_count, genus, area, diagonal, sphere_path, "
                      "index_seconds) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
                      "?, ?, ?, ?)",
                      s.where);
        ins.bind(1, model.path);
        ins.bind(2, model.content_hash);
        ins.bind(3, static_cast<std::int64_t>(model.file_size));
        if (model.label)
            ins.bind(4, *model.label);
        else
            ins.bind_null(4);
        ins.bind(5, std::string_view(status_name(model.status)));
        ins.bind(6, model.failure);
        ins.bind(7, static_cast<std::int64_t>(model.vertex_count));
        ins.bind(8, static_cast<std::int64_t>(model.face_count));
        ins.bind(9, static_cast<std::int64_t>(model.component_count));
        if (model.genus)
            ins.bind(10, static_cast<std::int64_t>(*model.genus));
        else
            ins.bind_null(10);
        ins.bind(11, model.area);
        ins.bind(12, model.diagonal);
        ins.bind(13, model.sphere_path);
        ins.bind(14, model.index_seconds);
        ins.run();
        const std::int64_t id = sqlite3_last_insert_rowid(s.db);

        Statement part(s.db,
                       "INSERT INTO parts VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, "
                       "?, ?, ?, ?, ?)",
                       s.where);
        for (std::size_t i = 0; i < model.parts.size(); ++i)
        {
            const PartRecord& p = model.parts[i];
            part.bind(1, id);
            part.bind(2, static_cast<std::int64_t>(i));
            part.bind(3, std::int64_t{p.is_body ? 1 : 0});
            part.bind(4, static_cast<std::int64_t>(p.face_count));
            part.bind(5, p.area_fraction);
            part.bind(6, p.protrusion);
            part.bind(7, p.boundary_strength);
            part.bind(8, p.relative_size);
            for (int c = 0; c < 3; ++c)
            {
                part.bind(9 + c, p.representative_on_sphere[c]);
                part.bind(12 + c, p.centroid_on_sphere[c]);
            }
            part.run();
            part.reset();
        }
        Statement arr(s.db, "INSERT INTO arrays VALUES (?, ?, ?)", s.where);
        for (const NamedArray& a : model.arrays)
        {
            arr.bind(1, id);
            arr.bind(2, a.name);
            arr.bind_blob(3, a.values);
            arr.run();
            arr.reset();
        }
        return id;
    });
}

bool ShapeStore::set_label(std::string_view path,
                           const std::optional<std::string>& label)
{
    Impl& s = *impl_;
    s.require_writable();
    return s.transaction([&] {
        Statement st(s.db, "UPDATE models SET label = ? WHERE path = ?",
                     s.where);
        if (label)
            st.bind(1, *label);
        else
            st.bind_null(1);
        st.bind(2, path);
        st.run();
        return sqlite3_changes(s.db) > 0;
    });
}

bool ShapeStore::remove(std::string_view path)
{
    Impl& s = *impl_;
    s.require_writable();
    return s.transaction([&] {
        Statement st(s.db, "DELETE FROM models WHERE path = ?", s.where);
        st.bind(1, path);
        st.run();
        return sqlite3_changes(s.db) > 0;
    });
}

std::optional<ModelSummary> ShapeStore::find(std::string_view path) const
{
    const Impl& s = *impl_;
    Statement st(s.db,
                 "SELECT id, path, content_hash, status, label FROM models "
                 "WHERE path = ?",
                 s.where);
    st.bind(1, path);
    if (!st.step())
        return std::nullopt;
    ModelSummary m;
    m.id = st.integer(0);
    m.path = st.text(1);
    m.content_hash = st.text(2);
    m.status =
        st.text(3) == "indexed" ? ModelStatus::Indexed : ModelStatus::Failed;
    if (!st.is_null(4))
        m.label = st.text(4);
    return m;
}

std::optional<ModelRecord> ShapeStore::load(std::int64_t id,
                                            LoadParts what) const
{
    const Impl& s = *impl_;
    return s.snapshot([&] {
        Statement st(s.db,
                     "SELECT " + std::string(Impl::kModelColumns) +
                         " FROM models WHERE id = ?",
                     s.where);
        st.bind(1, id);
        std::optional<ModelRecord> m;
        if (st.step())
        {
            m = s.read_model_row(st);
            s.read_parts(id, *m);
            if (what == LoadParts::Everything)
                s.read_arrays(id, *m);
        }
        return m;
    });
}

std::vector<ModelRecord> ShapeStore::load_all(LoadParts what) const
{
    const Impl& s = *impl_;
    return s.snapshot([&] {
        std::vector<ModelRecord> out;
        Statement st(s.db,
                     "SELECT " + std::string(Impl::kModelColumns) +
                         " FROM models ORDER BY id",
                     s.where);
        while (st.step())
            out.push_back(s.read_model_row(st));
        for (ModelRecord& m : out)
        {
            s.read_parts(m.id, m);
            if (what == LoadParts::Everything)
                s.read_arrays(m.id, m);
        }
        return out;
    });
}

std::vector<ModelSummary> ShapeStore::summaries() const
{
    const Impl& s = *impl_;
    Statement st(s.db,
                 "SELECT id, path, content_hash, status, label FROM models "
                 "ORDER BY id",
                 s.where);
    std::vector<ModelSummary> out;
    while (st.step())
    {
        ModelSummary m;
        m.id = st.integer(0);
        m.path = st.text(1);
        m.content_hash = st.text(2);
        m.status = st.text(3) == "indexed" ? ModelStatus::Indexed
                                           : ModelStatus::Failed;
        if (!st.is_null(4))
            m.label = st.text(4);
        out.push_back(std::move(m));
    }
    return out;
}

std::size_t ShapeStore::model_count() const
{
    Statement st(impl_->db, "SELECT count(*) FROM models", impl_->where);
    return st.step() ? static_cast<std::size_t>(st.integer(0)) : 0;
}

std::optional<std::string> ShapeStore::metadata(std::string_view key) const
{
    Statement st(impl_->db, "SELECT value FROM metadata WHERE key = ?",
                 impl_->where);
    st.bind(1, key);
    if (!st.step())
        return std::nullopt;
    return st.text(0);
}

void ShapeStore::set_metadata(std::string_view key, std::string_view value)
{
    Impl& s = *impl_;
    s.require_writable();
    s.transaction([&] {
        Statement st(s.db,
                     "INSERT INTO metadata(key, value) VALUES (?, ?) ON "
                     "CONFLICT(key) DO UPDATE SET value = excluded.value",
                     s.where);
        st.bind(1, key);
        st.bind(2, value);
        st.run();
        return 0;
    });
}

std::string ShapeStore::check_integrity() const
{
    Statement st(impl_->db, "PRAGMA integrity_check", impl_->where);
    const std::string first = st.step() ? st.text(0) : std::string("no answer");
    return first == "ok" ? std::string() : first;
}

namespace {

std::string digest_hex(crypto_generichash_state& state)
{
    std::array<unsigned char, crypto_generichash_BYTES> digest{};
    crypto_generichash_final(&state, digest.data(), digest.size());
    std::array<char, 2 * crypto_generichash_BYTES + 1> hex{};
    sodium_bin2hex(hex.data(), hex.size(), digest.data(), digest.size());
    return hex.data();
}

}  // namespace

FileHash hash_bytes(std::string_view bytes)
{
    if (sodium_init() < 0)
        throw IoError("libsodium could not be initialised");
    crypto_generichash_state state;
    crypto_generichash_init(&state, nullptr, 0, crypto_generichash_BYTES);
    crypto_generichash_update(
        &state, reinterpret_cast<const unsigned char*>(bytes.data()),
        static_cast<unsigned long long>(bytes.size()));
    FileHash out;
    out.size = bytes.size();
    out.hex = digest_hex(state);
    return out;
}

FileHash hash_file(const std::filesystem::path& path)
{
    if (sodium_init() < 0)
        throw IoError("libsodium could not be initialised");
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw IoError(path.string() + ": cannot open for reading");
    crypto_generichash_state state;
    crypto_generichash_init(&state, nullptr, 0, crypto_generichash_BYTES);
    std::array<char, 1 << 16> buf{};
    FileHash out;
    while (in)
    {
        in.read(buf.data(), buf.size());
        const std::streamsize n = in.gcount();
        if (n <= 0)
            break;
        crypto_generichash_update(
            &state, reinterpret_cast<const unsigned char*>(buf.data()),
            static_cast<unsigned long long>(n));
        out.size += static_cast<std::uint64_t>(n);
    }
    if (in.bad())
        throw IoError(path.string() + ": read failed");
    out.hex = digest_hex(state);
    return out;
}

}  // namespace salient::retrieval
