// SPDX-License-Identifier: GPL-3.0-or-later
// Query time against a large synthetic database (docs/retrieval.md, "Speed
// and scale"): builds a SearchIndex of N generated part sets (1 to 10 parts
// at uniformly random positions on the sphere, random salience values;
// xoshiro256** with an explicit seed), runs Q queries (fresh part sets from
// the same generator) with the relation strategy and one salience strategy
// (table rotation search, mirror images included, top 10), and prints the
// median and largest query time, the exact rotational searches per query
// and the peak resident memory. The top 10 of the bound-ordered search are
// then checked against an exhaustive scoring of every entry (the same
// queries, use_bounds = false) on an index of the first M entries. With
// --distributions every entry also gets random one-bump D2, mu and ratio
// histograms and a random Weyl-like spectrum, so that the fused strategies
// (--strategy combined-d2-mu-ratio, combined-d2-mu-ratio-spectrum) can run.
//
//   retrieval_scale_bench [--entries N] [--queries Q] [--check-entries M]
//                         [--seed S] [--strategy NAME] [--prefilter K,...]
//                         [--overlap-candidates N] [--distributions]
//                         [--salience-overlap-candidates N]
// (M >= N checks against an exhaustive scoring of the whole database).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench/bench_support.h"
#include "salient/retrieval/d2.h"
#include "salient/retrieval/laplace_spectrum.h"
#include "salient/retrieval/mu_distribution.h"
#include "salient/retrieval/ratio_distribution.h"
#include "salient/retrieval/search.h"
#include "salient/retrieval/synthetic.h"

