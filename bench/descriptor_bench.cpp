// SPDX-License-Identifier: GPL-3.0-or-later
// Benchmarks of the spherical descriptors and similarity (seed §3.2.3-3.2.4,
// eqs. 3.1-3.4) and of the D2 baseline: Google Benchmark cases for point
// location, descriptor building, both rotation searches, signatures and
// bounds, and D2 on a 20k-face mesh. With one of the flags below it prints
// a table instead (the numbers of docs/retrieval.md):
//   --uniformity   mass of one exactly spread part over random positions,
//                  unweighted and solid-angle weighted
//   --tables       correspondence tables against the accurate search on
//                  random rotations (n = 4 and 8, 3 and 12 spins)
//   --retrieval    known-answer retrieval on synthetic part configurations:
//                  radius, overlap, facet weights, search mode
//   --radius-sweep the spread radius against the positional noise of the
//                  known-answer retrieval
//   --search       the accurate search with its defaults against an
//                  exhaustive one (every hypothesis scored, more refinement)
//   --bounds       tightness and pruning power of the signature bounds
//   --table-speed  the staged table search against a plain evaluation of
//                  every table: time per pair, rotations dropped early,
//                  identical results
//   --d2 DIR       D2 on every .off mesh of DIR: time, overflow beyond the
//                  histogram range
//   --distributions DIR
//                  the mu and ratio distributions on every .off mesh of
//                  DIR: time (against eq. 2.2's protrusion), the range of
//                  mu / mean, the ratios' last bin
//   --spectrum DIR the Laplace–Beltrami spectrum (50 and 20 eigenvalues)
//                  on every .off mesh of DIR: time, first and last
//                  eigenvalue against Weyl's 4 pi i
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <tbb/parallel_for.h>

#include "bench/bench_support.h"
#include "salient/mesh/dual_graph.h"
#include "salient/mesh/io.h"
#include "salient/mesh/topology.h"
#include "salient/retrieval/d2.h"
#include "salient/retrieval/descriptors.h"
#include "salient/retrieval/laplace_spectrum.h"
#include "salient/retrieval/mu_distribution.h"
#include "salient/retrieval/overlap_bound.h"
#include "salient/retrieval/ratio_distribution.h"
#include "salient/retrieval/similarity.h"
#include "salient/salience/protrusion.h"
#include "salient/shapes/shapes.h"
#include "salient/retrieval/synthetic.h"

