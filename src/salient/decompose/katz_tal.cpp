// SPDX-License-Identifier: GPL-3.0-or-later
// Katz & Tal's fuzzy k-means decomposition (SIGGRAPH 2003), the baseline of
// the seed's §2.3.2: per connected component, arc weights, representatives
// and k from G(k), fuzzy k-means, fuzzy regions cut with the capacity of
// eq. (2.15) (cut_region()), and a clean-up that keeps segments connected;
// optionally recursive. No all-pairs distances: one Dijkstra per quadrature
// face, per farthest-point representative and per moved representative.
#include "salient/decompose/katz_tal.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include "salient/core/assert.h"
#include "salient/core/clock.h"
#include "salient/core/error.h"
#include "salient/mesh/geodesics.h"
#include "salient/salience/protrusion.h"

namespace salient::decompose {
namespace {

constexpr std::uint32_t kNone = mesh::kNoNode;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kMaxEta = 1e6;
constexpr std::size_t kMaxIterations = 1000;
constexpr double kMaxWeightExponent = 8.0;
constexpr std::size_t kMaxSamples = 4096;
constexpr std::size_t kMaxLevels = 16;
constexpr std::size_t kMaxThreads = 4096;
constexpr std::size_t kFaceGrain = 2048;

void check_range(const char* field, double value, double lo, double hi,
                 const char* what)
{
    // isfinite first: an ordered comparison with NaN raises FE_INVALID.
    if (!std::isfinite(value) || value < lo || value > hi)
    {
        throw InvalidOptions(std::string("KatzTalOptions::") + field + " = " +
                             std::to_string(value) + ": must be in " + what);
    }
}

void check_count(const char* field, std::size_t value, std::size_t lo,
                 std::size_t hi)
{
    if (value < lo || value > hi)
    {
        throw InvalidOptions(std::string("KatzTalOptions::") + field + " = " +
                             std::to_string(value) + ": must be in [" +
                             std::to_string(lo) + ", " + std::to_string(hi) +
                             "]");
    }
}

// A value with the face it belongs to; the smaller value wins, ties go to
// the smaller face, so a parallel reduction gives the serial answer.
struct Best
{
    double value = kInfinity;
    std::uint32_t face = kNone;

    void offer(double v, std::uint32_t f)
    {
        if (v < value || (v == value && f < face))
        {
            value = v;
            face = f;
        }
    }
};

// argmin over v in [0, n) of cost(v), deterministic.
template <class Cost>
Best parallel_argmin(std::size_t n, const Cost& cost)
{
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n, kFaceGrain), Best{},
        [&](const tbb::blocked_range<std::size_t>& range, Best best) {
            for (std::size_t v = range.begin(); v != range.end(); ++v)
            {
                best.offer(cost(v), static_cast<std::uint32_t>(v));
            }
            return best;
        },
        [](Best a, const Best& b) {
            a.offer(b.value, b.face);
            return a;
        });
}

// What every k-way run shares: the inputs and the per-arc quantities.
struct Context
{
    const mesh::DualGraph& dual;
    const KatzTalOptions& opt;
    CutCapacities capacities;
    // Katz-Tal arc weight per dual arc.
    std::vector<double> weight;
    // Angle between face normals per dual arc (only when levels > 1).
    std::vector<double> normal_angle;
};

// A face set with its induced dual subgraph in local indices 0 .. n - 1.
struct Subgraph
{
    std::vector<std::uint32_t> face;  // local -> dual node, increasing
    std::vector<std::uint32_t> offsets;
    std::vector<std::uint32_t> targets;
    std::vector<double> weights;
    std::vector<std::uint32_t> arc;  // local arc -> dual arc

    [[nodiscard]] std::size_t size() const { return face.size(); }
    [[nodiscard]] mesh::GraphView view() const
    {
        return {offsets, targets, weights};
    }
};

// The subgraph induced by `faces` (increasing). `local_of` maps dual nodes
// to local ones; it holds kNone everywhere on entry and on return.
Subgraph make_subgraph(const Context& ctx, std::vector<std::uint32_t> faces,
                       std::vector<std::uint32_t>& local_of)
{
    Subgraph sg;
    sg.face = std::move(faces);
    const std::size_t n = sg.face.size();
    for (std::size_t i = 0; i < n; ++i)
    {
        local_of[sg.face[i]] = static_cast<std::uint32_t>(i);
    }
    const auto offsets = ctx.dual.offsets();
    const auto targets = ctx.dual.targets();
    sg.offsets.assign(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i)
    {
        const std::uint32_t u = sg.face[i];
        for (std::uint32_t a = offsets[u]; a < offsets[u + 1]; ++a)
        {
            const std::uint32_t lv = local_of[targets[a]];
            if (lv != kNone)
            {
                sg.targets.push_back(lv);
                sg.weights.push_back(ctx.weight[a]);
                sg.arc.push_back(a);
            }
        }
        sg.offsets[i + 1] = static_cast<std::uint32_t>(sg.targets.size());
    }
    for (const std::uint32_t u : sg.face)
    {
        local_of[u] = kNone;
    }
    return sg;
}

