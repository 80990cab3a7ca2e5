// SPDX-License-Identifier: GPL-3.0-or-later
// The retrieval commands (seed ch. 3): `salient index` describes meshes into
// a shape database, `salient query` ranks the database against a mesh or a
// stored model, `salient eval retrieval` scores every strategy by
// leave-one-out against class labels. The JSON forms (schemas
// salient.query/1 and salient.eval.retrieval/1) are documented in
// docs/cli.md.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <tbb/parallel_for.h>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "salient/core/atomic_file.h"
#include "salient/core/clock.h"
#include "salient/core/error.h"
#include "salient/mesh/io.h"
#include "salient/retrieval/evaluation.h"
#include "salient/retrieval/indexer.h"
#include "salient/retrieval/search.h"
#include "salient/retrieval/store.h"
#include "salient/web/query_json.h"

namespace salient::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace salient::retrieval;

// Class labels by file name from a CSV file (evaluation.h format).
std::unordered_map<std::string, std::string> labels_by_name(
    const std::string& csv)
{
    std::unordered_map<std::string, std::string> out;
    if (csv.empty())
        return out;
    for (const ClassLabel& l : read_class_labels(csv))
        out[fs::path(l.model).filename().string()] = l.label;
    return out;
}

// ---------------------------------------------------------------- index

struct IndexArgs
{
    std::vector<std::string> paths;
    std::string db;
    std::string labels;
    std::size_t jobs = 0;
    bool force = false;
    bool faithful = false;
    bool quiet = false;
    std::optional<std::size_t> d2_pairs;
};

int run_index(const IndexArgs& a)
{
    std::vector<fs::path> roots(a.paths.begin(), a.paths.end());
    const std::vector<fs::path> files = collect_mesh_files(roots);
    IndexOptions opt;
    if (a.faithful)
        opt.describe.decomposition =
            decompose::DecompositionOptions::faithful();
    if (a.d2_pairs)
        opt.describe.d2.pairs = *a.d2_pairs;
    opt.jobs = a.jobs;
    opt.force = a.force;
    opt.labels = labels_by_name(a.labels);
    const bool is_tty = isatty(STDERR_FILENO) != 0 && !a.quiet;
    opt.on_progress = [&](const IndexEvent& e) {
        if (e.outcome == IndexOutcome::Failed)
            std::fprintf(stderr, "%ssalient: warning: %s\n", is_tty ? "\r" : "",
                         e.failure.c_str());
        if (is_tty)
            std::fprintf(stderr, "\r[%zu/%zu] %s (%.2f s)\x1b[K", e.done,
                         e.total, fs::path(e.path).filename().c_str(),
                         e.seconds);
    };
    ShapeStore store(a.db, StoreMode::ReadWrite);
    const IndexReport r = index_files(store, files, opt);
    if (is_tty)
        std::fprintf(stderr, "\n");
    if (!a.quiet)
        std::printf(
            "%s: %zu indexed, %zu unchanged, %zu failed (%zu models in the "
            "database) in %.1f s\n",
            a.db.c_str(), r.indexed, r.unchanged, r.failed, store.model_count(),
            r.seconds);
    // Failures are recorded in the database and do not stop the run; the
    // exit code still tells a script that some input was bad.
    return r.failed == 0 ? kExitOk : kExitBadInput;
}

// ---------------------------------------------------------------- query

struct QueryArgs
{
    std::string mesh;
    std::int64_t id = 0;
    std::string db;
    // the web interface's default too
    std::string strategy = web::QueryParameters{}.strategy;
    std::string rotation = "table";
    std::size_t rerank = kDefaultAccurateRerank;
    std::size_t top = kDefaultTopCount;
    std::size_t refine = kDefaultFineCount;
    double d2_weight = kDefaultD2Weight;
    bool no_mirror = false;
    bool json = false;
};

SearchOptions search_options(const std::string& strategy,
                             const std::string& rotation, std::size_t rerank,
                             bool no_mirror)
{
    return web::QueryParameters{.strategy = strategy,
                                .rotation = rotation,
                                .rerank = rerank,
                                .mirroring = !no_mirror}
        .search_options();
}

