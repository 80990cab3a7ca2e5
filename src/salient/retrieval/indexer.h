// SPDX-License-Identifier: GPL-3.0-or-later
// The indexing pipeline of the retrieval engine (Fig. 3.3): read a mesh,
// decompose it into salient parts with their salience (ch. 2, §3.2.2), map
// it onto the sphere (§3.2.3), place each part on the sphere, build the
// descriptors of eq. (3.1) and their rotation-invariant signatures, compute
// the D2 baseline, and store it all in the shape database (store.h), one
// transaction per model, skipping files whose content and settings are
// unchanged.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "salient/decompose/decomposition.h"
#include "salient/mesh/triangle_mesh.h"
#include "salient/retrieval/d2.h"
#include "salient/retrieval/descriptors.h"
#include "salient/retrieval/laplace_spectrum.h"
#include "salient/retrieval/mu_distribution.h"
#include "salient/retrieval/ratio_distribution.h"
#include "salient/retrieval/sphere_map.h"
#include "salient/retrieval/store.h"

namespace salient::retrieval {

/// Version of what describe_mesh() computes. Part of the settings
/// fingerprint, so a database indexed by an older pipeline is re-indexed
/// rather than mixed with new descriptions. Version 2 added the mu
/// distribution (kMuArrayName), 3 the ratio distribution (kRatioArrayName),
/// 4 the Laplace–Beltrami spectrum (kSpectrumArrayName).
inline constexpr int kDescriptionVersion = 4;

/// Names of the arrays describe_mesh() stores (ModelRecord::arrays).
inline constexpr std::string_view kD2ArrayName = "d2.pdf";
/// The distribution of the geodesic integral mu (mu_distribution.h).
inline constexpr std::string_view kMuArrayName = "mu.pdf";
/// The distribution of geodesic / Euclidean ratios (ratio_distribution.h).
inline constexpr std::string_view kRatioArrayName = "ratio.pdf";
/// The Laplace–Beltrami spectrum, area-normalised eigenvalues ascending
/// (laplace_spectrum.h).
inline constexpr std::string_view kSpectrumArrayName = "spectrum";
/// "descriptor.<channel>" holds the eq. (3.1) values of one channel (graph
/// spread, the seed's), one float per facet.
[[nodiscard]] std::string descriptor_array_name(Channel channel);

/// Options of every stage of the pipeline.
struct DescribeOptions
{
    decompose::DecompositionOptions decomposition{};
    SphereMapOptions sphere{};
    SpreadOptions spread{};
    D2Options d2{};
    /// The mu distribution, from the decomposition's own mu.
    MuDistributionOptions mu{};
    /// The ratio distribution, from the base faces of the decomposition's
    /// eq. (2.2).
    RatioDistributionOptions ratio{};
    /// The Laplace–Beltrami spectrum of the mesh.
    LaplaceSpectrumOptions spectrum{};
    /// Where a part sits on the sphere (§3.2.3 offers both).
    PartAnchor anchor = PartAnchor::Representative;
    /// Include the main body of each component as a part. Choice: yes; the
    /// body is where the limbs attach, so its position carries the
    /// relation of the limbs to it (Fig. 3.8(b) spreads every part).
    bool include_body = true;
    /// Compute the spectrum beside the other stages rather than after them
    /// (the same result either way; not part of the settings). Choice: yes
    /// for one mesh described alone, which then keeps both cores busy
    /// through the decomposition's serial stretches; index_files() turns it
    /// off when it describes several meshes at once, where it only adds
    /// contention (both measured in docs/performance.md).
    bool spectrum_beside = true;