// Connected components of the dual graph, each as increasing face indices,
// ordered by their smallest face.
std::vector<std::vector<std::uint32_t>> dual_components(
    const mesh::DualGraph& dual)
{
    const salience::DualComponents comps =
        salience::label_dual_components(dual);
    std::vector<std::vector<std::uint32_t>> out(comps.count());
    for (std::size_t c = 0; c < comps.count(); ++c)
    {
        out[c].reserve(comps.face_counts[c]);
    }
    for (std::size_t f = 0; f < comps.face_component.size(); ++f)
    {
        out[comps.face_component[f]].push_back(static_cast<std::uint32_t>(f));
    }
    return out;
}

// Quadrature for sums of distances over all faces: m sample faces, their
// distance rows and the geodesic Voronoi cell of every face.
struct Quadrature
{
    std::size_t m = 0;
    std::vector<float> rows;          // n by m, face-major: Dist(v, sample i)
    std::vector<std::uint32_t> cell;  // per face: its nearest sample
    std::vector<double> cell_size;    // per sample: faces in its cell
};

// Choice: the samples are spread by farthest-point sampling of the face
// centroids in space (no Dijkstra, so the rows can then be computed in
// parallel), starting from the centroid farthest from the area-weighted
// centre; this depends on neither vertex nor face order. Rows are floats:
// they only propose candidates, which are then checked exactly.
Quadrature build_quadrature(const Context& ctx, const Subgraph& sg,
                            const mesh::GeodesicSolver& solver)
{
    const std::size_t n = sg.size();
    const auto centroids = ctx.dual.centroids();
    const auto areas = ctx.dual.areas();
    Quadrature q;
    q.m = std::min(ctx.opt.sample_count, n);
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double area = 0.0;
    for (const std::uint32_t u : sg.face)
    {
        centre += areas[u] * centroids[u];
        area += areas[u];
    }
    if (area > 0.0)
    {
        centre /= area;
    }
    std::vector<double> d2(n);
    for (std::size_t i = 0; i < n; ++i)
    {
        d2[i] = -(centroids[sg.face[i]] - centre).squaredNorm();
    }
    std::vector<std::uint32_t> samples;
    samples.reserve(q.m);
    std::vector<std::uint8_t> is_sample(n, 0);
    for (std::size_t s = 0; s < q.m; ++s)
    {
        // The first pass takes the farthest from the centre (d2 holds minus
        // that distance), later ones the farthest from the samples so far.
        Best far;
        for (std::size_t i = 0; i < n; ++i)
        {
            if (is_sample[i] == 0)
            {
                far.offer(s == 0 ? d2[i] : -d2[i],
                          static_cast<std::uint32_t>(i));
            }
        }
        const std::uint32_t pick = far.face;
        samples.push_back(pick);
        is_sample[pick] = 1;
        const Eigen::Vector3d& p = centroids[sg.face[pick]];
        for (std::size_t i = 0; i < n; ++i)
        {
            const double d = (centroids[sg.face[i]] - p).squaredNorm();
            d2[i] = s == 0 ? d : std::min(d2[i], d);
        }
    }

    q.rows.assign(n * q.m, 0.0F);
    const std::size_t m = q.m;
    mesh::for_each_source(
        solver, samples, {},
        [&](std::size_t i, const mesh::DijkstraWorkspace& ws) {
            SALIENT_ASSERT(ws.settled().size() == n, "a subgraph is connected");
            for (const mesh::SettledNode& s : ws.settled())
            {
                q.rows[s.node * m + i] = static_cast<float>(s.distance);
            }
        });
    q.cell.resize(n);
    q.cell_size.assign(m, 0.0);
    for (std::size_t v = 0; v < n; ++v)
    {
        const float* row = &q.rows[v * m];
        q.cell[v] =
            static_cast<std::uint32_t>(std::min_element(row, row + m) - row);
        q.cell_size[q.cell[v]] += 1.0;
    }
    return q;
}

// The face minimising the sum of distances to all faces, approximated by
// sum_i |cell_i| Dist(v, sample_i) (exact when every face is a sample).
std::uint32_t central_face(const Quadrature& q, std::size_t n)
{
    const std::size_t m = q.m;
    return parallel_argmin(n,
                           [&](std::size_t v) {
                               double sum = 0.0;
                               for (std::size_t i = 0; i < m; ++i)
                               {
                                   sum += q.cell_size[i] * q.rows[v * m + i];
                               }
                               return sum;
                           })
        .face;
}