int run_query(const QueryArgs& a, bool by_id)
{
    const auto t0 = Clock::now();
    const web::QueryParameters parameters{.strategy = a.strategy,
                                          .rotation = a.rotation,
                                          .rerank = a.rerank,
                                          .mirroring = !a.no_mirror,
                                          .top = a.top,
                                          .refine = a.refine,
                                          .d2_weight = a.d2_weight};
    const SearchOptions opt = parameters.search_options();

    const ShapeStore store(a.db, StoreMode::ReadOnly);
    const DescribeOptions settings = read_settings(store);
    const SearchIndex index = SearchIndex::from_store(
        store, settings.spread, settings.anchor, settings.include_body);
    const double load_seconds = seconds_since(t0);

    const auto t1 = Clock::now();
    web::QueryOutcome outcome;
    if (by_id)
    {
        const std::optional<std::size_t> entry = web::find_entry(index, a.id);
        if (!entry)
            throw InputError(a.db + ": no indexed model with id " +
                             std::to_string(a.id));
        outcome = web::query_by_entry(index, *entry, opt);
    }
    else
    {
        const mesh::MeshFile file = mesh::read_mesh(a.mesh);
        outcome = web::query_by_mesh(index, file.mesh, a.mesh, settings, opt);
    }
    const double query_seconds = seconds_since(t1);
    const SearchResult& result = outcome.result;

    if (a.json)
    {
        const nlohmann::json out = web::query_json(
            parameters, a.db, index, outcome, load_seconds, query_seconds);
        std::printf("%s\n", out.dump(2).c_str());
        return kExitOk;
    }
    std::printf("%-4s %-8s %-6s %-16s %s\n", "rank", "score", "id", "label",
                "path");
    for (std::size_t i = 0; i < result.matches.size(); ++i)
    {
        const SearchMatch& m = result.matches[i];
        const SearchEntry& e = index.entries()[m.index];
        std::printf("%-4zu %-8.4f %-6lld %-16s %s\n", i + 1, m.score,
                    static_cast<long long>(m.id),
                    e.label ? e.label->c_str() : "-", e.path.c_str());
    }
    std::printf("%zu candidates, %zu exact rotation searches, %.3f s\n",
                result.candidates, result.exact_evaluations, query_seconds);
    return kExitOk;
}

// ------------------------------------------------------- eval retrieval

struct EvalArgs
{
    std::string db;
    std::string labels;
    std::string strategies = strategy_names(",");
    std::string rotation = "table";
    std::size_t rerank = kDefaultAccurateRerank;
    std::size_t refine = kDefaultFineCount;
    double d2_weight = kDefaultD2Weight;
    bool no_mirror = false;
    std::string csv;
    std::string svg;
    bool json = false;
};

std::vector<std::string> split_list(const std::string& s)
{
    std::vector<std::string> out;
    std::size_t at = 0;
    while (at <= s.size())
    {
        const std::size_t comma = std::min(s.find(',', at), s.size());
        if (comma > at)
            out.push_back(s.substr(at, comma - at));
        at = comma + 1;
    }
    return out;
}

json scores_json(const RetrievalScores& s)
{
    return {{"queries", s.queries},    {"nn", s.nearest_neighbor},
            {"ft", s.first_tier},      {"st", s.second_tier},
            {"e", s.e_measure},        {"dcg", s.dcg},
            {"precision", s.precision}};
}

std::string csv_row(const std::string& strategy, const std::string& cls,
                    const RetrievalScores& s)
{
    std::string row = strategy + "," + cls + "," + std::to_string(s.queries);
    for (const double v :
         {s.nearest_neighbor, s.first_tier, s.second_tier, s.e_measure, s.dcg})
    {
        std::array<char, 32> buf{};
        std::snprintf(buf.data(), buf.size(), ",%.6f", v);
        row += buf.data();
    }
    for (const double v : s.precision)
    {
        std::array<char, 32> buf{};
        std::snprintf(buf.data(), buf.size(), ",%.6f", v);
        row += buf.data();
    }
    return row + "\n";
}

