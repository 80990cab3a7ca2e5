// SPDX-License-Identifier: GPL-3.0-or-later
// The query of the retrieval user interface (§3.3, the operating view of
// Fig. 3.10) as both front ends speak it: parameters as a user gives them
// (command-line options or URL parameters), the query run against a loaded
// SearchIndex (a stored model by id, or a mesh described with the
// database's settings), and the answer as JSON of schema salient.query/1
// (docs/cli.md). `salient query --json` and `GET /api/query` print the
// same document, built here once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "salient/mesh/triangle_mesh.h"
#include "salient/retrieval/indexer.h"
#include "salient/retrieval/search.h"

namespace salient::web {

/// Schema name of the query document.
inline constexpr std::string_view kQuerySchema = "salient.query/1";

/// A query's parameters as text, the way a user gives them.
struct QueryParameters
{
    /// relation, protrusion, boundary, size, combined, d2, combined-d2, mu,
    /// d2-mu, combined-d2-mu, ratio, d2-mu-ratio, combined-d2-mu-ratio,
    /// spectrum, d2-mu-ratio-spectrum or combined-d2-mu-ratio-spectrum
    /// (retrieval::to_string(Strategy)). Choice:
    /// combined-d2-mu-ratio-spectrum, the best ranking measured on psb-dev
    /// (FT, ST, DCG) and within the latency target with the tables
    /// (docs/retrieval.md).
    std::string strategy = "combined-d2-mu-ratio-spectrum";
    /// Rotation search of eq. (3.3): "table" (the seed's correspondence
    /// tables, eq. 3.4), "accurate", or "hybrid" (the tables, then the
    /// best `rerank` ranked again by the accurate search:
    /// SearchOptions::accurate_rerank).
    std::string rotation = "table";
    /// Models the hybrid search ranks again, >= 1.
    std::size_t rerank = retrieval::kDefaultAccurateRerank;
    /// Match mirror images too.
    bool mirroring = true;
    /// Results, >= 1.
    std::size_t top = retrieval::kDefaultTopCount;
    /// m of §3.3.2, >= 1: coarse results the fine strategies re-rank.
    std::size_t refine = retrieval::kDefaultFineCount;
    /// Weight of D2 in combined-d2 (of the global descriptors together in
    /// the other combined-d2-... strategies), [0, 1].
    double d2_weight = retrieval::kDefaultD2Weight;

    /// The search options these parameters name, validated.
    /// \throw InvalidOptions naming an unknown strategy or rotation search
    ///        (with the accepted names), or a value out of range
    [[nodiscard]] retrieval::SearchOptions search_options() const;
};

/// The ranking of one query and the document's `query` object.
struct QueryOutcome
{
    retrieval::SearchResult result{};
    /// `{"id", "path"}` for a stored model, `{"path", "parts"}` for a mesh.
    nlohmann::json query = nlohmann::json::object();
};

/// The position in index.entries() of the entry with store id `id`.
/// \return nullopt if no indexed model has that id (unknown, or failed)
[[nodiscard]] std::optional<std::size_t> find_entry(
    const retrieval::SearchIndex& index, std::int64_t id);

/// Ranks the index against its entry `entry`, leaving it out of the
/// ranking (SearchIndex::query_entry()).
/// \pre entry < index.size()
/// \throw InvalidOptions for bad options
[[nodiscard]] QueryOutcome query_by_entry(
    const retrieval::SearchIndex& index, std::size_t entry,
    const retrieval::SearchOptions& options);

/// Describes `mesh` with the database's settings (read_settings()) as a
/// query: its parts and distributions, with `name` as its path.
/// \throw InputError "name: cannot be described: ..." if the mesh cannot be
///        decomposed or mapped to the sphere
[[nodiscard]] retrieval::SearchEntry describe_query(
    const mesh::TriangleMesh& mesh, const std::string& name,
    const retrieval::DescribeOptions& settings);

/// Ranks every entry against a described query (describe_query()); the
/// document's query object is `{"path", "parts"}`.
/// \throw InvalidOptions for bad options
[[nodiscard]] QueryOutcome query_by_description(
    const retrieval::SearchIndex& index, const retrieval::SearchEntry& query,
    const retrieval::SearchOptions& options);

/// Describes `mesh` with the database's settings (read_settings()) and
/// ranks every entry against it (describe_query(), then
/// query_by_description()).
/// \param name [in] how the query is named in messages and in the
///             document's query.path (a file name, an upload's name)
/// \throw InputError "name: cannot be described: ..." if the mesh cannot be
///        decomposed or mapped to the sphere
/// \throw InvalidOptions for bad options
[[nodiscard]] QueryOutcome query_by_mesh(
    const retrieval::SearchIndex& index, const mesh::TriangleMesh& mesh,
    const std::string& name, const retrieval::DescribeOptions& settings,
    const retrieval::SearchOptions& options);

/// One ranked result: rank (from 1), id, path, label (string or null),
/// score, coarse_score and refined.
[[nodiscard]] nlohmann::json match_json(const retrieval::SearchIndex& index,
                                        const retrieval::SearchMatch& match,
                                        std::size_t rank);

/// The whole salient.query/1 document (docs/cli.md).
/// \param parameters [in] echoed as given (strategy, rotation, mirroring,
///                   top, refine)
/// \param database   [in] the database file as the user named it
/// \param load_seconds, query_seconds [in] wall times reported
[[nodiscard]] nlohmann::json query_json(const QueryParameters& parameters,
                                        std::string_view database,
                                        const retrieval::SearchIndex& index,
                                        const QueryOutcome& outcome,
                                        double load_seconds,
                                        double query_seconds);

}  // namespace salient::web