// Full distances from one face into `row`.
void distances_from(const mesh::GeodesicSolver& solver, std::uint32_t source,
                    mesh::DijkstraWorkspace& ws, std::vector<double>& row)
{
    solver.run(source, ws);
    row.resize(solver.node_count());
    ws.copy_distances(row);
}

// Farthest-point representatives from the central face, with their
// distance rows and G: g[i] = min distance of rep i to reps 0 .. i - 1.
struct Seeds
{
    std::vector<std::uint32_t> reps;
    std::vector<std::vector<double>> rows;
    std::vector<double> g;
};

Seeds farthest_representatives(const mesh::GeodesicSolver& solver,
                               std::uint32_t centre, std::size_t count)
{
    const std::size_t n = solver.node_count();
    mesh::DijkstraWorkspace ws(n);
    Seeds s;
    s.reps.push_back(centre);
    s.rows.emplace_back();
    distances_from(solver, centre, ws, s.rows.back());
    s.g.push_back(kInfinity);
    std::vector<double> nearest = s.rows.back();
    while (s.reps.size() < count)
    {
        // The face maximising the minimum distance to those chosen.
        Best far;
        for (std::size_t v = 0; v < n; ++v)
        {
            far.offer(-nearest[v], static_cast<std::uint32_t>(v));
        }
        const double g = -far.value;
        if (!(g > 0.0))
        {
            break;  // every face is at distance 0 from a representative
        }
        s.reps.push_back(far.face);
        s.g.push_back(g);
        s.rows.emplace_back();
        distances_from(solver, far.face, ws, s.rows.back());
        const std::vector<double>& row = s.rows.back();
        for (std::size_t v = 0; v < n; ++v)
        {
            nearest[v] = std::min(nearest[v], row[v]);
        }
    }
    return s;
}

// k at the largest drop of G: argmax_{2 <= k <= found - 1} G(k) - G(k + 1),
// with G(k) = g[k - 1]. Choice: ties go to the smaller k; with only one or
// two representatives (a tiny component) k is their number.
std::size_t choose_k(std::span<const double> g)
{
    const std::size_t found = g.size();
    if (found <= 2)
    {
        return found;
    }
    std::size_t best_k = 2;
    double best_drop = -kInfinity;
    for (std::size_t k = 2; k + 1 <= found; ++k)
    {
        const double drop = g[k - 1] - g[k];
        if (drop > best_drop)
        {
            best_drop = drop;
            best_k = k;
        }
    }
    return best_k;
}

// P_S(f) = (1 / Dist(f, REP_S)) / sum_l (1 / Dist(f, REP_l)) for face v
// into p[0 .. k), computed as (d_min / d_S) / sum_l (d_min / d_l) so that
// nothing overflows; a face at distance 0 from some representatives belongs
// to the first of them.
void face_probabilities(const std::vector<std::vector<double>>& rows,
                        std::size_t v, double* p)
{
    const std::size_t k = rows.size();
    double d_min = kInfinity;
    std::size_t l_min = 0;
    for (std::size_t l = 0; l < k; ++l)
    {
        if (rows[l][v] < d_min)
        {
            d_min = rows[l][v];
            l_min = l;
        }
    }
    if (!(d_min > 0.0))
    {
        std::fill(p, p + k, 0.0);
        p[l_min] = 1.0;
        return;
    }
    double sum = 0.0;
    for (std::size_t l = 0; l < k; ++l)
    {
        p[l] = d_min / rows[l][v];
        sum += p[l];
    }
    for (std::size_t l = 0; l < k; ++l)
    {
        p[l] /= sum;
    }
}

// Membership probabilities of every face, #n by k, row-major.
void compute_probabilities(const std::vector<std::vector<double>>& rows,
                           std::size_t n, std::vector<double>& prob)
{
    const std::size_t k = rows.size();
    prob.resize(n * k);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kFaceGrain),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          for (std::size_t v = range.begin(); v != range.end();
                               ++v)
                          {
                              face_probabilities(rows, v, &prob[v * k]);
                          }
                      });
}

// The two most probable patches of face v (ties: smaller index first).
std::pair<std::uint32_t, std::uint32_t> top_two(const double* p, std::size_t k)
{
    std::uint32_t first = 0;
    std::uint32_t second = kNone;
    for (std::uint32_t l = 1; l < k; ++l)
    {
        if (p[l] > p[first])
        {
            second = first;
            first = l;
        }
        else if (second == kNone || p[l] > p[second])
        {
            second = l;
        }
    }
    return {first, second};
}