namespace {

using namespace salient;
using namespace salient::retrieval;

// One generated shape: 1 to 10 parts, salience values uniform in [0, 1].
SearchEntry random_entry(Xoshiro256StarStar& rng, std::int64_t id)
{
    SearchEntry e;
    e.id = id;
    e.path = "synthetic-" + std::to_string(id);
    e.parts = random_sphere_parts(rng, 1 + rng.next() % 10);
    return e;
}

// A smooth one-bump distribution over `bins` (a stand-in for D2, mu and
// ratio histograms): a Gaussian of random centre and width, normalised.
std::vector<double> random_bump(Xoshiro256StarStar& rng, std::size_t bins)
{
    const double n = static_cast<double>(bins);
    const double centre = (0.15 + 0.6 * rng.next_double()) * n;
    const double width = (0.03 + 0.12 * rng.next_double()) * n;
    std::vector<double> h(bins);
    double sum = 0.0;
    for (std::size_t i = 0; i < bins; ++i)
    {
        const double z = (static_cast<double>(i) + 0.5 - centre) / width;
        h[i] = std::exp(-0.5 * z * z);
        sum += h[i];
    }
    for (double& v : h)
        v /= sum;
    return h;
}

// Gives every entry random D2, mu and ratio distributions and a spectrum,
// from generators of their own (the parts stay those of the same seed
// without, the distributions those of the same seed without a spectrum).
// The spectrum: 4 pi i s (1 + e_i), s uniform in [0.5, 1.5] per entry, e_i
// uniform in [0, 0.2], sorted.
void add_distributions(std::vector<SearchEntry>& entries, std::uint64_t seed)
{
    Xoshiro256StarStar rng(seed ^ 0xd157'0000'0000'0001ULL);
    Xoshiro256StarStar spectra(seed ^ 0x5bec'0000'0000'0001ULL);
    for (SearchEntry& e : entries)
    {
        e.d2 = random_bump(rng, kDefaultD2Bins);
        e.mu = random_bump(rng, kDefaultMuBins);
        e.ratio = random_bump(rng, kDefaultRatioBins);
        const double s = 0.5 + spectra.next_double();
        e.spectrum.resize(kDefaultSpectrumEigenvalues);
        for (std::size_t i = 0; i < e.spectrum.size(); ++i)
            e.spectrum[i] = 4.0 * std::numbers::pi *
                            static_cast<double>(i + 1) * s *
                            (1.0 + 0.2 * spectra.next_double());
        std::sort(e.spectrum.begin(), e.spectrum.end());
    }
}

struct Timing
{
    std::vector<double> ms;
    double evaluations = 0.0;
    double rejections = 0.0;
    std::vector<SearchResult> results;
};

Timing run_queries(const SearchIndex& index,
                   const std::vector<SearchEntry>& queries,
                   const SearchOptions& options)
{
    Timing t;
    for (const SearchEntry& q : queries)
    {
        const auto t0 = bench::Clock::now();
        SearchResult r = index.query(q, options);
        t.ms.push_back(1e3 * bench::seconds_since(t0));
        t.evaluations += static_cast<double>(r.exact_evaluations);
        t.rejections += static_cast<double>(r.overlap_rejections);
        t.results.push_back(std::move(r));
    }
    return t;
}

bool same_top(const SearchResult& a, const SearchResult& b)
{
    if (a.matches.size() != b.matches.size())
        return false;
    for (std::size_t i = 0; i < a.matches.size(); ++i)
        if (a.matches[i].index != b.matches[i].index ||
            a.matches[i].score != b.matches[i].score)
            return false;
    return true;
}

// Share of the exact top k found by an approximate search.
double recall(const SearchResult& approximate, const SearchResult& exact)
{
    if (exact.matches.empty())
        return 1.0;
    std::size_t found = 0;
    for (const SearchMatch& e : exact.matches)
        for (const SearchMatch& a : approximate.matches)
            if (a.index == e.index)
            {
                ++found;
                break;
            }
    return static_cast<double>(found) /
           static_cast<double>(exact.matches.size());
}

}  // namespace

int main(int argc, char** argv)
{
    CLI::App app{"Query time against a synthetic database of part sets"};
    std::size_t entries = 100000;
    std::size_t query_count = 10;
    std::size_t check_entries = 20000;
    std::uint64_t seed = 2026;
    std::string salience = "protrusion";
    std::vector<std::size_t> prefilters = {1000, 3000};
    std::size_t overlap_candidates = kOverlapBoundCandidates;
    std::size_t salience_candidates = kSalienceOverlapCandidates;
    app.add_option("--entries", entries, "Database size N");
    app.add_option("--prefilter", prefilters,
                   "Approximate pre-filter sizes to measure against the exact "
                   "search (SearchOptions::prefilter)")
        ->delimiter(',');
    app.add_option("--queries", query_count, "Queries Q");
    app.add_option("--check-entries", check_entries,
                   "Entries of the exhaustive check (0: no check)");
    app.add_option("--seed", seed, "Generator seed");
    app.add_option("--strategy", salience,
                   "Salience strategy besides relation");
    bool distributions = false;
    app.add_flag("--distributions", distributions,
                 "Give every entry random one-bump D2, mu and ratio "
                 "distributions and a random spectrum (for the fused "
                 "strategies)");
    app.add_option("--overlap-candidates", overlap_candidates,
                   "SearchOptions::overlap_bound_candidates (0: always use "
                   "the overlap bounds; a number above N: never)");
    app.add_option("--salience-overlap-candidates", salience_candidates,
                   "SearchOptions::salience_overlap_candidates (0: always "
                   "build the salience channels' overlap bounds for the "
                   "combined strategies; a number above N: never)");
    CLI11_PARSE(app, argc, argv);
    const std::optional<Strategy> fine = strategy_from_string(salience);
    if (!fine)
    {
        std::fprintf(stderr, "unknown strategy %s\n", salience.c_str());
        return 2;
    }

    Xoshiro256StarStar rng(seed);
    std::vector<SearchEntry> generated;
    generated.reserve(entries);
    for (std::size_t i = 0; i < entries; ++i)
        generated.push_back(random_entry(rng, static_cast<std::int64_t>(i)));
    std::vector<SearchEntry> queries;
    for (std::size_t q = 0; q < query_count; ++q)
        queries.push_back(
            random_entry(rng, static_cast<std::int64_t>(entries + q)));
    if (distributions)
    {
        add_distributions(generated, seed);
        add_distributions(queries, seed + 1);
    }
    const std::vector<SearchEntry> check_set(
        generated.begin(),
        generated.begin() +
            static_cast<std::ptrdiff_t>(std::min(check_entries, entries)));

    const auto t_build = bench::Clock::now();
    SearchIndex index;
    index.add(std::move(generated));
    const double build_s = bench::seconds_since(t_build);
    const double rss_index = bench::peak_rss_mib();

    std::vector<Strategy> strategies = {Strategy::Relation, *fine};
    SearchOptions options;
    options.rotation = RotationSearch::Table;
    options.top = kDefaultTopCount;
    options.overlap_bound_candidates = overlap_candidates;
    options.salience_overlap_candidates = salience_candidates;
    // the tables are built by the first Table-mode query, before the timed
    // ones
    options.strategy = Strategy::Relation;
    (void)index.query(queries.front(), options);
    // and a fused strategy's first query estimates its means (FusionWeights)
    options.strategy = *fine;
    (void)index.query(queries.front(), options);

    std::printf(
        "\n%zu entries (seed %llu), indexed in %.1f s; %zu queries, "
        "table search, mirror images, top %zu; peak RSS after "
        "indexing %.0f MiB\n\n",
        index.size(), static_cast<unsigned long long>(seed), build_s,
        queries.size(), options.top, rss_index);
    std::printf(
        "| strategy | N | median query ms | max query ms | candidates "
        "scored per query | of which ruled out by the overlap bound | "
        "median 10th score |\n"
        "|---|---:|---:|---:|---:|---:|---:|\n");
    std::vector<Timing> timings;
    for (const Strategy s : strategies)
    {
        options.strategy = s;
        Timing t = run_queries(index, queries, options);
        std::vector<double> last;
        for (const SearchResult& r : t.results)
            if (!r.matches.empty())
                last.push_back(r.matches.back().score);
        std::printf("| %s | %zu | %.1f | %.1f | %.1f | %.1f | %.3f |\n",
                    std::string(to_string(s)).c_str(), index.size(),
                    bench::median(t.ms),
                    *std::max_element(t.ms.begin(), t.ms.end()),
                    t.evaluations / static_cast<double>(queries.size()),
                    t.rejections / static_cast<double>(queries.size()),
                    bench::median(last));
        std::fflush(stdout);
        timings.push_back(std::move(t));
    }
    // the approximate pre-filter against the exact results above
    if (!prefilters.empty())
        std::printf(
            "\napproximate pre-filter (nearest by harmonic band energies), "
            "against the exact search above:\n\n"
            "| strategy | pre-filter | median query ms | max query ms | "
            "recall of the exact top 10 (mean) | (min) | top 10 identical |\n"
            "|---|---:|---:|---:|---:|---:|---|\n");
    for (const std::size_t k : prefilters)
        for (std::size_t si = 0; si < strategies.size(); ++si)
        {
            options.strategy = strategies[si];
            options.prefilter = k;
            const Timing t = run_queries(index, queries, options);
            options.prefilter = 0;
            std::vector<double> r;
            std::size_t same = 0;
            for (std::size_t q = 0; q < queries.size(); ++q)
            {
                r.push_back(recall(t.results[q], timings[si].results[q]));
                same +=
                    same_top(t.results[q], timings[si].results[q]) ? 1U : 0U;
            }
            double mean = 0.0;
            for (const double v : r)
                mean += v / static_cast<double>(r.size());
            std::printf(
                "| %s | %zu | %.1f | %.1f | %.3f | %.3f | %zu of %zu |\n",
                std::string(to_string(strategies[si])).c_str(), k,
                bench::median(t.ms),
                *std::max_element(t.ms.begin(), t.ms.end()), mean,
                *std::min_element(r.begin(), r.end()), same, queries.size());
            std::fflush(stdout);
        }
    std::printf("\npeak RSS %.0f MiB (%.1f KiB per entry after indexing)\n",
                bench::peak_rss_mib(),
                1024.0 * rss_index / static_cast<double>(index.size()));

    if (check_set.empty())
        return 0;
    // exactness: bound-ordered against exhaustive, on the first M entries
    // (the whole index when M >= N)
    SearchIndex subset;
    if (check_set.size() < index.size())
        subset.add(check_set);
    const SearchIndex& small = check_set.size() < index.size() ? subset : index;
    std::printf(
        "\nexhaustive check on the first %zu entries:\n\n"
        "| strategy | N | bounded median ms | exhaustive median ms | "
        "exact searches (bounded / exhaustive) | top 10 identical |\n"
        "|---|---:|---:|---:|---:|---|\n",
        small.size());
    int failures = 0;
    for (const Strategy s : strategies)
    {
        options.strategy = s;
        options.use_bounds = true;
        const Timing bounded = run_queries(small, queries, options);
        options.use_bounds = false;
        const Timing exhaustive = run_queries(small, queries, options);
        std::size_t same = 0;
        for (std::size_t q = 0; q < queries.size(); ++q)
            same +=
                same_top(bounded.results[q], exhaustive.results[q]) ? 1U : 0U;
        failures += same == queries.size() ? 0 : 1;
        std::printf(
            "| %s | %zu | %.1f | %.1f | %.1f / %.1f | %zu of %zu |\n",
            std::string(to_string(s)).c_str(), small.size(),
            bench::median(bounded.ms), bench::median(exhaustive.ms),
            bounded.evaluations / static_cast<double>(queries.size()),
            exhaustive.evaluations / static_cast<double>(queries.size()), same,
            queries.size());
        std::fflush(stdout);
    }
    return failures == 0 ? 0 : 1;
}
