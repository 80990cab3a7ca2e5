// SPDX-License-Identifier: GPL-3.0-or-later
// The shape database of the retrieval engine (ch. 3, Fig. 3.3's "database"):
// one SQLite file holding every indexed model (path, content hash,
// statistics, class label), its parts with their salience (§3.2.2) and
// sphere positions (§3.2.3), and named float arrays (descriptors of eq. 3.1,
// rotation-invariant signatures, D2 histograms). The schema is versioned
// (PRAGMA user_version) with migrations, and marked with an application id
// so a foreign SQLite file is refused rather than written into.
//
// Durability: every put() is one transaction, so a process killed at any
// moment leaves each model either wholly present or absent; the database
// runs in WAL mode, so readers query while a writer indexes. One writer at a
// time: opening for writing takes an exclusive advisory lock (flock) on the
// database file, and a second writer gets a StoreError at once instead of
// waiting or interleaving.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace salient::retrieval {

/// Schema version this build writes and reads (PRAGMA user_version).
inline constexpr int kStoreSchemaVersion = 1;
/// PRAGMA application_id of salient databases: "SLNT" in ASCII.
inline constexpr std::int32_t kStoreApplicationId = 0x534C4E54;

/// How a store is opened.
enum class StoreMode : std::uint8_t
{
    /// Read only; the file must exist and be a salient database of this
    /// schema version.
    ReadOnly,
    /// Read and write; creates the file if missing, migrates an older schema,
    /// and takes the writer lock.
    ReadWrite,
};

/// What happened when a model was indexed.
enum class ModelStatus : std::uint8_t
{
    Indexed,  ///< parts, descriptors and signatures stored
    Failed,   ///< could not be read, decomposed or parameterised; see failure
};

/// One part of a decomposed model (decompose/decomposition.h,
/// decompose/part_salience.h) with where it lies on the sphere.
struct PartRecord
{
    bool is_body = false;            ///< the main body (no salience of its own)
    std::uint32_t face_count = 0;    ///< faces of the part
    double area_fraction = 0.0;      ///< part area / mesh area, [0, 1]
    double protrusion = 0.0;         ///< V^pro of eq. (3.1), [0, 1]
    double boundary_strength = 0.0;  ///< V^bs of eq. (3.1), [0, 1]
    double relative_size = 0.0;      ///< V^rs of eq. (3.1), [0, 1]
    /// The part's salient representative mapped to the unit sphere.
    Eigen::Vector3d representative_on_sphere = Eigen::Vector3d::Zero();
    /// Centre of mass of the part's region on the sphere (unit length).
    Eigen::Vector3d centroid_on_sphere = Eigen::Vector3d::Zero();

    bool operator==(const PartRecord&) const = default;
};

/// A named array of float32 values (a descriptor channel, a signature, a
/// histogram). Names are chosen by the indexer, e.g. "descriptor.re".
struct NamedArray
{
    std::string name{};
    std::vector<float> values{};

    bool operator==(const NamedArray&) const = default;
};

/// Everything stored about one model.
struct ModelRecord
{
    /// Row id, assigned by the store (0 before the first put()).
    std::int64_t id = 0;
    /// The file as it was indexed (absolute, lexically normal).
    std::string path{};
    /// Lower-case hex BLAKE2b-256 of the file's bytes (hash_file()).
    std::string content_hash{};
    std::uint64_t file_size = 0;  ///< bytes
    /// Class label (for evaluation), if one was given.
    std::optional<std::string> label{};
    ModelStatus status = ModelStatus::Indexed;
    /// Why indexing failed (one line), empty when Indexed.
    std::string failure{};
    std::uint64_t vertex_count = 0;
    std::uint64_t face_count = 0;
    std::uint32_t component_count = 0;
    /// Genus of a closed manifold mesh, nullopt otherwise.
    std::optional<std::int32_t> genus{};
    double area = 0.0;      ///< surface area, model units squared
    double diagonal = 0.0;  ///< bounding-box diagonal, model units
    /// How the mesh was mapped to the sphere (sphere_map.h), e.g. "genus0".
    std::string sphere_path{};
    double index_seconds = 0.0;  ///< wall time spent indexing it
    std::vector<PartRecord> parts{};
    std::vector<NamedArray> arrays{};

    bool operator==(const ModelRecord&) const = default;
};