// One round of re-choosing representatives: REP_S = argmin over all faces
// of sum_f P_S(f)^q Dist(face, f) (q = 1: Katz & Tal). The quadrature sum
// proposes a face; the exact sum (its Dijkstra) must beat the current one.
// Returns whether a representative moved.
bool rechoose_representatives(const mesh::GeodesicSolver& solver,
                              const Quadrature& q, double exponent,
                              std::span<const double> prob,
                              std::vector<std::uint32_t>& reps,
                              std::vector<std::vector<double>>& rows)
{
    const std::size_t n = solver.node_count();
    const std::size_t k = reps.size();
    const std::size_t m = q.m;
    // The weights P_S(f)^q, and W_iS = their sum over the faces of cell i.
    std::vector<double> weight(prob.begin(), prob.end());
    if (exponent != 1.0)
    {
        for (double& x : weight)
        {
            x = std::pow(x, exponent);
        }
    }
    std::vector<double> w(m * k, 0.0);
    for (std::size_t v = 0; v < n; ++v)
    {
        for (std::size_t l = 0; l < k; ++l)
        {
            w[q.cell[v] * k + l] += weight[v * k + l];
        }
    }
    // Candidates: per patch, the face of least quadrature sum
    // sum_i W_iS Dist(face, sample i).
    using Bests = std::vector<Best>;
    const Bests proposal = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n, kFaceGrain), Bests(k),
        [&](const tbb::blocked_range<std::size_t>& range, Bests best) {
            std::vector<double> sum(k);
            for (std::size_t v = range.begin(); v != range.end(); ++v)
            {
                std::fill(sum.begin(), sum.end(), 0.0);
                for (std::size_t i = 0; i < m; ++i)
                {
                    const double d = q.rows[v * m + i];
                    for (std::size_t l = 0; l < k; ++l)
                    {
                        sum[l] += w[i * k + l] * d;
                    }
                }
                for (std::size_t l = 0; l < k; ++l)
                {
                    best[l].offer(sum[l], static_cast<std::uint32_t>(v));
                }
            }
            return best;
        },
        [](Bests a, const Bests& b) {
            for (std::size_t l = 0; l < a.size(); ++l)
            {
                a[l].offer(b[l].value, b[l].face);
            }
            return a;
        });
    std::vector<std::uint32_t> moved;
    std::vector<std::uint32_t> candidates;
    for (std::uint32_t l = 0; l < k; ++l)
    {
        if (proposal[l].face != kNone && proposal[l].face != reps[l])
        {
            moved.push_back(l);
            candidates.push_back(proposal[l].face);
        }
    }
    if (candidates.empty())
    {
        return false;
    }
    std::vector<std::vector<double>> candidate_rows(candidates.size());
    mesh::for_each_source(
        solver, candidates, {},
        [&](std::size_t i, const mesh::DijkstraWorkspace& ws) {
            candidate_rows[i].resize(n);
            ws.copy_distances(candidate_rows[i]);
        });
    // Choice: accept in patch order, only an exact improvement, and never
    // onto another patch's representative (two patches with one
    // representative would share every probability).
    bool changed = false;
    for (std::size_t c = 0; c < moved.size(); ++c)
    {
        const std::uint32_t l = moved[c];
        double now = 0.0;
        double proposed = 0.0;
        for (std::size_t v = 0; v < n; ++v)
        {
            now += weight[v * k + l] * rows[l][v];
            proposed += weight[v * k + l] * candidate_rows[c][v];
        }
        const bool taken =
            std::find(reps.begin(), reps.end(), candidates[c]) != reps.end();
        if (proposed < now && !taken)
        {
            reps[l] = candidates[c];
            rows[l] = std::move(candidate_rows[c]);
            changed = true;
        }
    }
    return changed;
}

// Per-thread buffers of the cuts: the min-cut workspace and a stamp per
// local face for collecting rims without duplicates.
struct CutScratch
{
    MinCutWorkspace ws;
    std::vector<std::uint32_t> stamp;
    std::uint32_t generation = 0;
};

