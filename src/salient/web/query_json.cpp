// SPDX-License-Identifier: GPL-3.0-or-later
// The salient.query/1 document (query_json.h), shared by `salient query`
// and the web server.
#include "salient/web/query_json.h"

#include <algorithm>
#include <filesystem>

#include "salient/core/error.h"

namespace salient::web {

using nlohmann::json;
using namespace salient::retrieval;

SearchOptions QueryParameters::search_options() const
{
    SearchOptions o;
    const std::optional<Strategy> s = strategy_from_string(strategy);
    if (!s)
        throw InvalidOptions("unknown strategy '" + strategy + "' (" +
                             strategy_names(", ") + ")");
    o.strategy = *s;
    if (rotation == "table" || rotation == "hybrid")
        o.rotation = RotationSearch::Table;
    else if (rotation == "accurate")
        o.rotation = RotationSearch::Accurate;
    else
        throw InvalidOptions("unknown rotation search '" + rotation +
                             "' (table, accurate, hybrid)");
    if (rotation == "hybrid")
    {
        if (rerank < 1)
            throw InvalidOptions("rerank must be >= 1, got 0");
        o.accurate_rerank = rerank;
    }
    o.mirroring = mirroring ? Mirroring::Include : Mirroring::Exclude;
    o.top = top;
    o.refine = refine;
    o.d2_weight = d2_weight;
    o.validate();
    return o;
}

std::optional<std::size_t> find_entry(const SearchIndex& index, std::int64_t id)
{
    const auto entries = index.entries();
    const auto it =
        std::find_if(entries.begin(), entries.end(),
                     [&](const SearchEntry& e) { return e.id == id; });
    if (it == entries.end())
        return std::nullopt;
    return static_cast<std::size_t>(it - entries.begin());
}

QueryOutcome query_by_entry(const SearchIndex& index, std::size_t entry,
                            const SearchOptions& options)
{
    const SearchEntry& e = index.entries()[entry];
    QueryOutcome out;
    out.result = index.query_entry(entry, options);
    out.query = {{"id", e.id}, {"path", e.path}};
    return out;
}

SearchEntry describe_query(const mesh::TriangleMesh& mesh,
                           const std::string& name,
                           const DescribeOptions& settings)
{
    ShapeDescription d;
    try
    {
        d = describe_mesh(mesh, settings);
    }
    catch (const InputError& e)
    {
        throw InputError(std::filesystem::path(name), {},
                         std::string("cannot be described: ") + e.problem());
    }
    SearchEntry q;
    q.path = name;
    q.parts = std::move(d.parts);
    q.d2 = std::move(d.d2.pdf);
    q.mu = std::move(d.mu.pdf);
    q.ratio = std::move(d.ratio.pdf);
    q.spectrum = std::move(d.spectrum.eigenvalues);
    return q;
}

QueryOutcome query_by_description(const SearchIndex& index,
                                  const SearchEntry& query,
                                  const SearchOptions& options)
{
    QueryOutcome out;
    out.result = index.query(query, options);
    out.query = {{"path", query.path}, {"parts", query.parts.size()}};
    return out;
}

QueryOutcome query_by_mesh(const SearchIndex& index,
                           const mesh::TriangleMesh& mesh,
                           const std::string& name,
                           const DescribeOptions& settings,
                           const SearchOptions& options)
{
    return query_by_description(index, describe_query(mesh, name, settings),
                                options);
}

json match_json(const SearchIndex& index, const SearchMatch& match,
                std::size_t rank)
{
    const SearchEntry& e = index.entries()[match.index];
    json j = {{"rank", rank},
              {"id", match.id},
              {"path", e.path},
              {"score", match.score},
              {"coarse_score", match.coarse_score},
              {"refined", match.is_refined}};
    j["label"] = e.label ? json(*e.label) : json(nullptr);
    return j;
}

json query_json(const QueryParameters& parameters, std::string_view database,
                const SearchIndex& index, const QueryOutcome& outcome,
                double load_seconds, double query_seconds)
{
    const SearchResult& result = outcome.result;
    json out = {
        {"schema", kQuerySchema},
        {"database", database},
        {"strategy", parameters.strategy},
        {"rotation", parameters.rotation},
        {"rerank", parameters.rotation == "hybrid" ? json(parameters.rerank)
                                                   : json(nullptr)},
        {"mirroring", parameters.mirroring},
        {"top", parameters.top},
        {"refine", parameters.refine},
        {"query", outcome.query},
        {"candidates", result.candidates},
        {"exact_evaluations", result.exact_evaluations},
        {"load_seconds", load_seconds},
        {"query_seconds", query_seconds}};
    json results = json::array();
    for (std::size_t i = 0; i < result.matches.size(); ++i)
        results.push_back(match_json(index, result.matches[i], i + 1));
    out["results"] = results;
    return out;
}

}  // namespace salient::web