/// The key facts of a stored model, without its parts and arrays.
struct ModelSummary
{
    std::int64_t id = 0;
    std::string path{};
    std::string content_hash{};
    ModelStatus status = ModelStatus::Indexed;
    std::optional<std::string> label{};
};

/// What load() and load_all() read.
enum class LoadParts : std::uint8_t
{
    Everything,     ///< the record, its parts and every array
    WithoutArrays,  ///< the record and its parts
};

/// An open shape database.
///
/// Not thread-safe: use one ShapeStore per thread (SQLite connections are
/// cheap, and WAL lets readers run beside the one writer).
class ShapeStore
{
public:
    /// Opens (or, for ReadWrite, creates) the database at `path`.
    /// \throw StoreError naming the file if it cannot be opened, is not an
    ///        SQLite database or is corrupt, is an SQLite database of another
    ///        application, has a newer schema version than kStoreSchemaVersion
    ///        (or an older one when opened ReadOnly), or (ReadWrite) another
    ///        process holds the writer lock
    ShapeStore(const std::filesystem::path& path, StoreMode mode);
    ShapeStore(const ShapeStore&) = delete;
    ShapeStore& operator=(const ShapeStore&) = delete;
    ShapeStore(ShapeStore&&) noexcept;
    ShapeStore& operator=(ShapeStore&&) noexcept;
    /// Closes the connection, then releases the writer lock.
    ~ShapeStore();

    /// The database file.
    [[nodiscard]] const std::filesystem::path& path() const;
    /// The mode it was opened in.
    [[nodiscard]] StoreMode mode() const;

    /// Stores `model`, replacing any model with the same path, in one
    /// transaction (all or nothing).
    /// \return the model's row id
    /// \throw InvalidOptions for an empty path or content hash, an array
    ///        with an empty or repeated name, or a non-finite number
    /// \throw StoreError if the store is read-only or the write fails (the
    ///        database is then unchanged)
    std::int64_t put(const ModelRecord& model);

    /// Sets (or, with nullopt, clears) the label of the model at `path`.
    /// \return false if no model has that path
    /// \throw StoreError if read-only or the write fails
    bool set_label(std::string_view path,
                   const std::optional<std::string>& label);

    /// Removes the model at `path` (with its parts and arrays).
    /// \return false if no model has that path
    /// \throw StoreError if read-only or the write fails
    bool remove(std::string_view path);

    /// The model stored for `path`, without parts or arrays.
    [[nodiscard]] std::optional<ModelSummary> find(std::string_view path) const;

    /// The model with row id `id`.
    /// \throw StoreError if the read fails or a stored array is malformed
    [[nodiscard]] std::optional<ModelRecord> load(
        std::int64_t id, LoadParts what = LoadParts::Everything) const;

    /// Every model, in row id order.
    /// \throw StoreError if the read fails or a stored array is malformed
    [[nodiscard]] std::vector<ModelRecord> load_all(
        LoadParts what = LoadParts::Everything) const;

    /// Summaries of every model, in row id order.
    [[nodiscard]] std::vector<ModelSummary> summaries() const;

    /// Number of models (indexed and failed).
    [[nodiscard]] std::size_t model_count() const;

    /// A value of the database-wide metadata (for instance the descriptor
    /// parameters the models were indexed with), if set.
    [[nodiscard]] std::optional<std::string> metadata(
        std::string_view key) const;
    /// Sets a metadata value, in its own transaction.
    /// \throw StoreError if read-only or the write fails
    void set_metadata(std::string_view key, std::string_view value);

    /// The schema version of the open database (kStoreSchemaVersion once
    /// opened).
    [[nodiscard]] int schema_version() const;

    /// Runs SQLite's integrity check.
    /// \return empty if the database is sound, otherwise the first problem
    [[nodiscard]] std::string check_integrity() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// BLAKE2b-256 of a file's bytes, as 64 lower-case hex digits, and its size.
struct FileHash
{
    std::string hex{};
    std::uint64_t size = 0;
};

/// Hashes a file (libsodium crypto_generichash, streamed).
/// \throw IoError naming the file if it cannot be read
[[nodiscard]] FileHash hash_file(const std::filesystem::path& path);
/// The same hash of bytes in memory (what hash_file() gives for a file
/// holding them).
[[nodiscard]] FileHash hash_bytes(std::string_view bytes);

}  // namespace salient::retrieval