// Steps 4-5: the fuzzy decomposition and one minimum cut per pair of
// patches with fuzzy faces between them. Returns the fuzzy face count;
// `label` receives each face's patch.
std::size_t fuzzy_cut(const Context& ctx, const Subgraph& sg,
                      std::span<const double> prob, std::size_t k,
                      std::vector<std::uint32_t>& label)
{
    const std::size_t n = sg.size();
    const double threshold = 0.5 + ctx.opt.epsilon;
    label.assign(n, 0);
    std::vector<std::uint8_t> is_fuzzy(n, 0);
    std::vector<std::uint32_t> pair_of(n, kNone);
    std::size_t fuzzy = 0;
    for (std::size_t v = 0; v < n; ++v)
    {
        const double* p = &prob[v * k];
        const auto [i, j] = top_two(p, k);
        label[v] = i;
        if (j == kNone)
        {
            continue;
        }
        const double share = ctx.opt.fuzzy_rule == FuzzyRule::Absolute
                                 ? p[i]
                                 : p[i] / (p[i] + p[j]);
        if (!(share > threshold))
        {
            is_fuzzy[v] = 1;
            pair_of[v] =
                static_cast<std::uint32_t>(std::min(i, j) * k + std::max(i, j));
            ++fuzzy;
        }
    }
    if (fuzzy == 0)
    {
        return 0;
    }
    // Fuzzy faces grouped by pair (counting sort, pairs in order).
    std::vector<std::uint32_t> start(k * k + 1, 0);
    for (std::size_t v = 0; v < n; ++v)
    {
        if (is_fuzzy[v] != 0)
        {
            ++start[pair_of[v] + 1];
        }
    }
    std::vector<std::uint32_t> pairs;
    for (std::size_t p = 0; p < k * k; ++p)
    {
        if (start[p + 1] > 0)
        {
            pairs.push_back(static_cast<std::uint32_t>(p));
        }
        start[p + 1] += start[p];
    }
    std::vector<std::uint32_t> grouped(fuzzy);
    {
        std::vector<std::uint32_t> cursor(start.begin(), start.end() - 1);
        for (std::size_t v = 0; v < n; ++v)
        {
            if (is_fuzzy[v] != 0)
            {
                grouped[cursor[pair_of[v]]++] = static_cast<std::uint32_t>(v);
            }
        }
    }

    // One cut per pair, in parallel: the regions are disjoint and the rims
    // are assigned faces, which no cut changes.
    std::vector<std::uint32_t> cut_label(label);
    tbb::enumerable_thread_specific<CutScratch> scratch;
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, pairs.size(), 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
            CutScratch& s = scratch.local();
            if (s.stamp.size() != n)
            {
                s.stamp.assign(n, 0);
                s.generation = 0;
            }
            for (std::size_t r = range.begin(); r != range.end(); ++r)
            {
                const std::uint32_t pair = pairs[r];
                const auto a = static_cast<std::uint32_t>(pair / k);
                const auto b = static_cast<std::uint32_t>(pair % k);
                const std::span<const std::uint32_t> faces(
                    grouped.data() + start[pair],
                    start[pair + 1] - start[pair]);
                if (++s.generation == 0)
                {
                    std::fill(s.stamp.begin(), s.stamp.end(), 0);
                    s.generation = 1;
                }
                // Rims: faces assigned to a or b that touch the region.
                std::vector<FaceId> region;
                std::vector<FaceId> sources;
                std::vector<FaceId> sinks;
                region.reserve(faces.size());
                for (const std::uint32_t v : faces)
                {
                    region.emplace_back(sg.face[v]);
                    for (std::uint32_t e = sg.offsets[v]; e < sg.offsets[v + 1];
                         ++e)
                    {
                        const std::uint32_t u = sg.targets[e];
                        if (is_fuzzy[u] != 0 || s.stamp[u] == s.generation ||
                            (label[u] != a && label[u] != b))
                        {
                            continue;
                        }
                        s.stamp[u] = s.generation;
                        (label[u] == a ? sources : sinks)
                            .emplace_back(sg.face[u]);
                    }
                }
                if (sources.empty() && sinks.empty())
                {
                    // Choice: a fuzzy region that touches neither patch
                    // keeps each face's most probable patch.
                    continue;
                }
                const RegionCut cut = cut_region(ctx.dual, ctx.capacities,
                                                 region, sources, sinks, s.ws);
                for (std::size_t i = 0; i < faces.size(); ++i)
                {
                    cut_label[faces[i]] = cut.is_source_side[i] != 0 ? a : b;
                }
            }
        });
    label = std::move(cut_label);
    return fuzzy;
}

// Step 6. Choice: Katz & Tal's patches may come out in several pieces (a
// cut, or P, can leave islands); rather than split them into more segments,
// every patch keeps the connected piece holding its representative and the
// faces of other pieces join the kept piece nearest to them (the nearest
// source of a multi-source Dijkstra from all kept faces, whose shortest-path
// trees keep each grown patch connected).
void keep_connected(const Subgraph& sg, const mesh::GeodesicSolver& solver,
                    std::span<const std::uint32_t> reps,
                    std::vector<std::uint32_t>& label)
{
    const std::size_t n = sg.size();
    std::vector<std::uint8_t> kept(n, 0);
    std::vector<std::uint32_t> stack;
    std::size_t kept_count = 0;
    for (const std::uint32_t r : reps)
    {
        kept[r] = 1;
        stack.assign(1, r);
        while (!stack.empty())
        {
            const std::uint32_t u = stack.back();
            stack.pop_back();
            ++kept_count;
            for (std::uint32_t e = sg.offsets[u]; e < sg.offsets[u + 1]; ++e)
            {
                const std::uint32_t v = sg.targets[e];
                if (kept[v] == 0 && label[v] == label[u])
                {
                    kept[v] = 1;
                    stack.push_back(v);
                }
            }
        }
    }
    if (kept_count == n)
    {
        return;
    }
    std::vector<std::uint32_t> sources;
    sources.reserve(kept_count);
    for (std::size_t v = 0; v < n; ++v)
    {
        if (kept[v] != 0)
        {
            sources.push_back(static_cast<std::uint32_t>(v));
        }
    }
    mesh::DijkstraWorkspace ws(n);
    solver.run(sources, ws);
    for (std::size_t v = 0; v < n; ++v)
    {
        if (kept[v] == 0)
        {
            const std::uint32_t s =
                ws.nearest_source(static_cast<std::uint32_t>(v));
            SALIENT_ASSERT(s != kNone, "a subgraph is connected");
            label[v] = label[sources[s]];
        }
    }
}