    /// \throw InvalidOptions naming the field and value out of range
    void validate() const;
};

/// A short text identifying the settings that change a description
/// (kDescriptionVersion, spread, sphere, D2, mu, ratio, spectrum and anchor
/// options, and the decomposition's defaults-or-faithful choice); the store
/// keeps it as metadata "settings" and models indexed with other settings
/// are redone.
[[nodiscard]] std::string settings_fingerprint(const DescribeOptions& options);

/// Records the settings in the store's metadata ("settings" fingerprint and
/// the values read_settings() needs), in one transaction each.
/// \throw StoreError if the store is read-only or the write fails
void write_settings(ShapeStore& store, const DescribeOptions& options);

/// The DescribeOptions a store was indexed with (spread, anchor, body,
/// decomposition parameter set and D2 sample count), so that a query mesh is
/// described as the models were; defaults for an empty store.
/// \throw StoreError if a stored value is malformed
[[nodiscard]] DescribeOptions read_settings(const ShapeStore& store);

/// Everything describe_mesh() produced for one mesh.
struct ShapeDescription
{
    /// Statistics, parts and arrays, ready for ShapeStore::put() (path,
    /// hash and label are left for the caller).
    ModelRecord record{};
    /// The descriptor input: one entry per described part, sphere positions
    /// and salience (parts not described, e.g. bodies when include_body is
    /// false, are absent).
    std::vector<SpherePart> parts{};
    D2Histogram d2{};
    MuDistribution mu{};
    RatioDistribution ratio{};
    LaplaceSpectrum spectrum{};
    double distribution_seconds = 0.0;  ///< mu and ratio distributions
    double spectrum_seconds = 0.0;
    SphereMapStats sphere{};
    decompose::DecompositionTimings decomposition_timings{};
    double sphere_seconds = 0.0;
    double d2_seconds = 0.0;
};

/// Describes one mesh.
/// \throw InvalidOptions for bad options
/// \throw InputError if the mesh cannot be decomposed or parameterised (no
///        faces, non-finite coordinates, ...)
[[nodiscard]] ShapeDescription describe_mesh(const mesh::TriangleMesh& mesh,
                                             const DescribeOptions& options);

/// The SphereParts of a stored model (the inverse of what describe_mesh()
/// writes into ModelRecord::parts), with the anchors stored beside them.
[[nodiscard]] std::vector<SpherePart> sphere_parts(const ModelRecord& model,
                                                   bool include_body = true);

/// What happened to one file during index_files().
enum class IndexOutcome : std::uint8_t
{
    Indexed,    ///< described and stored
    Unchanged,  ///< same content hash and settings as stored: skipped
    Failed,     ///< could not be read or described; recorded with the reason
};

/// Progress of index_files(), reported after each file.
struct IndexEvent
{
    std::size_t done = 0;   ///< files finished so far
    std::size_t total = 0;  ///< files to process
    std::string path{};     ///< the file just finished
    IndexOutcome outcome = IndexOutcome::Indexed;
    std::string failure{};  ///< the reason, for Failed
    double seconds = 0.0;   ///< time spent on it
};

/// Options of index_files().
struct IndexOptions
{
    DescribeOptions describe{};
    /// Files described at once (each description is itself parallel);
    /// 0 uses the TBB default concurrency.
    std::size_t jobs = 0;
    /// Class label per file name (the last path component) or per path as
    /// given; applied to indexed and unchanged models.
    std::unordered_map<std::string, std::string> labels{};
    /// Re-describe models even when their hash and settings are unchanged.
    bool force = false;
    /// Called from the storing thread after each file, in input order.
    std::function<void(const IndexEvent&)> on_progress{};

    /// \throw InvalidOptions naming the field and value out of range
    void validate() const;
};

/// Totals of one index_files() run.
struct IndexReport
{
    std::size_t indexed = 0;
    std::size_t unchanged = 0;
    std::size_t failed = 0;
    std::vector<IndexEvent> failures{};  ///< the failed files
    double seconds = 0.0;                ///< wall time
};

/// Indexes `files` into `store`: describes new or changed files in
/// parallel and stores each in its own transaction, in input order, so a
/// run killed at any moment leaves whole models and a rerun continues where
/// it stopped. A file that cannot be read or described is stored as a
/// Failed model with the reason and the run goes on.
/// \param store [in,out] opened ReadWrite
/// \throw InvalidOptions for bad options, StoreError if the store fails
///        (the models stored before stay)
IndexReport index_files(ShapeStore& store,
                        std::span<const std::filesystem::path> files,
                        const IndexOptions& options);

/// The mesh files (.off, .obj, .ply, .stl) under each path: a file is taken
/// as it is, a directory is walked recursively; sorted, without repeats.
/// \throw IoError if a path does not exist
[[nodiscard]] std::vector<std::filesystem::path> collect_mesh_files(
    std::span<const std::filesystem::path> paths);

}  // namespace salient::retrieval