int run_eval(const EvalArgs& a)
{
    const ShapeStore store(a.db, StoreMode::ReadOnly);
    const DescribeOptions settings = read_settings(store);
    const SearchIndex index = SearchIndex::from_store(
        store, settings.spread, settings.anchor, settings.include_body);
    const std::unordered_map<std::string, std::string> csv_labels =
        labels_by_name(a.labels);
    std::vector<std::string> labels;
    for (const SearchEntry& e : index.entries())
    {
        const std::string name = fs::path(e.path).filename().string();
        if (const auto it = csv_labels.find(name); it != csv_labels.end())
            labels.push_back(it->second);
        else
            labels.push_back(e.label.value_or(""));
    }
    // The sphere-map path of each model (genus0, cut, proxy): the
    // evaluation is also broken down by it.
    std::vector<std::string> paths;
    paths.reserve(index.size());
    for (const SearchEntry& e : index.entries())
        paths.push_back(e.sphere_path);
    const std::size_t labelled = static_cast<std::size_t>(
        std::count_if(labels.begin(), labels.end(),
                      [](const std::string& l) { return !l.empty(); }));
    if (labelled < 2)
        throw InputError(a.db +
                         ": fewer than two labelled models (give "
                         "--labels CSV or index with --labels)");

    json out = {
        {"schema", "salient.eval.retrieval/1"},
        {"database", a.db},
        {"models", index.size()},
        {"rotation", a.rotation},
        {"rerank", a.rotation == "hybrid" ? json(a.rerank) : json(nullptr)},
        {"mirroring", !a.no_mirror},
        {"refine", a.refine}};
    json strategies = json::array();
    std::string csv =
        "strategy,class,queries,nn,ft,st,e,dcg,p0,p10,p20,p30,p40,p50,p60,"
        "p70,p80,p90,p100\n";
    std::vector<PrecisionRecallCurve> curves;
    if (!a.json)
        std::printf("%-12s %6s %6s %6s %6s %6s %9s\n", "strategy", "NN", "FT",
                    "ST", "E", "DCG", "query(s)");
    for (const std::string& name : split_list(a.strategies))
    {
        SearchOptions opt =
            search_options(name, a.rotation, a.rerank, a.no_mirror);
        opt.refine = a.refine;
        opt.d2_weight = a.d2_weight;
        opt.top = std::max<std::size_t>(index.size() - 1, 1);
        const auto t0 = Clock::now();
        std::vector<std::vector<std::uint32_t>> rankings(index.size());
        tbb::parallel_for(std::size_t{0}, index.size(), [&](std::size_t q) {
            const SearchResult r = index.query_entry(q, opt);
            rankings[q].reserve(r.matches.size());
            for (const SearchMatch& m : r.matches)
                rankings[q].push_back(static_cast<std::uint32_t>(m.index));
        });
        const double per_query =
            seconds_since(t0) / static_cast<double>(index.size());
        const RetrievalEvaluation e =
            evaluate_retrieval(rankings, labels, paths);
        const RetrievalScores& s = e.overall;
        if (!a.json)
            std::printf("%-12s %6.3f %6.3f %6.3f %6.3f %6.3f %9.4f\n",
                        name.c_str(), s.nearest_neighbor, s.first_tier,
                        s.second_tier, s.e_measure, s.dcg, per_query);
        json classes = json::array();
        csv += csv_row(name, "all", e.overall);
        csv += csv_row(name, "class-mean", e.class_mean);
        for (const ClassScores& c : e.classes)
        {
            classes.push_back({{"label", c.label},
                               {"size", c.size},
                               {"scores", scores_json(c.scores)}});
            csv += csv_row(name, c.label, c.scores);
        }
        json by_path = json::array();
        for (const GroupScores& g : e.groups)
        {
            by_path.push_back({{"sphere_path", g.group},
                               {"size", g.size},
                               {"scores", scores_json(g.scores)}});
            csv += csv_row(name, "path:" + g.group, g.scores);
        }
        strategies.push_back({{"strategy", name},
                              {"overall", scores_json(e.overall)},
                              {"class_mean", scores_json(e.class_mean)},
                              {"classes", classes},
                              {"sphere_paths", by_path},
                              {"seconds_per_query", per_query}});
        curves.push_back({name, e.overall.precision});
    }
    out["strategies"] = strategies;
    if (!a.csv.empty())
        write_file_atomically(a.csv, csv);
    if (!a.svg.empty())
        write_file_atomically(
            a.svg, precision_recall_svg(curves, "Precision-recall, " +
                                                    std::to_string(labelled) +
                                                    " models, leave-one-out"));
    if (a.json)
        std::printf("%s\n", out.dump(2).c_str());
    return kExitOk;
}

}  // namespace