// A patch of a k-way run: its faces (dual nodes, increasing) and its
// representative (a dual node).
struct Patch
{
    std::vector<std::uint32_t> faces;
    std::uint32_t representative = kNone;
};

struct KWay
{
    std::vector<Patch> patches;
    std::vector<std::uint32_t> seeds;  // farthest-point representatives
    std::vector<double> g;
    std::size_t k = 1;
    std::size_t iterations = 0;
    std::size_t fuzzy = 0;
};

// One Katz-Tal k-way decomposition of a connected subgraph. forced_k = 0
// chooses k by G(k); min_g2 > 0 keeps the subgraph whole if its G(2) is
// smaller (the hierarchical stopping rule).
KWay decompose_k_way(const Context& ctx, const Subgraph& sg,
                     std::size_t forced_k, double min_g2,
                     KatzTalTimings& timings)
{
    const std::size_t n = sg.size();
    const mesh::GeodesicSolver solver(sg.view());
    KWay out;

    // Step 2: quadrature, central face, farthest-point representatives.
    auto t0 = Clock::now();
    const Quadrature q = build_quadrature(ctx, sg, solver);
    const std::uint32_t centre = central_face(q, n);
    const std::size_t wanted =
        forced_k > 0 ? forced_k : ctx.opt.max_patches + 1;
    Seeds seeds = farthest_representatives(solver, centre, wanted);
    out.g = seeds.g;
    for (const std::uint32_t r : seeds.reps)
    {
        out.seeds.push_back(sg.face[r]);
    }
    out.k = forced_k > 0 ? seeds.reps.size() : choose_k(seeds.g);
    if (out.k > 1 && min_g2 > 0.0 && seeds.g[1] < min_g2)
    {
        out.k = 1;
    }
    timings.representatives_seconds += seconds_since(t0);
    if (out.k <= 1)
    {
        out.patches.push_back({sg.face, sg.face[centre]});
        return out;
    }
    const std::size_t k = out.k;
    std::vector<std::uint32_t> reps(
        seeds.reps.begin(),
        seeds.reps.begin() + static_cast<std::ptrdiff_t>(k));
    seeds.rows.resize(k);
    std::vector<std::vector<double>> rows = std::move(seeds.rows);

    // Step 3: fuzzy k-means.
    t0 = Clock::now();
    std::vector<double> prob;
    compute_probabilities(rows, n, prob);
    while (out.iterations < ctx.opt.max_iterations)
    {
        ++out.iterations;
        if (!rechoose_representatives(solver, q, ctx.opt.weight_exponent, prob,
                                      reps, rows))
        {
            break;
        }
        compute_probabilities(rows, n, prob);
    }
    timings.clustering_seconds += seconds_since(t0);

    // Steps 4-6: fuzzy regions, minimum cuts, connected patches.
    t0 = Clock::now();
    std::vector<std::uint32_t> label;
    out.fuzzy = fuzzy_cut(ctx, sg, prob, k, label);
    keep_connected(sg, solver, reps, label);
    out.patches.resize(k);
    for (std::size_t l = 0; l < k; ++l)
    {
        out.patches[l].representative = sg.face[reps[l]];
    }
    for (std::size_t v = 0; v < n; ++v)
    {
        out.patches[label[v]].faces.push_back(sg.face[v]);
    }
    timings.cut_seconds += seconds_since(t0);
    return out;
}

// max - min of the normal angle over the arcs inside `sg`.
double angle_range(const Context& ctx, const Subgraph& sg)
{
    if (sg.arc.empty())
    {
        return 0.0;
    }
    double lo = kInfinity;
    double hi = -kInfinity;
    for (const std::uint32_t a : sg.arc)
    {
        lo = std::min(lo, ctx.normal_angle[a]);
        hi = std::max(hi, ctx.normal_angle[a]);
    }
    return hi - lo;
}

struct Statistics
{
    std::vector<std::uint32_t> seeds;
    std::vector<double> g;
    std::size_t chosen_k = 0;
    std::size_t iterations = 0;
    std::size_t fuzzy = 0;
};