namespace {

using namespace salient;
using namespace salient::retrieval;

std::vector<SpherePart> random_parts(Xoshiro256StarStar& rng, int k)
{
    return random_sphere_parts(rng, static_cast<std::size_t>(k), 0.2);
}

std::vector<SpherePart> rotated(std::vector<SpherePart> parts,
                                const Eigen::Matrix3d& r)
{
    for (SpherePart& p : parts)
    {
        p.representative = r * p.representative;
    }
    return parts;
}

const DescriptorBuilder& builder8()
{
    static const DescriptorBuilder b;
    return b;
}

const CorrespondenceTables& tables8()
{
    static const CorrespondenceTables t(builder8().sphere());
    return t;
}

// ---------------------------------------------------------------------------
// Google Benchmark cases
// ---------------------------------------------------------------------------

void bm_locate(benchmark::State& state)
{
    const Icosphere s(static_cast<int>(state.range(0)));
    Xoshiro256StarStar rng(1);
    std::vector<Eigen::Vector3d> points(4096);
    for (Eigen::Vector3d& p : points)
    {
        p = random_direction(rng);
    }
    std::size_t i = 0;
    for (auto _ : state)
    {
        benchmark::DoNotOptimize(s.locate(points[i++ & 4095U]));
    }
}
BENCHMARK(bm_locate)->Arg(8)->Arg(32);

void bm_builder(benchmark::State& state)
{
    for (auto _ : state)
    {
        benchmark::DoNotOptimize(
            DescriptorBuilder({.frequency = static_cast<int>(state.range(0))}));
    }
}
BENCHMARK(bm_builder)->Arg(8)->Unit(benchmark::kMillisecond);

void bm_descriptor(benchmark::State& state)
{
    Xoshiro256StarStar rng(2);
    const auto parts = random_parts(rng, static_cast<int>(state.range(0)));
    const Spread mode = state.range(1) == 0 ? Spread::Graph : Spread::Exact;
    for (auto _ : state)
    {
        benchmark::DoNotOptimize(
            builder8().build(parts, Channel::Protrusion, mode));
    }
    state.SetLabel(mode == Spread::Graph ? "graph" : "exact");
}
BENCHMARK(bm_descriptor)
    ->Args({6, 0})
    ->Args({6, 1})
    ->Args({12, 1})
    ->Unit(benchmark::kMicrosecond);

void bm_tables_build(benchmark::State& state)
{
    const Icosphere s(static_cast<int>(state.range(0)));
    for (auto _ : state)
    {
        benchmark::DoNotOptimize(CorrespondenceTables(s));
    }
}
BENCHMARK(bm_tables_build)
    ->Arg(4)
    ->Arg(8)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

void bm_table_similarity(benchmark::State& state)
{
    Xoshiro256StarStar rng(3);
    const int k = static_cast<int>(state.range(0));
    const Descriptor a = builder8().build(random_parts(rng, k),
                                          Channel::Relation, Spread::Graph);
    const Descriptor b = builder8().build(random_parts(rng, k),
                                          Channel::Relation, Spread::Graph);
    const CorrespondenceTables& t = tables8();
    const TableSearchOptions opt{.mirroring = state.range(1) != 0
                                                  ? Mirroring::Include
                                                  : Mirroring::Exclude};
    for (auto _ : state)
    {
        benchmark::DoNotOptimize(table_similarity(t, a, b, opt));
    }
}
BENCHMARK(bm_table_similarity)
    ->Args({3, 0})
    ->Args({6, 0})
    ->Args({6, 1})
    ->Unit(benchmark::kMillisecond);

void bm_accurate_similarity(benchmark::State& state)
{
    Xoshiro256StarStar rng(4);
    const int k = static_cast<int>(state.range(0));
    const Descriptor a = builder8().build(random_parts(rng, k),
                                          Channel::Relation, Spread::Exact);
    const Descriptor b = builder8().build(random_parts(rng, k),
                                          Channel::Relation, Spread::Exact);
    const AccurateSearchOptions opt{.mirroring = state.range(1) != 0
                                                     ? Mirroring::Include
                                                     : Mirroring::Exclude};
    SimilarityWorkspace ws;
    std::size_t evaluations = 0;
    for (auto _ : state)
    {
        const SimilarityResult r =
            accurate_similarity(builder8(), a, b, opt, ws);
        evaluations = r.evaluations;
        benchmark::DoNotOptimize(r);
    }
    state.counters["evaluations"] = static_cast<double>(evaluations);
}
BENCHMARK(bm_accurate_similarity)
    ->Args({3, 0})
    ->Args({6, 0})
    ->Args({6, 1})
    ->Args({10, 0})
    ->Unit(benchmark::kMillisecond);

void bm_exact_dist(benchmark::State& state)
{
    Xoshiro256StarStar rng(5);
    const Descriptor a = builder8().build(random_parts(rng, 6),
                                          Channel::Relation, Spread::Exact);
    const Descriptor b = builder8().build(random_parts(rng, 6),
                                          Channel::Relation, Spread::Exact);
    const Eigen::Matrix3d r = random_rotation(rng);
    for (auto _ : state)
    {
        benchmark::DoNotOptimize(exact_dist(builder8(), a, b, r));
    }
}
BENCHMARK(bm_exact_dist)->Unit(benchmark::kMicrosecond);

void bm_signature(benchmark::State& state)
{
    static const SignatureBuilder sig(builder8());
    Xoshiro256StarStar rng(6);
    const Descriptor d = builder8().build(random_parts(rng, 6),
                                          Channel::Relation, Spread::Exact);
    for (auto _ : state)
    {
        benchmark::DoNotOptimize(sig.compute(d));
    }
}
BENCHMARK(bm_signature)->Unit(benchmark::kMicrosecond);

void bm_upper_bound(benchmark::State& state)
{
    static const SignatureBuilder sig(builder8());
    Xoshiro256StarStar rng(7);
    std::vector<Signature> s;
    for (int i = 0; i < 64; ++i)
    {
        s.push_back(sig.compute(builder8().build(
            random_parts(rng, 1 + i % 8), Channel::Relation, Spread::Exact)));
    }
    std::size_t i = 0;
    for (auto _ : state)
    {
        benchmark::DoNotOptimize(
            similarity_upper_bound(s[i & 63U], s[(i * 7 + 3) & 63U]));
        ++i;
    }
}
BENCHMARK(bm_upper_bound);

// A query's TableOverlapBound (n = 8, mirror images, one value level) of a
// shape of k parts, the memory reused as SearchIndex reuses it.
void bm_overlap_assign(benchmark::State& state)
{
    Xoshiro256StarStar rng(8);
    const int k = static_cast<int>(state.range(0));
    const Descriptor a = builder8().build(random_parts(rng, k),
                                          Channel::Protrusion, Spread::Graph);
    TableOverlapBound bound(tables8(), builder8(), a, Mirroring::Include);
    for (auto _ : state)
    {
        bound.assign(a);
        benchmark::DoNotOptimize(bound.has_query());
    }
}
BENCHMARK(bm_overlap_assign)
    ->Arg(6)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// TableOverlapBound::upper_bound (the best table's bound) of 64 shapes of
// 1 to 8 parts against one query of 6.
void bm_overlap_upper_bound(benchmark::State& state)
{
    Xoshiro256StarStar rng(9);
    const Descriptor a = builder8().build(random_parts(rng, 6),
                                          Channel::Protrusion, Spread::Graph);
    const TableOverlapBound bound(tables8(), builder8(), a, Mirroring::Include);
    std::vector<Descriptor> b;
    b.reserve(64);
    for (int i = 0; i < 64; ++i)
        b.push_back(builder8().build(random_parts(rng, 1 + i % 8),
                                     Channel::Protrusion, Spread::Graph));
    std::size_t i = 0;
    for (auto _ : state)
    {
        const Descriptor& d = b[i & 63U];
        benchmark::DoNotOptimize(bound.upper_bound(d.facets, d.weights));
        ++i;
    }
}
BENCHMARK(bm_overlap_upper_bound)->Unit(benchmark::kMicrosecond);

void bm_d2(benchmark::State& state)
{
    static const mesh::TriangleMesh m =
        shapes::animal({.resolution = {.target_faces = 20'000}}).mesh;
    const D2Options opt{.max_threads =
                            static_cast<std::size_t>(state.range(0))};
    for (auto _ : state)
    {
        benchmark::DoNotOptimize(compute_d2(m, opt));
    }
    state.SetLabel(std::to_string(m.face_count()) + " faces, 2^20 pairs");
}
BENCHMARK(bm_d2)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

// ---------------------------------------------------------------------------
// Printed tables
// ---------------------------------------------------------------------------

void print_uniformity()
{
    std::printf("| n | r (rad) | weights | mean mass | min | max | CV |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    for (const double r : {0.3, 0.5, 0.8})
    {
        for (const FacetWeights w :
             {FacetWeights::Uniform, FacetWeights::SolidAngle})
        {
            const DescriptorBuilder b({.radius_rad = r, .weights = w});
            Xoshiro256StarStar rng(1);
            double s1 = 0.0;
            double s2 = 0.0;
            double lo = 1e300;
            double hi = 0.0;
            const int count = 2000;
            for (int i = 0; i < count; ++i)
            {
                std::vector<SpherePart> p(1);
                p[0].representative = random_direction(rng);
                const double m =
                    b.build(p, Channel::Relation, Spread::Exact).mass;
                s1 += m;
                s2 += m * m;
                lo = std::min(lo, m);
                hi = std::max(hi, m);
            }
            const double mean = s1 / count;
            const double cv =
                std::sqrt(std::max(0.0, s2 / count - mean * mean)) / mean;
            std::printf("| 8 | %.1f | %s | %.3f | %.3f | %.3f | %.2f %% |\n", r,
                        w == FacetWeights::Uniform ? "uniform" : "solid angle",
                        mean, lo, hi, 100.0 * cv);
        }
    }
}

void print_tables()
{
    std::printf(
        "| n | spins | tables | build (s) | MB | max error (rad) | moved | "
        "table / self | worst | accurate / self | table ms/pair |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const int n : {4, 8})
    {
        const DescriptorBuilder b({.frequency = n});
        for (const int spins : {3, 12})
        {
            const auto t0 = bench::Clock::now();
            const CorrespondenceTables t(b.sphere(), spins);
            const double build = bench::seconds_since(t0);
            Xoshiro256StarStar rng(8);
            double table_sum = 0.0;
            double accurate_sum = 0.0;
            double worst = 1.0;
            double table_time = 0.0;
            const int trials = 40;
            for (int trial = 0; trial < trials; ++trial)
            {
                const auto parts = random_parts(rng, 3 + trial % 4);
                const Eigen::Matrix3d r = random_rotation(rng);
                const Descriptor a =
                    b.build(parts, Channel::Relation, Spread::Graph);
                const Descriptor ra = b.build(rotated(parts, r),
                                              Channel::Relation, Spread::Graph);
                const auto t1 = bench::Clock::now();
                const double table = table_similarity(t, a, ra).normalized();
                table_time += bench::seconds_since(t1);
                const Descriptor ea =
                    b.build(parts, Channel::Relation, Spread::Exact);
                const Descriptor era = b.build(
                    rotated(parts, r), Channel::Relation, Spread::Exact);
                accurate_sum += accurate_similarity(b, ea, era).normalized();
                table_sum += table;
                worst = std::min(worst, table);
            }
            std::printf(
                "| %d | %d | %zu | %.2f | %.1f | %.3f | %.1f %% | %.3f | %.3f "
                "| "
                "%.4f | %.2f |\n",
                n, spins, t.rotation_count(), build,
                static_cast<double>(t.memory_bytes()) / 1e6,
                t.max_assignment_error_rad(), 100.0 * t.reassigned_fraction(),
                table_sum / trials, worst, accurate_sum / trials,
                1e3 * table_time / trials);
        }
    }
}

// A synthetic collection with known classes: each class is a base
// configuration of parts (random positions and salience); members are
// rotated at random, their parts moved by up to `jitter` rad (0.15 by
// default) and their salience by up to 0.1, and with probability 0.2 a
// small extra part is added or (with more than two parts) one part
// dropped, as an imperfect decomposition would.
struct Collection
{
    std::vector<std::vector<SpherePart>> models;
    std::vector<int> labels;
};

Collection make_collection(int classes, int members, std::uint64_t seed,
                           double jitter = 0.15)
{
    Xoshiro256StarStar rng(seed);
    Collection c;
    for (int k = 0; k < classes; ++k)
    {
        const int parts = 2 + k % 7;
        const auto base = random_parts(rng, parts);
        for (int m = 0; m < members; ++m)
        {
            std::vector<SpherePart> model;
            const Eigen::Matrix3d r = random_rotation(rng);
            for (const SpherePart& p : base)
            {
                SpherePart q = p;
                const Eigen::Vector3d axis = random_direction(rng);
                q.representative =
                    r * (Eigen::AngleAxisd(jitter * rng.next_double(), axis) *
                         p.representative);
                const auto perturb = [&](double v) {
                    return std::clamp(v + 0.2 * (rng.next_double() - 0.5), 0.0,
                                      1.0);
                };
                q.protrusion = perturb(p.protrusion);
                q.boundary_strength = perturb(p.boundary_strength);
                q.relative_size = perturb(p.relative_size);
                model.push_back(q);
            }
            const double u = rng.next_double();
            if (u < 0.1)
            {
                SpherePart extra = random_parts(rng, 1)[0];
                extra.relative_size *= 0.2;
                extra.protrusion *= 0.5;
                model.push_back(extra);
            }
            else if (u < 0.2 && model.size() > 2)
            {
                model.erase(model.begin() + static_cast<std::ptrdiff_t>(
                                                rng.next() % model.size()));
            }
            c.models.push_back(model);
            c.labels.push_back(k);
        }
    }
    return c;
}

struct RetrievalScore
{
    double nn = 0.0;
    double first_tier = 0.0;
    double asymmetry = 0.0;  // mean |S(a,b) - S(b,a)| / max
    double ms_per_pair = 0.0;
};

template <class Similar>
RetrievalScore leave_one_out(const Collection& c, const Similar& similar)
{
    const std::size_t n = c.models.size();
    std::vector<double> s(n * n, 0.0);
    const auto t0 = bench::Clock::now();
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t q) {
        for (std::size_t m = 0; m < n; ++m)
        {
            if (m != q)
            {
                s[q * n + m] = similar(q, m);
            }
        }
    });
    RetrievalScore out;
    out.ms_per_pair =
        1e3 * bench::seconds_since(t0) * 2.0 / static_cast<double>(n * (n - 1));
    std::vector<std::size_t> order(n);
    for (std::size_t q = 0; q < n; ++q)
    {
        order.resize(n);
        std::iota(order.begin(), order.end(), std::size_t{0});
        order.erase(order.begin() + static_cast<std::ptrdiff_t>(q));
        std::stable_sort(order.begin(), order.end(),
                         [&](std::size_t x, std::size_t y) {
                             return s[q * n + x] > s[q * n + y];
                         });
        const auto same = static_cast<std::size_t>(
            std::count(c.labels.begin(), c.labels.end(), c.labels[q]) - 1);
        out.nn += c.labels[order[0]] == c.labels[q] ? 1.0 : 0.0;
        std::size_t hits = 0;
        for (std::size_t k = 0; k < same; ++k)
        {
            hits += c.labels[order[k]] == c.labels[q] ? 1U : 0U;
        }
        out.first_tier += static_cast<double>(hits) / static_cast<double>(same);
        for (std::size_t m = q + 1; m < n; ++m)
        {
            const double a = s[q * n + m];
            const double b = s[m * n + q];
            out.asymmetry += std::abs(a - b) / std::max({a, b, 1e-12});
        }
    }
    out.nn /= static_cast<double>(n);
    out.first_tier /= static_cast<double>(n);
    out.asymmetry /= static_cast<double>(n * (n - 1) / 2);
    return out;
}

void print_retrieval()
{
    const Collection c = make_collection(14, 8, 2024);
    std::printf("%zu models in 14 classes of 8 (2 to 8 parts)\n\n",
                c.models.size());
    std::printf(
        "| search | channel | r (rad) | overlap | weights | score | NN | FT | "
        "asymmetry | ms/pair |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    const auto row = [&](const char* search, Channel channel, double r,
                         Overlap overlap, FacetWeights weights, bool normalized,
                         const RetrievalScore& s) {
        std::printf(
            "| %s | %s | %.1f | %s | %s | %s | %.3f | %.3f | %.3f | "
            "%.2f |\n",
            search, std::string(to_string(channel)).c_str(), r,
            overlap == Overlap::Max ? "max" : "sum",
            weights == FacetWeights::Uniform ? "uniform" : "solid angle",
            normalized ? "normalised" : "raw", s.nn, s.first_tier, s.asymmetry,
            s.ms_per_pair);
        std::fflush(stdout);
    };
    const auto accurate = [&](Channel channel, double r, Overlap overlap,
                              FacetWeights weights, bool normalized) {
        const DescriptorBuilder b(
            {.radius_rad = r, .overlap = overlap, .weights = weights});
        std::vector<Descriptor> d;
        for (const auto& m : c.models)
        {
            d.push_back(b.build(m, channel, Spread::Exact));
        }
        const RetrievalScore s =
            leave_one_out(c, [&](std::size_t q, std::size_t m) {
                const SimilarityResult res = accurate_similarity(b, d[q], d[m]);
                return normalized ? res.normalized() : res.score;
            });
        row("accurate", channel, r, overlap, weights, normalized, s);
    };
    for (const double r : {0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0})
    {
        accurate(Channel::Relation, r, Overlap::Max, FacetWeights::SolidAngle,
                 true);
    }
    accurate(Channel::Relation, 0.5, Overlap::Sum, FacetWeights::SolidAngle,
             true);
    accurate(Channel::Relation, 0.3, Overlap::Sum, FacetWeights::SolidAngle,
             true);
    accurate(Channel::Relation, 0.5, Overlap::Max, FacetWeights::Uniform, true);
    accurate(Channel::Relation, 0.5, Overlap::Max, FacetWeights::SolidAngle,
             false);
    accurate(Channel::Protrusion, 0.5, Overlap::Max, FacetWeights::SolidAngle,
             true);
    accurate(Channel::RelativeSize, 0.5, Overlap::Max, FacetWeights::SolidAngle,
             true);
    // the seed's search
    for (const double r : {0.3, 0.5, 0.8})
    {
        const DescriptorBuilder b({.radius_rad = r});
        std::vector<Descriptor> d;
        for (const auto& m : c.models)
        {
            d.push_back(b.build(m, Channel::Relation, Spread::Graph));
        }
        const RetrievalScore s =
            leave_one_out(c, [&](std::size_t q, std::size_t m) {
                return table_similarity(tables8(), d[q], d[m]).normalized();
            });
        row("tables", Channel::Relation, r, Overlap::Max, FacetWeights::Uniform,
            true, s);
    }
}

void print_radius_sweep()
{
    std::printf("| jitter (rad) | r (rad) | NN | FT |\n|---|---|---|---|\n");
    for (const double jitter : {0.1, 0.2, 0.3})
    {
        const Collection c = make_collection(10, 6, 99, jitter);
        for (const double r : {0.3, 0.4, 0.5, 0.6, 0.8})
        {
            const DescriptorBuilder b({.radius_rad = r});
            std::vector<Descriptor> d;
            for (const auto& m : c.models)
            {
                d.push_back(b.build(m, Channel::Relation, Spread::Exact));
            }
            const RetrievalScore s =
                leave_one_out(c, [&](std::size_t q, std::size_t m) {
                    return accurate_similarity(b, d[q], d[m]).normalized();
                });
            std::printf("| %.1f | %.1f | %.3f | %.3f |\n", jitter, r, s.nn,
                        s.first_tier);
            std::fflush(stdout);
        }
    }
}

void print_search()
{
    std::printf(
        "| parts | pairs | default / exhaustive: mean | min | "
        "default ms | exhaustive ms |\n");
    std::printf("|---|---|---|---|---|---|\n");
    const AccurateSearchOptions exhaustive{
        .exact_hypotheses = 0, .refine_count = 8, .refine_evaluations = 300};
    for (const int k : {2, 4, 6, 8})
    {
        Xoshiro256StarStar rng(static_cast<std::uint64_t>(100 + k));
        double sum = 0.0;
        double worst = 1.0;
        double t_default = 0.0;
        double t_full = 0.0;
        const int pairs = 40;
        SimilarityWorkspace ws;
        for (int i = 0; i < pairs; ++i)
        {
            const Descriptor a = builder8().build(
                random_parts(rng, k), Channel::Protrusion, Spread::Exact);
            const Descriptor b = builder8().build(
                random_parts(rng, k), Channel::Protrusion, Spread::Exact);
            auto t0 = bench::Clock::now();
            const double d =
                accurate_similarity(builder8(), a, b, {}, ws).score;
            t_default += bench::seconds_since(t0);
            t0 = bench::Clock::now();
            const double e =
                accurate_similarity(builder8(), a, b, exhaustive, ws).score;
            t_full += bench::seconds_since(t0);
            const double ratio = e > 0.0 ? d / e : 1.0;
            sum += ratio;
            worst = std::min(worst, ratio);
        }
        std::printf("| %d | %d | %.4f | %.4f | %.2f | %.2f |\n", k, pairs,
                    sum / pairs, worst, 1e3 * t_default / pairs,
                    1e3 * t_full / pairs);
    }
}

void print_bounds()
{
    // a synthetic database of 1200 models in 60 classes; each query is one
    // of its models. The exact top 10 by the accurate search: visit the
    // models in decreasing bound order, stop when the next bound cannot
    // beat the tenth best (admissible bounds keep the top 10 exact).
    const Collection c = make_collection(60, 20, 77);
    const SignatureBuilder sig(builder8());
    std::vector<Descriptor> d;
    std::vector<Signature> s;
    for (const auto& m : c.models)
    {
        d.push_back(builder8().build(m, Channel::Relation, Spread::Exact));
        s.push_back(sig.compute(d.back()));
    }
    const std::size_t n = d.size();
    std::printf(
        "| ranking | models | bound us/model | exact searches / query | "
        "score / bound (visited) | violations |\n");
    std::printf("|---|---|---|---|---|---|\n");
    for (const bool normalized : {false, true})
    {
        double tight = 0.0;
        double exact_evals = 0.0;
        double violations = 0.0;
        double bound_time = 0.0;
        const int queries = 20;
        SimilarityWorkspace ws;
        for (int qi = 0; qi < queries; ++qi)
        {
            const std::size_t q = static_cast<std::size_t>(qi) * 61 % n;
            const auto t0 = bench::Clock::now();
            std::vector<std::pair<double, std::size_t>> bounds(n);
            for (std::size_t m = 0; m < n; ++m)
            {
                bounds[m] = {normalized ? normalized_upper_bound(s[q], s[m])
                                        : similarity_upper_bound(s[q], s[m]),
                             m};
            }
            std::sort(bounds.begin(), bounds.end(),
                      [](const auto& x, const auto& y) {
                          return x.first > y.first ||
                                 (x.first == y.first && x.second < y.second);
                      });
            bound_time += bench::seconds_since(t0);
            std::vector<double> best;
            std::size_t visited = 0;
            for (const auto& [bound, m] : bounds)
            {
                if (best.size() >= 10 && bound <= best.back())
                {
                    break;
                }
                const SimilarityResult r =
                    accurate_similarity(builder8(), d[q], d[m], {}, ws);
                const double score = normalized ? r.normalized() : r.score;
                violations += score > bound ? 1.0 : 0.0;
                tight += bound > 0.0 ? score / bound : 1.0;
                ++visited;
                best.push_back(score);
                std::sort(best.begin(), best.end(), std::greater<>());
                if (best.size() > 10)
                {
                    best.pop_back();
                }
            }
            exact_evals += static_cast<double>(visited);
        }
        std::printf("| %s | %zu | %.3f | %.1f (%.1f %%) | %.3f | %.0f |\n",
                    normalized ? "normalised" : "raw", n,
                    1e6 * bound_time / queries / static_cast<double>(n),
                    exact_evals / queries,
                    100.0 * exact_evals / queries / static_cast<double>(n),
                    tight / exact_evals, violations);
        std::fflush(stdout);
    }
}

// The table search as eq. (3.4) reads, every table in full (the
// implementation before the staged search; the reference of --table-speed).
SimilarityResult reference_table_similarity(const CorrespondenceTables& t,
                                            const Descriptor& a,
                                            const Descriptor& b,
                                            Mirroring mirroring)
{
    SimilarityResult result;
    const std::size_t n = t.facet_count();
    std::vector<std::uint16_t> support;
    std::vector<float> av;
    for (std::uint32_t f = 0; f < n; ++f)
    {
        if (a.values[f] > 0.0F)
        {
            support.push_back(static_cast<std::uint16_t>(f));
            av.push_back(a.values[f]);
        }
    }
    if (support.empty() || b.mass <= 0.0)
    {
        return result;
    }
    std::vector<float> mb(n);
    for (std::size_t f = 0; f < n; ++f)
    {
        mb[f] = b.values[t.mirror()[f]];
    }
    double best = -1.0;
    const int passes = mirroring == Mirroring::Include ? 2 : 1;
    for (int pass = 0; pass < passes; ++pass)
    {
        const float* src = pass == 0 ? b.values.data() : mb.data();
        for (std::size_t r = 0; r < t.rotation_count(); ++r)
        {
            const std::uint16_t* row = t.table(r).data();
            double sum = 0.0;
            for (std::size_t k = 0; k < support.size(); ++k)
            {
                sum +=
                    static_cast<double>(std::min(av[k], src[row[support[k]]]));
            }
            if (sum > best)
            {
                best = sum;
                result.is_mirrored = pass == 1;
                result.rotation = t.rotation(r);
                if (pass == 1)
                {
                    result.rotation *= CorrespondenceTables::mirror_matrix();
                }
            }
        }
    }
    result.score = best;
    return result;
}

// CPU seconds of the calling thread (steadier than wall time on a shared
// machine).
double thread_cpu_s()
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) +
           1e-9 * static_cast<double>(ts.tv_nsec);
}

// Per-pair CPU time of the staged table search against the reference, on
// random pairs of 1 to 10 parts (n = 8, 3 spins), both channels and
// mirroring, with the fraction of rotations dropped early; and the same
// with a floor at 0.9 of the exact score (what a top-k search passes).
void print_table_speed()
{
    const CorrespondenceTables& t = tables8();
    (void)t.rotation_count();
    std::printf(
        "| parts | channel | mirrors | reference CPU ms/pair | staged CPU "
        "ms/pair | "
        "speed-up | dropped early | floor 0.9 CPU ms/pair | identical |\n"
        "|---:|---|---|---:|---:|---:|---:|---:|---|\n");
    Xoshiro256StarStar rng(41);
    constexpr int kPairs = 24;
    for (const int k : {1, 3, 6, 10})
    {
        for (const Channel ch : {Channel::Relation, Channel::Protrusion})
        {
            for (const Mirroring mir : {Mirroring::Exclude, Mirroring::Include})
            {
                double ref_s = 0.0;
                double new_s = 0.0;
                double floor_s = 0.0;
                double dropped = 0.0;
                bool identical = true;
                for (int i = 0; i < kPairs; ++i)
                {
                    const Descriptor a = builder8().build(random_parts(rng, k),
                                                          ch, Spread::Graph);
                    const Descriptor b = builder8().build(random_parts(rng, k),
                                                          ch, Spread::Graph);
                    auto t0 = thread_cpu_s();
                    const SimilarityResult ref =
                        reference_table_similarity(t, a, b, mir);
                    ref_s += (thread_cpu_s() - t0);
                    t0 = thread_cpu_s();
                    const SimilarityResult got =
                        table_similarity(t, a, b, {.mirroring = mir});
                    new_s += (thread_cpu_s() - t0);
                    t0 = thread_cpu_s();
                    const SimilarityResult floored = table_similarity(
                        t, a, b,
                        {.mirroring = mir, .score_floor = 0.9 * ref.score});
                    floor_s += (thread_cpu_s() - t0);
                    identical = identical && got.score == ref.score &&
                                got.is_mirrored == ref.is_mirrored &&
                                got.rotation == ref.rotation &&
                                floored.score == ref.score;
                    dropped += static_cast<double>(got.pruned_evaluations) /
                               static_cast<double>(
                                   std::max<std::size_t>(got.evaluations, 1));
                }
                std::printf(
                    "| %d | %s | %s | %.3f | %.3f | %.1f | %.1f %% | %.3f | "
                    "%s |\n",
                    k, std::string(to_string(ch)).c_str(),
                    mir == Mirroring::Include ? "yes" : "no",
                    1e3 * ref_s / kPairs, 1e3 * new_s / kPairs, ref_s / new_s,
                    100.0 * dropped / kPairs, 1e3 * floor_s / kPairs,
                    identical ? "yes" : "NO");
                std::fflush(stdout);
            }
        }
    }
}

// The .off files of `dir`, sorted; empty (with a message) if none.
std::vector<std::filesystem::path> off_files(const std::filesystem::path& dir)
{
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
    {
        if (e.path().extension() == ".off")
        {
            files.push_back(e.path());
        }
    }
    std::sort(files.begin(), files.end());
    if (files.empty())
    {
        std::printf("no .off files in %s\n", dir.string().c_str());
    }
    return files;
}

void print_distributions(const std::filesystem::path& dir)
{
    const std::vector<std::filesystem::path> files = off_files(dir);
    if (files.empty())
    {
        return;
    }
    std::vector<double> protrusion_s;
    std::vector<double> mu_s;
    std::vector<double> ratio_s;
    std::vector<double> ratio_share;
    std::vector<double> last_bin;
    double lowest = 1e300;
    double highest = 0.0;
    std::printf(
        "| faces | protrusion ms | mu ms | ratio ms "
        "|\n|---:|---:|---:|---:|\n");
    for (const auto& f : files)
    {
        const mesh::TriangleMesh m = mesh::read_mesh(f).mesh;
        const mesh::DualGraph dual =
            mesh::build_dual_graph(m, mesh::build_topology(m));
        const auto t0 = bench::Clock::now();
        const salience::ProtrusionResult p = salience::compute_protrusion(dual);
        protrusion_s.push_back(bench::seconds_since(t0));
        const auto t1 = bench::Clock::now();
        const MuDistribution mu = compute_mu_distribution(p.mu, dual.areas());
        mu_s.push_back(bench::seconds_since(t1));
        const auto t2 = bench::Clock::now();
        const RatioDistribution r =
            compute_ratio_distribution(dual, p.base_faces, p.patch_areas);
        ratio_s.push_back(bench::seconds_since(t2));
        ratio_share.push_back(ratio_s.back() / protrusion_s.back());
        last_bin.push_back(r.pdf.back());
        const double width =
            mu.options.range / static_cast<double>(mu.pdf.size());
        for (std::size_t i = 0; i < mu.pdf.size(); ++i)
        {
            if (mu.pdf[i] > 0.0)
            {
                lowest = std::min(lowest, static_cast<double>(i) * width);
                highest = std::max(highest, static_cast<double>(i + 1) * width);
            }
        }
        if (m.face_count() >= 18'000 && m.face_count() <= 22'000)
        {
            std::printf("| %zu | %.1f | %.2f | %.1f |\n", m.face_count(),
                        1e3 * protrusion_s.back(), 1e3 * mu_s.back(),
                        1e3 * ratio_s.back());
        }
    }
    std::printf(
        "%zu meshes; median ms: protrusion %.1f, mu distribution %.2f, "
        "ratio distribution %.1f (%.2f x protrusion; max %.1f ms)\n",
        files.size(), 1e3 * bench::median(protrusion_s),
        1e3 * bench::median(mu_s), 1e3 * bench::median(ratio_s),
        bench::median(ratio_share),
        1e3 * *std::max_element(ratio_s.begin(), ratio_s.end()));
    std::printf("mu / mean spans [%.3f, %.3f] (bin edges)\n", lowest, highest);
    std::printf("ratio last bin: median %.4f %%, max %.2f %%\n",
                100.0 * bench::median(last_bin),
                100.0 * *std::max_element(last_bin.begin(), last_bin.end()));
}

void print_spectrum(const std::filesystem::path& dir)
{
    const std::vector<std::filesystem::path> files = off_files(dir);
    if (files.empty())
    {
        return;
    }
    std::vector<double> s50;
    std::vector<double> s20;
    std::vector<double> weyl_first;
    std::vector<double> weyl_last;
    std::printf(
        "| mesh | faces | vertices | 50 eigenvalues ms | 20 ms | lambda_1 / "
        "4 pi | lambda_50 / 200 pi |\n|---|---:|---:|---:|---:|---:|---:|\n");
    for (const auto& f : files)
    {
        const mesh::TriangleMesh m = mesh::read_mesh(f).mesh;
        const auto t0 = bench::Clock::now();
        const LaplaceSpectrum full = compute_laplace_spectrum(m);
        s50.push_back(bench::seconds_since(t0));
        const auto t1 = bench::Clock::now();
        (void)compute_laplace_spectrum(m, {.eigenvalues = 20});
        s20.push_back(bench::seconds_since(t1));
        const double first =
            full.eigenvalues.front() / (4.0 * std::numbers::pi);
        const double last = full.eigenvalues.back() /
                            (4.0 * std::numbers::pi *
                             static_cast<double>(full.eigenvalues.size()));
        weyl_first.push_back(first);
        weyl_last.push_back(last);
        if (m.face_count() >= 18'000 && m.face_count() <= 22'000)
        {
            std::printf("| %s | %zu | %zu | %.1f | %.1f | %.3f | %.3f |\n",
                        f.filename().string().c_str(), m.face_count(),
                        full.vertices, 1e3 * s50.back(), 1e3 * s20.back(),
                        first, last);
        }
    }
    std::printf(
        "%zu meshes; median ms: 50 eigenvalues %.1f (max %.1f), 20 "
        "eigenvalues %.1f (max %.1f)\n",
        files.size(), 1e3 * bench::median(s50),
        1e3 * *std::max_element(s50.begin(), s50.end()),
        1e3 * bench::median(s20),
        1e3 * *std::max_element(s20.begin(), s20.end()));
    std::printf(
        "lambda_1 A / 4 pi: median %.3f; lambda_50 A / (4 pi 50): median "
        "%.3f [%.3f, %.3f]\n",
        bench::median(weyl_first), bench::median(weyl_last),
        *std::min_element(weyl_last.begin(), weyl_last.end()),
        *std::max_element(weyl_last.begin(), weyl_last.end()));
}

void print_d2(const std::filesystem::path& dir)
{
    const std::vector<std::filesystem::path> files = off_files(dir);
    if (files.empty())
    {
        return;
    }
    std::vector<double> times;
    std::vector<double> over3;
    std::vector<double> over4;
    std::size_t above = 0;
    for (const auto& f : files)
    {
        const mesh::TriangleMesh m = mesh::read_mesh(f).mesh;
        const auto t0 = bench::Clock::now();
        const D2Histogram h = compute_d2(m);
        times.push_back(bench::seconds_since(t0));
        over4.push_back(h.overflow_fraction);
        over3.push_back(compute_d2(m, {.range = 3.0}).overflow_fraction);
        above += h.overflow_fraction > 1e-3 ? 1U : 0U;
    }
    std::printf(
        "%zu meshes; D2 (2^20 pairs, 128 bins) median %.1f ms, max "
        "%.1f ms\n",
        files.size(), 1e3 * bench::median(times),
        1e3 * *std::max_element(times.begin(), times.end()));
    std::printf("beyond 3 means: median %.4f %%, max %.3f %%\n",
                100.0 * bench::median(over3),
                100.0 * *std::max_element(over3.begin(), over3.end()));
    std::printf(
        "beyond 4 means: median %.4f %%, max %.3f %%; meshes above "
        "0.1 %%: %zu\n",
        100.0 * bench::median(over4),
        100.0 * *std::max_element(over4.begin(), over4.end()), above);
}

}  // namespace

int main(int argc, char** argv)
{
    for (int i = 1; i < argc; ++i)
    {
        if (std::strcmp(argv[i], "--uniformity") == 0)
        {
            print_uniformity();
            return 0;
        }
        if (std::strcmp(argv[i], "--tables") == 0)
        {
            print_tables();
            return 0;
        }
        if (std::strcmp(argv[i], "--retrieval") == 0)
        {
            print_retrieval();
            return 0;
        }
        if (std::strcmp(argv[i], "--radius-sweep") == 0)
        {
            print_radius_sweep();
            return 0;
        }
        if (std::strcmp(argv[i], "--search") == 0)
        {
            print_search();
            return 0;
        }
        if (std::strcmp(argv[i], "--bounds") == 0)
        {
            print_bounds();
            return 0;
        }
        if (std::strcmp(argv[i], "--table-speed") == 0)
        {
            print_table_speed();
            return 0;
        }
        if (std::strcmp(argv[i], "--d2") == 0 && i + 1 < argc)
        {
            print_d2(argv[i + 1]);
            return 0;
        }
        if (std::strcmp(argv[i], "--distributions") == 0 && i + 1 < argc)
        {
            print_distributions(argv[i + 1]);
            return 0;
        }
        if (std::strcmp(argv[i], "--spectrum") == 0 && i + 1 < argc)
        {
            print_spectrum(argv[i + 1]);
            return 0;
        }
    }
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
    {
        return 1;
    }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
