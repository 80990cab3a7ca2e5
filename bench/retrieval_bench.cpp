// SPDX-License-Identifier: GPL-3.0-or-later
// Retrieval on a labelled collection (docs/retrieval.md): indexes a folder
// of meshes into a shape database (or reuses one), then, in one run, scores
// every strategy by leave-one-out (NN, FT, ST, E, DCG) beside D2 and times
// single queries against the loaded index, and prints the Markdown tables
// kept in docs/retrieval.md.
//
//   retrieval_bench --data DIR/off --labels DIR/classes.csv --db psb.db
//                   [--rotation table|accurate] [--strategies LIST]
//                   [--timed-queries Q] [--latency-only]
//                   [--accurate-hypotheses H] [--accurate-refine K]
//                   [--accurate-evaluations E] [--accurate-rerank M]
//                   [--overlap-candidates N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

#include <CLI/CLI.hpp>
#include <tbb/parallel_for.h>

#include "bench/bench_support.h"
#include "salient/retrieval/evaluation.h"
#include "salient/retrieval/indexer.h"
#include "salient/retrieval/search.h"
#include "salient/retrieval/store.h"

namespace {

namespace fs = std::filesystem;
using namespace salient::retrieval;
using salient::bench::Clock;
using salient::bench::median;

std::vector<std::string> split(const std::string& s)
{
    std::vector<std::string> out;
    std::size_t at = 0;
    while (at <= s.size())
    {
        const std::size_t c = std::min(s.find(',', at), s.size());
        if (c > at)
            out.push_back(s.substr(at, c - at));
        at = c + 1;
    }
    return out;
}

}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"Retrieval benchmark: index, leave-one-out scores, timing"};
    std::string data;
    std::string labels_csv;
    std::string db = "retrieval_bench.db";
    std::string rotation = "table";
    std::string strategies =
        "relation,protrusion,boundary,size,combined,d2,combined-d2,mu,d2-mu,"
        "combined-d2-mu,ratio,d2-mu-ratio,combined-d2-mu-ratio,spectrum,"
        "d2-mu-ratio-spectrum,combined-d2-mu-ratio-spectrum";
    std::size_t timed_queries = 20;
    bool latency_only = false;
    AccurateSearchOptions accurate = kSearchAccurateBudget;
    std::size_t overlap_candidates = kOverlapBoundCandidates;
    std::size_t accurate_rerank = 0;
    app.add_option("--data", data, "Folder of meshes")->required();
    app.add_option("--labels", labels_csv, "mesh,class CSV")->required();
    app.add_option("--db", db, "Database (created or reused)");
    app.add_option("--rotation", rotation, "table or accurate");
    app.add_option("--strategies", strategies, "Comma-separated strategies");
    app.add_option("--timed-queries", timed_queries,
                   "Queries timed one at a time per strategy");
    app.add_option("--accurate-hypotheses", accurate.exact_hypotheses,
                   "Accurate search: hypotheses scored exactly");
    app.add_option("--accurate-refine", accurate.refine_count,
                   "Accurate search: hypotheses refined");
    app.add_option("--accurate-evaluations", accurate.refine_evaluations,
                   "Accurate search: evaluations per refinement");
    app.add_option("--overlap-candidates", overlap_candidates,
                   "SearchOptions::overlap_bound_candidates (0: always build "
                   "the overlap bounds)");
    app.add_option("--accurate-rerank", accurate_rerank,
                   "SearchOptions::accurate_rerank (table rotation search "
                   "only: the best M ranked again by the accurate search)");
    app.add_flag("--latency-only", latency_only,
                 "Time the queries, skip the leave-one-out scores");
    CLI11_PARSE(app, argc, argv);

    std::unordered_map<std::string, std::string> labels;
    for (const ClassLabel& l : read_class_labels(labels_csv))
        labels[fs::path(l.model).filename().string()] = l.label;

    // index (incremental: a second run reuses the database)
    std::vector<fs::path> files;
    {
        const std::vector<fs::path> roots = {data};
        files = collect_mesh_files(roots);
        ShapeStore store(db, StoreMode::ReadWrite);
        IndexOptions opt;
        opt.labels = labels;
        const IndexReport r = index_files(store, files, opt);
        std::printf("indexed %zu, unchanged %zu, failed %zu in %.1f s\n",
                    r.indexed, r.unchanged, r.failed, r.seconds);
    }
    const ShapeStore store(db, StoreMode::ReadOnly);
    std::vector<double> per_model;
    std::vector<double> per_kface;
    std::size_t failed = 0;
    for (const ModelRecord& m : store.load_all(LoadParts::WithoutArrays))
    {
        if (m.status != ModelStatus::Indexed)
        {
            ++failed;
            continue;
        }
        per_model.push_back(m.index_seconds);
        per_kface.push_back(m.index_seconds /
                            (static_cast<double>(m.face_count) / 1000.0));
    }
    std::printf(
        "\n| models | failed | median index s | max index s | median "
        "s per 1000 faces |\n|---:|---:|---:|---:|---:|\n");
    std::printf("| %zu | %zu | %.3f | %.3f | %.4f |\n", per_model.size(),
                failed, median(per_model),
                per_model.empty()
                    ? 0.0
                    : *std::max_element(per_model.begin(), per_model.end()),
                median(per_kface));

    const DescribeOptions settings = read_settings(store);
    const auto t_load = Clock::now();
    const SearchIndex index = SearchIndex::from_store(
        store, settings.spread, settings.anchor, settings.include_body);
    const double load_s = salient::bench::seconds_since(t_load);
    std::vector<std::string> model_labels;
    for (const SearchEntry& e : index.entries())
        model_labels.push_back(e.label.value_or(""));

    std::printf("\nloaded %zu models in %.3f s; rotation search: %s\n\n",
                index.size(), load_s, rotation.c_str());
    std::printf(
        "| strategy | NN | FT | ST | E | DCG | median query ms | median "
        "query CPU ms | exact searches per query |\n|---|---:|---:|---:|---:|"
        "---:|---:|---:|---:|\n");
    for (const std::string& name : split(strategies))
    {
        SearchOptions opt;
        opt.strategy = strategy_from_string(name).value();
        opt.rotation = rotation == "accurate" ? RotationSearch::Accurate
                                              : RotationSearch::Table;
        opt.accurate = accurate;
        opt.overlap_bound_candidates = overlap_candidates;
        opt.accurate_rerank = accurate_rerank;
        // latency: top 10, one query at a time (the tables are built by
        // the first Table query, before the timed ones)
        opt.top = kDefaultTopCount;
        (void)index.query_entry(0, opt);
        std::vector<double> times;
        std::vector<double> cpu;
        double evaluations = 0.0;
        const std::size_t timed = std::min(timed_queries, index.size());
        for (std::size_t q = 0; q < timed; ++q)
        {
            const std::size_t at = q * index.size() / timed;
            const auto t0 = Clock::now();
            const double c0 = salient::bench::process_cpu_s();
            const SearchResult r = index.query_entry(at, opt);
            times.push_back(salient::bench::seconds_since(t0));
            cpu.push_back(salient::bench::process_cpu_s() - c0);
            evaluations += static_cast<double>(r.exact_evaluations);
        }
        if (latency_only)
        {
            std::printf("| %s | | | | | | %.1f | %.1f | %.1f |\n", name.c_str(),
                        1e3 * median(times), 1e3 * median(cpu),
                        evaluations / static_cast<double>(timed));
            std::fflush(stdout);
            continue;
        }
        // scores: full rankings, queries in parallel
        opt.top = std::max<std::size_t>(index.size() - 1, 1);
        std::vector<std::vector<std::uint32_t>> rankings(index.size());
        tbb::parallel_for(std::size_t{0}, index.size(), [&](std::size_t q) {
            for (const SearchMatch& m : index.query_entry(q, opt).matches)
                rankings[q].push_back(static_cast<std::uint32_t>(m.index));
        });
        const RetrievalScores s =
            evaluate_retrieval(rankings, model_labels).overall;
        std::printf(
            "| %s | %.3f | %.3f | %.3f | %.3f | %.3f | %.1f | %.1f | %.1f |\n",
            name.c_str(), s.nearest_neighbor, s.first_tier, s.second_tier,
            s.e_measure, s.dcg, 1e3 * median(times), 1e3 * median(cpu),
            evaluations / static_cast<double>(timed));
        std::fflush(stdout);
    }
    return 0;
}