// Decomposes the connected subgraph `sg` at `level` and below, appending
// the leaf patches. root_g2 is the component's G(2) (unused at the top).
void decompose_recursive(const Context& ctx, const Subgraph& sg,
                         std::size_t level, double root_g2,
                         std::vector<std::uint32_t>& local_of,
                         std::vector<Patch>& leaves, Statistics& stats,
                         bool is_reported, KatzTalTimings& timings)
{
    const bool is_top = level == 0;
    const std::size_t forced_k = is_top ? ctx.opt.patch_count : 0;
    const double min_g2 = is_top ? 0.0 : ctx.opt.min_distance_ratio * root_g2;
    KWay kway = decompose_k_way(ctx, sg, forced_k, min_g2, timings);
    stats.fuzzy += kway.fuzzy;
    if (is_top)
    {
        root_g2 = kway.g.size() > 1 ? kway.g[1] : 0.0;
        if (is_reported)
        {
            stats.seeds = kway.seeds;
            stats.g = kway.g;
            stats.chosen_k = kway.k;
            stats.iterations = kway.iterations;
        }
    }
    for (Patch& patch : kway.patches)
    {
        // Stopping rules: the level limit, a single face, a patch whose
        // normals hardly turn, and (inside decompose_k_way) a small G(2).
        if (kway.patches.size() > 1 && level + 1 < ctx.opt.levels &&
            patch.faces.size() > 1)
        {
            const Subgraph child = make_subgraph(ctx, patch.faces, local_of);
            if (angle_range(ctx, child) >= ctx.opt.min_angle_range_rad)
            {
                decompose_recursive(ctx, child, level + 1, root_g2, local_of,
                                    leaves, stats, false, timings);
                continue;
            }
        }
        leaves.push_back(std::move(patch));
    }
}

KatzTalSegmentation run(const mesh::TriangleMesh& mesh,
                        const mesh::Topology& topology,
                        const mesh::DualGraph& dual, const KatzTalOptions& opt)
{
    const auto t_start = Clock::now();
    const std::size_t n = dual.node_count();
    KatzTalSegmentation out;
    Context ctx{dual, opt, {}, {}, {}};

    // Step 1: capacities of eq. (2.15) and the Katz-Tal arc weights.
    ctx.capacities = compute_cut_capacities(
        mesh, topology, dual,
        {.convex_eta = opt.convex_eta, .concave_eta = opt.concave_eta});
    const auto lengths = dual.lengths();
    double length_sum = 0.0;
    for (const double len : lengths)
    {
        length_sum += len;
    }
    const double length_mean =
        lengths.empty() ? 0.0
                        : length_sum / static_cast<double>(lengths.size());
    const double geodesic_scale = length_mean > 0.0 ? 1.0 / length_mean : 0.0;
    ctx.weight.resize(dual.arc_count());
    for (std::size_t a = 0; a < dual.arc_count(); ++a)
    {
        // Ang_Dist / avg(Ang_Dist) = 1 / Cap - 1 by eq. (2.15) (0 when every
        // pair of faces is coplanar).
        const double angular = 1.0 / ctx.capacities.capacity[a] - 1.0;
        ctx.weight[a] = opt.delta * lengths[a] * geodesic_scale +
                        (1.0 - opt.delta) * angular;
    }
    if (opt.levels > 1)
    {
        ctx.normal_angle.resize(dual.arc_count());
        tbb::parallel_for(
            tbb::blocked_range<std::size_t>(0, dual.arc_count(), kFaceGrain),
            [&](const tbb::blocked_range<std::size_t>& range) {
                for (std::size_t a = range.begin(); a != range.end(); ++a)
                {
                    ctx.normal_angle[a] =
                        mesh::arc_dihedral_angle(mesh, topology, dual, a)
                            .normal_angle_rad;
                }
            });
    }
    std::vector<std::vector<std::uint32_t>> components = dual_components(dual);
    out.component_count = components.size();
    out.timings.setup_seconds = seconds_since(t_start);

    // Steps 2-6. Choice: each connected component on its own (distances
    // between components are infinite); statistics from the largest one.
    std::size_t largest = 0;
    for (std::size_t c = 1; c < components.size(); ++c)
    {
        if (components[c].size() > components[largest].size())
        {
            largest = c;
        }
    }
    std::vector<std::uint32_t> local_of(n, kNone);
    std::vector<Patch> leaves;
    Statistics stats;
    for (std::size_t c = 0; c < components.size(); ++c)
    {
        const Subgraph sg =
            make_subgraph(ctx, std::move(components[c]), local_of);
        decompose_recursive(ctx, sg, 0, 0.0, local_of, leaves, stats,
                            c == largest, out.timings);
    }

    // Labels numbered in order of first appearance in face order.
    std::vector<std::uint32_t> leaf_of(n, kNone);
    for (std::size_t p = 0; p < leaves.size(); ++p)
    {
        for (const std::uint32_t f : leaves[p].faces)
        {
            leaf_of[f] = static_cast<std::uint32_t>(p);
        }
    }
    std::vector<std::int32_t> segment_of_leaf(leaves.size(), -1);
    out.labels.resize(n);
    for (std::size_t f = 0; f < n; ++f)
    {
        SALIENT_ASSERT(leaf_of[f] != kNone, "every face is in a leaf patch");
        std::int32_t& s = segment_of_leaf[leaf_of[f]];
        if (s < 0)
        {
            s = static_cast<std::int32_t>(out.representatives.size());
            out.representatives.emplace_back(leaves[leaf_of[f]].representative);
        }
        out.labels[f] = s;
    }
    out.segment_count = out.representatives.size();
    for (const std::uint32_t f : stats.seeds)
    {
        out.initial_representatives.emplace_back(f);
    }
    out.g_of_k = std::move(stats.g);
    out.chosen_k = stats.chosen_k;
    out.iterations = stats.iterations;
    out.fuzzy_face_count = stats.fuzzy;
    out.timings.total_seconds = seconds_since(t_start);
    return out;
}

}  // namespace