Runner add_index_command(CLI::App& root)
{
    auto a = std::make_shared<IndexArgs>();
    CLI::App* cmd = root.add_subcommand(
        "index",
        "Describe meshes (decomposition, sphere map, descriptors, D2) into a "
        "shape database");
    cmd->add_option("paths", a->paths, "Mesh files or folders (recursive)")
        ->required();
    cmd->add_option("--db", a->db, "Database file (created if missing)")
        ->required();
    cmd->add_option("--labels", a->labels,
                    "CSV of mesh,class rows (file names) giving class labels");
    cmd->add_option("-j,--jobs", a->jobs,
                    "Meshes described at once (default: one per core)");
    cmd->add_flag("--force", a->force,
                  "Describe every file again even if unchanged");
    cmd->add_flag("--faithful", a->faithful,
                  "Decompose with the seed's constants");
    cmd->add_option("--d2-pairs", a->d2_pairs,
                    "Point pairs sampled for D2 (default 2^20, as the "
                    "reference)");
    cmd->add_flag("-q,--quiet", a->quiet, "No progress or summary");
    return [cmd, a] { return cmd->parsed() ? run_index(*a) : kExitUsage; };
}

Runner add_query_command(CLI::App& root)
{
    auto a = std::make_shared<QueryArgs>();
    CLI::App* cmd = root.add_subcommand(
        "query", "Rank the models of a shape database against a query");
    CLI::Option* mesh =
        cmd->add_option("mesh", a->mesh, "Query mesh (described on the fly)");
    CLI::Option* id =
        cmd->add_option("--id", a->id, "Query by a stored model's id");
    mesh->excludes(id);
    cmd->add_option("--db", a->db, "Database file")->required();
    cmd->add_option("--strategy", a->strategy, "One of " + strategy_names(", "))
        ->capture_default_str();
    cmd->add_option("--rotation", a->rotation,
                    "Rotation search: table (the seed's), accurate, or "
                    "hybrid (the tables, then the best --rerank ranked again "
                    "by the accurate search)")
        ->capture_default_str();
    cmd->add_option("--rerank", a->rerank,
                    "Models the hybrid search ranks again")
        ->capture_default_str();
    cmd->add_option("--top", a->top, "Results")->capture_default_str();
    cmd->add_option("--refine", a->refine,
                    "m: coarse results the fine strategies re-rank")
        ->capture_default_str();
    cmd->add_option("--d2-weight", a->d2_weight,
                    "Weight of D2 in combined-d2 (of the distributions in "
                    "the other combined-d2-... strategies), [0, 1]")
        ->capture_default_str();
    cmd->add_flag("--no-mirror", a->no_mirror, "Do not match mirror images");
    cmd->add_flag("--json", a->json,
                  "Print JSON (schema salient.query/1, docs/cli.md)");
    return [cmd, a, mesh, id] {
        if (!cmd->parsed())
            return kExitUsage;
        if (mesh->count() == 0 && id->count() == 0)
        {
            std::fprintf(stderr,
                         "salient: error: query: give a MESH or --id ID\n");
            return kExitUsage;
        }
        return run_query(*a, id->count() > 0);
    };
}

Runner add_eval_retrieval_command(CLI::App& eval)
{
    auto a = std::make_shared<EvalArgs>();
    CLI::App* cmd = eval.add_subcommand(
        "retrieval",
        "Leave-one-out retrieval scores (NN, FT, ST, E, DCG, precision-"
        "recall) of every strategy");
    cmd->add_option("--db", a->db, "Database file")->required();
    cmd->add_option("--labels", a->labels,
                    "CSV of mesh,class rows (default: the stored labels)");
    cmd->add_option("--strategies", a->strategies, "Comma-separated strategies")
        ->capture_default_str();
    cmd->add_option("--rotation", a->rotation, "table, accurate or hybrid")
        ->capture_default_str();
    cmd->add_option("--rerank", a->rerank,
                    "Models the hybrid search ranks again")
        ->capture_default_str();
    cmd->add_option("--refine", a->refine, "m of the fine strategies")
        ->capture_default_str();
    cmd->add_option("--d2-weight", a->d2_weight,
                    "Weight of D2 in combined-d2 (of the distributions in "
                    "the other combined-d2-... strategies)")
        ->capture_default_str();
    cmd->add_flag("--no-mirror", a->no_mirror, "Do not match mirror images");
    cmd->add_option("--csv", a->csv, "Write per-class scores as CSV");
    cmd->add_option("--svg", a->svg, "Write the precision-recall plot");
    cmd->add_flag("--json", a->json,
                  "Print JSON (schema salient.eval.retrieval/1)");
    return [cmd, a] { return cmd->parsed() ? run_eval(*a) : kExitUsage; };
}

}  // namespace salient::cli