void KatzTalOptions::validate() const
{
    check_range("delta", delta, 0.0, 1.0, "[0, 1]");
    if (!std::isfinite(convex_eta) || convex_eta <= 0.0 || convex_eta > kMaxEta)
    {
        throw InvalidOptions(
            "KatzTalOptions::convex_eta = " + std::to_string(convex_eta) +
            ": must be in (0, 1e6]");
    }
    if (!std::isfinite(concave_eta) || concave_eta <= 0.0 ||
        concave_eta > kMaxEta)
    {
        throw InvalidOptions(
            "KatzTalOptions::concave_eta = " + std::to_string(concave_eta) +
            ": must be in (0, 1e6]");
    }
    if (!std::isfinite(epsilon) || epsilon < 0.0 || epsilon >= 0.5)
    {
        throw InvalidOptions("KatzTalOptions::epsilon = " +
                             std::to_string(epsilon) + ": must be in [0, 0.5)");
    }
    if (fuzzy_rule != FuzzyRule::RelativeToRunnerUp &&
        fuzzy_rule != FuzzyRule::Absolute)
    {
        throw InvalidOptions(
            "KatzTalOptions::fuzzy_rule = " +
            std::to_string(static_cast<int>(fuzzy_rule)) +
            ": must be FuzzyRule::RelativeToRunnerUp or FuzzyRule::Absolute");
    }
    check_count("max_patches", max_patches, 2, kMaxKatzTalPatches);
    if (patch_count != 0)
    {
        check_count("patch_count", patch_count, 1, kMaxKatzTalPatches);
    }
    check_count("max_iterations", max_iterations, 0, kMaxIterations);
    check_range("weight_exponent", weight_exponent, 1.0, kMaxWeightExponent,
                "[1, 8]");
    check_count("sample_count", sample_count, 1, kMaxSamples);
    check_count("levels", levels, 1, kMaxLevels);
    check_range("min_distance_ratio", min_distance_ratio, 0.0, 1.0, "[0, 1]");
    check_range("min_angle_range_rad", min_angle_range_rad, 0.0,
                std::numbers::pi, "[0, pi]");
    check_count("max_threads", max_threads, 0, kMaxThreads);
}

KatzTalSegmentation segment_katz_tal(const mesh::TriangleMesh& mesh,
                                     const mesh::Topology& topology,
                                     const mesh::DualGraph& dual,
                                     const KatzTalOptions& options)
{
    options.validate();
    const std::size_t n = dual.node_count();
    if (mesh.face_count() != n || topology.face_count() != n)
    {
        throw InputError("segment_katz_tal: the mesh has " +
                         std::to_string(mesh.face_count()) +
                         " faces, the topology " +
                         std::to_string(topology.face_count()) +
                         " and the dual graph " + std::to_string(n));
    }
    if (options.max_threads > 0)
    {
        tbb::task_arena arena(static_cast<int>(options.max_threads));
        return arena.execute(
            [&] { return run(mesh, topology, dual, options); });
    }
    return run(mesh, topology, dual, options);
}

KatzTalSegmentation segment_katz_tal(const mesh::TriangleMesh& mesh,
                                     const KatzTalOptions& options)
{
    options.validate();
    const mesh::Topology topology = mesh::build_topology(mesh);
    const mesh::DualGraph dual = mesh::build_dual_graph(mesh, topology);
    return segment_katz_tal(mesh, topology, dual, options);
}

}  // namespace salient::decompose
