// SPDX-License-Identifier: GPL-3.0-or-later
// Similarity on the normalised sphere (§3.2.4, eqs. 3.2-3.4): the seed's
// correspondence tables (Hebert et al.) made into permutations on the
// irregular geodesic icosahedron and searched in exact stages (partial
// sums over the heaviest facets, rotations dropped by an admissible
// bound), the accurate search (part-alignment hypotheses, exact re-spread,
// Nelder-Mead refinement on the rotation vector), and the
// rotation-invariant signatures with their admissible upper bounds.
#include "salient/retrieval/similarity.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <string>
#include <tuple>

#include <Eigen/Geometry>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "salient/core/assert.h"
#include "salient/core/error.h"
#include "salient/retrieval/detail/table_checks.h"

namespace salient::retrieval {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
// Relative and absolute slack on every upper bound, against the rounding of
// sums taken in different orders.
constexpr double kBoundSlack = 1e-9;
// Radii tabulated for SignatureBuilder::cap_count_bound(), beyond 0.
constexpr std::size_t kCapRadii = 256;

std::string num(double x)
{
    return std::to_string(x);
}

double great_circle(const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Orthonormal frame (columns): x, the unit tangent at x towards y, their
// cross product. False if y is (anti)parallel to x.
bool tangent_frame(const Eigen::Vector3d& x, const Eigen::Vector3d& y,
                   Eigen::Matrix3d& frame)
{
    Eigen::Vector3d t = y - y.dot(x) * x;
    const double len = t.norm();
    if (len < 1e-9)
    {
        return false;
    }
    t /= len;
    frame.col(0) = x;
    frame.col(1) = t;
    frame.col(2) = x.cross(t);
    return true;
}

// A frame at x whose tangent is a fixed perpendicular turned by `spin`.
Eigen::Matrix3d spin_frame(const Eigen::Vector3d& x, double spin)
{
    const Eigen::Vector3d helper = std::abs(x.x()) < 0.9
                                       ? Eigen::Vector3d::UnitX()
                                       : Eigen::Vector3d::UnitY();
    Eigen::Vector3d t0 = (helper - helper.dot(x) * x).normalized();
    const Eigen::Vector3d t1 = x.cross(t0);
    const Eigen::Vector3d t = std::cos(spin) * t0 + std::sin(spin) * t1;
    Eigen::Matrix3d frame;
    frame.col(0) = x;
    frame.col(1) = t;
    frame.col(2) = x.cross(t);
    return frame;
}

// Rotation angle between two orthogonal matrices of equal determinant.
double rotation_angle(const Eigen::Matrix3d& r, const Eigen::Matrix3d& s)
{
    const double c = ((r * s.transpose()).trace() - 1.0) / 2.0;
    return std::acos(std::clamp(c, -1.0, 1.0));
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w)
{
    const double angle = w.norm();
    if (angle == 0.0)
    {
        return Eigen::Matrix3d::Identity();
    }
    return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

void check_descriptor(const Descriptor& d, const char* who, const char* name,
                      Spread mode, std::size_t facets)
{
    if (d.mode != mode)
    {
        throw InputError(
            std::string(who) + ": descriptor " + name + " has the " +
            (d.mode == Spread::Graph ? "graph" : "exact") +
            " spread; this search needs the " +
            (mode == Spread::Graph ? "graph" : "exact") + " spread");
    }
    if (d.values.size() != facets)
    {
        throw InputError(std::string(who) + ": descriptor " + name + " has " +
                         std::to_string(d.values.size()) +
                         " facet values, expected " + std::to_string(facets));
    }
    if (d.positions.size() != d.weights.size() ||
        d.positions.size() != d.facets.size())
    {
        throw InputError(std::string(who) + ": descriptor " + name +
                         " has inconsistent part arrays");
    }
}

void check_pair(const Descriptor& a, const Descriptor& b, const char* who,
                Spread mode, std::size_t facets)
{
    check_descriptor(a, who, "A", mode, facets);
    check_descriptor(b, who, "B", mode, facets);
    if (!(a.spread == b.spread))
    {
        throw InputError(std::string(who) +
                         ": descriptors A and B were built with different "
                         "SpreadOptions (frequency " +
                         std::to_string(a.spread.frequency) + " vs " +
                         std::to_string(b.spread.frequency) + ", radius " +
                         num(a.spread.radius_rad) + " vs " +
                         num(b.spread.radius_rad) + ")");
    }
    if (a.channel != b.channel)
    {
        throw InputError(std::string(who) + ": descriptor A is of channel " +
                         std::string(to_string(a.channel)) + ", B of " +
                         std::string(to_string(b.channel)));
    }
}

// ---------------------------------------------------------------------------
// Correspondence tables
// ---------------------------------------------------------------------------

// Scratch space of one table build.
struct TableScratch
{
    std::vector<Eigen::Vector3d> q;       // R^T c_t
    std::vector<std::uint32_t> located;   // facet containing q_t
    std::vector<double> distance;         // |q_t - c_located|^2
    std::vector<std::uint32_t> owner;     // B facet -> A facet
    std::vector<std::uint32_t> assigned;  // A facet -> B facet
    std::vector<std::uint32_t> pending;
    std::vector<std::uint32_t> stamp;   // BFS visits, by B facet
    std::vector<std::uint32_t> parent;  // BFS tree, by B facet
    std::vector<std::uint32_t> via;     // A facet that would take it
    std::vector<std::uint32_t> queue;
    std::uint32_t generation = 0;

    explicit TableScratch(std::size_t n)
        : q(n),
          located(n),
          distance(n),
          owner(n),
          assigned(n),
          stamp(n, 0),
          parent(n),
          via(n)
    {}
};

struct TableStats
{
    double max_error_rad = 0.0;
    std::size_t reassigned = 0;
};

// The facets an A facet may take: the one its rotated centre falls in and
// those sharing a vertex with it (at most 13).
struct TableCandidates
{
    std::array<std::uint32_t, 16> facets{};
    std::size_t count = 0;

    [[nodiscard]] const std::uint32_t* begin() const { return facets.data(); }
    [[nodiscard]] const std::uint32_t* end() const
    {
        return facets.data() + count;
    }
};

TableCandidates table_candidates(const Icosphere& sphere, const TableScratch& s,
                                 std::uint32_t t)
{
    TableCandidates c;
    const std::uint32_t home = s.located[t];
    c.facets[c.count++] = home;
    for (const std::uint32_t u : sphere.vertex_neighbors(home))
    {
        if (c.count < c.facets.size())
        {
            c.facets[c.count++] = u;
        }
    }
    return c;
}

// Gives the unassigned A facet t a B facet by the shortest augmenting
// chain: t takes a candidate, whose owner moves on to one of its own
// candidates, and so on until a chain ends on a free facet (breadth first,
// stopping at the first free facet seen). Every facet so keeps a facet next
// to where its centre lands; chains are long where the rotation maps a
// dense part of the tessellation onto a sparse one (about 50 facets
// visited per chain at n = 8). False if no chain exists.
bool augment(const Icosphere& sphere, TableScratch& s, std::uint32_t t)
{
    ++s.generation;
    s.queue.clear();
    std::uint32_t end = kNone;
    // pushes the unvisited candidates of x; stops at the first free one
    const auto visit = [&](std::uint32_t from, std::uint32_t x) {
        for (const std::uint32_t u : table_candidates(sphere, s, x))
        {
            if (s.stamp[u] == s.generation)
            {
                continue;
            }
            s.stamp[u] = s.generation;
            s.parent[u] = from;
            s.via[u] = x;
            if (s.owner[u] == kNone)
            {
                end = u;
                return;
            }
            s.queue.push_back(u);
        }
    };
    visit(kNone, t);
    for (std::size_t head = 0; end == kNone && head < s.queue.size(); ++head)
    {
        visit(s.queue[head], s.owner[s.queue[head]]);
    }
    if (end == kNone)
    {
        return false;
    }
    // shift every owner along the chain by one
    for (std::uint32_t cur = end; cur != kNone; cur = s.parent[cur])
    {
        const std::uint32_t x = s.via[cur];
        s.owner[cur] = x;
        s.assigned[x] = cur;
    }
    return true;
}

// Steps 2-3 of CorrespondenceTables for one rotation.
TableStats build_table(const Icosphere& sphere, const Eigen::Matrix3d& rotation,
                       TableScratch& s, std::span<std::uint16_t> row)
{
    const std::size_t n = sphere.facet_count();
    const std::span<const Eigen::Vector3d> c = sphere.centres();
    const Eigen::Matrix3d inverse = rotation.transpose();
    std::fill(s.owner.begin(), s.owner.end(), kNone);
    std::fill(s.assigned.begin(), s.assigned.end(), kNone);
    // nearest facet; of several claimants the nearest keeps it
    for (std::uint32_t t = 0; t < n; ++t)
    {
        s.q[t] = inverse * c[t];
        s.located[t] = sphere.locate(s.q[t]);
        s.distance[t] = (s.q[t] - c[s.located[t]]).squaredNorm();
        std::uint32_t& o = s.owner[s.located[t]];
        if (o == kNone || s.distance[t] < s.distance[o])
        {
            o = t;
        }
    }
    s.pending.clear();
    for (std::uint32_t t = 0; t < n; ++t)
    {
        if (s.owner[s.located[t]] == t)
        {
            s.assigned[t] = s.located[t];
        }
        else
        {
            s.pending.push_back(t);
        }
    }
    TableStats stats;
    stats.reassigned = s.pending.size();
    for (const std::uint32_t t : s.pending)
    {
        if (!augment(sphere, s, t))
        {
            // not expected: the nearest free facet, wherever it is
            std::uint32_t best = kNone;
            double best_d = std::numeric_limits<double>::infinity();
            for (std::uint32_t u = 0; u < n; ++u)
            {
                const double d = (s.q[t] - c[u]).squaredNorm();
                if (s.owner[u] == kNone && d < best_d)
                {
                    best = u;
                    best_d = d;
                }
            }
            SALIENT_ASSERT(best != kNone, "as many free facets as pending");
            s.owner[best] = t;
            s.assigned[t] = best;
        }
    }
    for (std::uint32_t t = 0; t < n; ++t)
    {
        row[t] = static_cast<std::uint16_t>(s.assigned[t]);
        stats.max_error_rad = std::max(stats.max_error_rad,
                                       great_circle(s.q[t], c[s.assigned[t]]));
    }
    return stats;
}

// ---------------------------------------------------------------------------
// Accurate search
// ---------------------------------------------------------------------------

// Indices of the parts with V > 0, heaviest first (ties by index), at most
// `limit`.
std::vector<std::uint32_t> anchor_parts(const Descriptor& d, std::size_t limit)
{
    std::vector<std::uint32_t> idx;
    for (std::uint32_t i = 0; i < d.weights.size(); ++i)
    {
        if (d.weights[i] > 0.0)
        {
            idx.push_back(i);
        }
    }
    std::stable_sort(idx.begin(), idx.end(),
                     [&](std::uint32_t x, std::uint32_t y) {
                         return d.weights[x] > d.weights[y];
                     });
    if (idx.size() > limit)
    {
        idx.resize(limit);
    }
    return idx;
}

// Eq. (3.2) with R Phi_B spread exactly from B's transformed positions.
double exact_dist_in(const DescriptorBuilder& builder, const Descriptor& a,
                     const Descriptor& b, const Eigen::Matrix3d& transform,
                     SpreadBuffer& buffer)
{
    builder.spread_exact(b.positions, b.weights, transform, buffer);
    const std::span<const double> w = builder.facet_weights();
    double sum = 0.0;
    for (const std::uint32_t t : buffer.touched())
    {
        // compared as stored: Phi_A holds floats, so Dist(A, A, I) is
        // exactly the mass of A
        sum += w[t] * static_cast<double>(std::min(
                          a.values[t], static_cast<float>(buffer.value(t))));
    }
    buffer.clear();
    return sum;
}

// Nelder-Mead on the rotation vector w of R = exp([w]x) R0, maximising
// `score`. Returns the best value and writes the best rotation.
template <class Score>
double nelder_mead(const Eigen::Matrix3d& r0, double start_value, double step,
                   int budget, const Score& score, Eigen::Matrix3d& best_r,
                   std::size_t& evaluations)
{
    std::array<Eigen::Vector3d, 4> x{};
    std::array<double, 4> f{};  // minimised: -score
    x[0].setZero();
    f[0] = -start_value;
    int used = 0;
    const auto eval = [&](const Eigen::Vector3d& w) {
        ++used;
        ++evaluations;
        return -score(exp_so3(w) * r0);
    };
    for (std::size_t i = 0; i < 3; ++i)
    {
        x[i + 1] = Eigen::Vector3d::Zero();
        x[i + 1][static_cast<Eigen::Index>(i)] = step;
        f[i + 1] = eval(x[i + 1]);
    }
    std::array<std::size_t, 4> order{0, 1, 2, 3};
    // `used` grows inside eval()
    for (;;)
    {
        if (used >= budget)
        {
            break;
        }
        std::stable_sort(
            order.begin(), order.end(),
            [&](std::size_t p, std::size_t q) { return f[p] < f[q]; });
        const std::size_t lo = order[0];
        const std::size_t hi = order[3];
        const std::size_t second = order[2];
        double size = 0.0;
        for (std::size_t i = 1; i < 4; ++i)
        {
            size = std::max(size, (x[order[i]] - x[lo]).norm());
        }
        if (size < 1e-5 || f[hi] - f[lo] <= 1e-12 * (1.0 + std::abs(f[lo])))
        {
            break;
        }
        Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
        for (std::size_t i = 0; i < 3; ++i)
        {
            centroid += x[order[i]];
        }
        centroid /= 3.0;
        // reflect, expand, contract or shrink (the standard coefficients)
        const Eigen::Vector3d xr = centroid + (centroid - x[hi]);
        const double fr = eval(xr);
        if (fr < f[lo])
        {
            const Eigen::Vector3d xe = centroid + 2.0 * (centroid - x[hi]);
            const double fe = used < budget ? eval(xe) : fr;
            x[hi] = fe < fr ? xe : xr;
            f[hi] = std::min(fe, fr);
            continue;
        }
        if (fr < f[second])
        {
            x[hi] = xr;
            f[hi] = fr;
            continue;
        }
        const bool outside = fr < f[hi];
        const Eigen::Vector3d xc =
            outside ? Eigen::Vector3d(centroid + 0.5 * (xr - centroid))
                    : Eigen::Vector3d(centroid + 0.5 * (x[hi] - centroid));
        const double fc = eval(xc);
        if (fc < (outside ? fr : f[hi]))
        {
            x[hi] = xc;
            f[hi] = fc;
            continue;
        }
        for (std::size_t i = 1; i < 4 && used < budget; ++i)
        {
            const std::size_t k = order[i];
            x[k] = x[lo] + 0.5 * (x[k] - x[lo]);
            f[k] = eval(x[k]);
        }
    }
    std::size_t best = 0;
    for (std::size_t i = 1; i < 4; ++i)
    {
        if (f[i] < f[best])
        {
            best = i;
        }
    }
    best_r = exp_so3(x[best]) * r0;
    return -f[best];
}

}  // namespace

double SimilarityResult::normalized() const
{
    const double m = std::max(mass_a, mass_b_rotated);
    return m > 0.0 ? score / m : 0.0;
}

// ---------------------------------------------------------------------------
// CorrespondenceTables
// ---------------------------------------------------------------------------

CorrespondenceTables::CorrespondenceTables(const Icosphere& sphere, int spins)
    : frequency_(sphere.frequency()),
      spins_(spins),
      facet_count_(sphere.facet_count())
{
    const std::size_t n = facet_count_;
    if (spins < 1 || spins > 64)
    {
        throw InvalidOptions("CorrespondenceTables: spins = " +
                             std::to_string(spins) + ", must be in [1, 64]");
    }
    if (n > 65536)
    {
        throw InvalidOptions("CorrespondenceTables: " + std::to_string(n) +
                             " facets do not fit 16-bit table entries");
    }
    const auto per_facet = static_cast<std::size_t>(spins);
    const std::size_t count = per_facet * n;
    const std::size_t bytes = count * n * sizeof(std::uint16_t);
    if (bytes > kMaxTableBytes)
    {
        throw InvalidOptions(
            "CorrespondenceTables: frequency " + std::to_string(frequency_) +
            " with " + std::to_string(spins) + " spins needs " +
            std::to_string(bytes) + " bytes of tables, above " +
            std::to_string(kMaxTableBytes));
    }
    const std::span<const Eigen::Vector3d> c = sphere.centres();

    // step 1: R_(j,o) takes (c_j, towards neighbour o) onto (c_i0, towards
    // neighbour 0); other spin counts turn the first direction evenly
    const std::uint32_t i0 = reference_facet();
    Eigen::Matrix3d frame_i0;
    const bool ok = tangent_frame(c[i0], c[sphere.neighbors(i0)[0]], frame_i0);
    SALIENT_ASSERT(ok, "neighbouring facet centres differ");
    rotations_.resize(count);
    for (std::uint32_t j = 0; j < n; ++j)
    {
        const auto nbr = sphere.neighbors(j);
        for (std::size_t o = 0; o < per_facet; ++o)
        {
            Eigen::Matrix3d frame_j;
            const std::uint32_t toward =
                spins == kSeedTableSpins ? nbr[o] : nbr[0];
            const bool ok_j = tangent_frame(c[j], c[toward], frame_j);
            SALIENT_ASSERT(ok_j, "neighbouring facet centres differ");
            if (spins != kSeedTableSpins)
            {
                const double turn = 2.0 * std::numbers::pi *
                                    static_cast<double>(o) /
                                    static_cast<double>(spins);
                frame_j =
                    Eigen::AngleAxisd(turn, c[j]).toRotationMatrix() * frame_j;
            }
            rotations_[per_facet * j + o] = frame_i0 * frame_j.transpose();
        }
    }
    rotations_[0] = Eigen::Matrix3d::Identity();

    // steps 2-3, one table per task
    tables_.resize(count * n);
    std::vector<TableStats> stats(count);
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, count, 16),
        [&](const tbb::blocked_range<std::size_t>& range) {
            TableScratch scratch(n);
            for (std::size_t r = range.begin(); r != range.end(); ++r)
            {
                stats[r] = build_table(
                    sphere, rotations_[r], scratch,
                    std::span<std::uint16_t>(tables_).subspan(r * n, n));
            }
        });
    std::size_t reassigned = 0;
    for (const TableStats& s : stats)
    {
        max_error_rad_ = std::max(max_error_rad_, s.max_error_rad);
        reassigned += s.reassigned;
    }
    reassigned_fraction_ =
        static_cast<double>(reassigned) / static_cast<double>(count * n);

    // the same entries facet-major, for the staged search
    columns_.resize(count * n);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t t) {
        for (std::size_t r = 0; r < count; ++r)
        {
            columns_[t * count + r] = tables_[r * n + t];
        }
    });

    // and their inverses facet-major: entry r of inverse column s is the
    // facet t with table(r)[t] = s
    inverse_columns_.resize(count * n);
    tbb::parallel_for(std::size_t{0}, count, [&](std::size_t r) {
        for (std::size_t t = 0; t < n; ++t)
        {
            inverse_columns_[tables_[r * n + t] * count + r] =
                static_cast<std::uint16_t>(t);
        }
    });

    // the reflection z -> -z maps the tessellation onto itself
    mirror_.resize(n);
    const Eigen::Matrix3d m = mirror_matrix();
    for (std::uint32_t t = 0; t < n; ++t)
    {
        mirror_[t] = static_cast<std::uint16_t>(sphere.locate(m * c[t]));
    }
}

Eigen::Matrix3d CorrespondenceTables::mirror_matrix()
{
    return Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
}

std::size_t CorrespondenceTables::memory_bytes() const
{
    return (tables_.capacity() + columns_.capacity() +
            inverse_columns_.capacity() + mirror_.capacity()) *
               sizeof(std::uint16_t) +
           rotations_.capacity() * sizeof(Eigen::Matrix3d);
}

void TableSearchOptions::validate() const
{
    if (mirroring != Mirroring::Exclude && mirroring != Mirroring::Include)
    {
        throw InvalidOptions("TableSearchOptions::mirroring = " +
                             std::to_string(static_cast<int>(mirroring)) +
                             " is not a Mirroring value");
    }
    if (!std::isfinite(score_floor))
    {
        throw InvalidOptions("TableSearchOptions::score_floor = " +
                             num(score_floor) + " is not finite");
    }
}

void detail::check_tables(const CorrespondenceTables& tables,
                          const Descriptor& a, const Descriptor& b,
                          const char* who)
{
    check_pair(a, b, who, Spread::Graph, tables.facet_count());
    if (a.spread.frequency != tables.frequency())
    {
        throw InputError(std::string(who) + ": descriptors of frequency " +
                         std::to_string(a.spread.frequency) +
                         ", tables of frequency " +
                         std::to_string(tables.frequency()));
    }
}

namespace {

using detail::check_tables;

// Relative slack of the pruning bounds of table_similarity(): a sum of m
// terms in any order is within m eps of the exact sum (m <= 65 536 facets,
// eps = 2^-53: below 1e-11), so a bound times (1 + kPruneSlack) is never
// below the score as eq. (3.4) sums it in facet order.
constexpr double kPruneSlack = 1e-9;
// The staged partial sums are kept in single precision (the loops over the
// rotations then vectorise: about ten times faster than in double, measured
// on 7680 rotations). A float sum of K non-negative terms, each exact in
// float, is within gamma_K = K u / (1 - K u) of the exact sum (u = 2^-24),
// so partial (1 + 2 K u) bounds it from above for K u <= 1/2 (K <= 65 536
// facets here). Only the pruning reads these sums; every score is summed
// again in double (full_dist).
double float_sum_bound(float partial, std::size_t terms)
{
    return static_cast<double>(partial) *
           (1.0 + 2.0 * static_cast<double>(terms) * 0x1p-24);
}
// The first stage of the table search sums this many of A's heaviest
// facets for every rotation; each further stage doubles the count.
constexpr std::size_t kFirstStageFacets = 8;
// partial[r] += min(av, src[col[r]]) for every rotation r < count, or for
// the rotations r = rot[i] still in the running. The restrict qualifiers
// tell the compiler that the sums do not alias the values they gather, so
// the loop over every rotation vectorises.
void add_column(const std::uint16_t* __restrict col,
                const float* __restrict src, float av,
                float* __restrict partial, std::size_t count)
{
    for (std::size_t i = 0; i < count; ++i)
    {
        partial[i] += std::min(av, src[col[i]]);
    }
}

void add_column(const std::uint16_t* __restrict col,
                const std::uint32_t* __restrict rot,
                const float* __restrict src, float av,
                float* __restrict partial, std::size_t count)
{
    for (std::size_t i = 0; i < count; ++i)
    {
        const std::uint32_t r = rot[i];
        partial[r] += std::min(av, src[col[r]]);
    }
}

// Rotations evaluated in full after each stage (the best partial sums), to
// raise the pruning threshold early.
constexpr std::size_t kProbesPerStage = 4;
// While at least 1/kDenseShare of the rotations are in the running, a stage
// adds to every rotation's sum (dropped ones too, harmlessly): the loop in
// table order vectorises, and beats the gather through the list of the
// live ones.
constexpr std::size_t kDenseShare = 4;

// The rotations of one pass (plain or mirrored B) still in the running,
// and the partial sums over A's heaviest facets of every rotation (indexed
// by rotation; those of dropped rotations are stale).
struct TablePass
{
    // the facets summed over, heaviest first, and the other shape's values
    // they meet: A's facets and Phi_B (or Phi_B after the reflection), or
    // B's facets (after the reflection) and Phi_A
    const std::uint16_t* facets = nullptr;
    const float* src = nullptr;
    std::vector<std::uint32_t> rotations;
    std::vector<float> partial;
};

// Per-thread scratch of table_similarity(), grown to the largest size seen.
struct TableSearchScratch
{
    std::vector<std::uint16_t> support;  // facets with Phi_A > 0, ascending
    std::vector<float> a_values;         // Phi_A on `support`
    std::vector<std::uint16_t> heavy;    // lighter shape's, decreasing
    std::vector<std::uint16_t> heavy_mirrored;  // M of `heavy` (B side)
    std::vector<float> heavy_values;            // its values on `heavy`
    std::vector<double> remaining;              // sum of heavy_values[k..]
    std::vector<float> mirrored_b;
    std::array<TablePass, 2> passes{};
};

TableSearchScratch& table_scratch()
{
    thread_local TableSearchScratch scratch;
    return scratch;
}

}  // namespace

SimilarityResult table_similarity(const CorrespondenceTables& tables,
                                  const Descriptor& a, const Descriptor& b,
                                  const TableSearchOptions& options)
{
    options.validate();
    check_tables(tables, a, b, "table_similarity");
    SimilarityResult result;
    result.mass_a = a.mass;
    result.mass_b = b.mass;
    result.mass_b_rotated = b.mass;
    const std::size_t n = tables.facet_count();
    const std::size_t rotation_count = tables.rotation_count();
    TableSearchScratch& s = table_scratch();

    // eq. (3.4) only needs the facets where Phi_A > 0
    s.support.clear();
    s.a_values.clear();
    for (std::uint32_t t = 0; t < n; ++t)
    {
        if (a.values[t] > 0.0F)
        {
            s.support.push_back(static_cast<std::uint16_t>(t));
            s.a_values.push_back(a.values[t]);
        }
    }
    if (s.support.empty() || b.mass <= 0.0)
    {
        return result;
    }
    const std::size_t m = s.support.size();
    const int pass_count = options.mirroring == Mirroring::Include ? 2 : 1;
    if (pass_count == 2)
    {
        s.mirrored_b.resize(n);
        const std::span<const std::uint16_t> mir = tables.mirror();
        for (std::size_t f = 0; f < n; ++f)
        {
            s.mirrored_b[f] = b.values[mir[f]];
        }
    }

    // Dist of eq. (3.4) summed exactly as the plain search sums it (support
    // in facet order), so the score does not depend on the pruning
    const auto full_dist = [&](int pass, std::uint32_t r) {
        const float* src = pass == 0 ? b.values.data() : s.mirrored_b.data();
        const std::uint16_t* row = tables.table(r).data();
        double sum = 0.0;
        for (std::size_t k = 0; k < m; ++k)
        {
            sum += static_cast<double>(
                std::min(s.a_values[k], src[row[s.support[k]]]));
        }
        return sum;
    };
    // The best so far, by (score desc, pass asc, table asc): the plain
    // search's first-in-table-order tie rule. The key 2 rotation_count
    // stands for the floor (no rotation found yet).
    const std::size_t none = rotation_count * 2;
    double best = options.score_floor;
    std::size_t best_key = none;
    const auto consider = [&](int pass, std::uint32_t r, double score) {
        const std::size_t key =
            static_cast<std::size_t>(pass) * rotation_count + r;
        if (score > best || (score == best && key < best_key))
        {
            best = score;
            best_key = key;
        }
    };

    // The lighter shape's facets by decreasing value, and the mass left
    // after each prefix: partial + remaining[k] bounds Dist from above
    // (min(a, b) <= a and <= b). The lighter side has the least slack above
    // any threshold (Dist <= min(mass_a, mass_b)), so its bound drops
    // rotations soonest. Summed over B's facets s, eq. (3.4) reads
    // sum_s min(Phi_A(P^-1 s), Phi_B(s)) (the tables are permutations), and
    // for the mirror image, s runs over M s with the same values.
    const bool is_b_side = b.mass < a.mass;
    const Descriptor& light = is_b_side ? b : a;
    s.heavy.clear();
    for (std::uint32_t f = 0; f < n; ++f)
    {
        if (light.values[f] > 0.0F)
        {
            s.heavy.push_back(static_cast<std::uint16_t>(f));
        }
    }
    std::stable_sort(s.heavy.begin(), s.heavy.end(),
                     [&](std::uint16_t x, std::uint16_t y) {
                         return light.values[x] > light.values[y];
                     });
    const std::size_t side_m = s.heavy.size();
    s.heavy_values.resize(side_m);
    s.remaining.resize(side_m + 1);
    s.remaining[side_m] = 0.0;
    for (std::size_t k = side_m; k-- > 0;)
    {
        s.heavy_values[k] = light.values[s.heavy[k]];
        s.remaining[k] =
            s.remaining[k + 1] + static_cast<double>(s.heavy_values[k]);
    }
    s.heavy_mirrored.resize(side_m);
    if (is_b_side && pass_count == 2)
    {
        const std::span<const std::uint16_t> mir = tables.mirror();
        for (std::size_t k = 0; k < side_m; ++k)
        {
            s.heavy_mirrored[k] = mir[s.heavy[k]];
        }
    }
    for (int pass = 0; pass < pass_count; ++pass)
    {
        TablePass& p = s.passes[static_cast<std::size_t>(pass)];
        if (is_b_side)
        {
            p.src = a.values.data();
            p.facets = pass == 0 ? s.heavy.data() : s.heavy_mirrored.data();
        }
        else
        {
            p.src = pass == 0 ? b.values.data() : s.mirrored_b.data();
            p.facets = s.heavy.data();
        }
        p.rotations.resize(rotation_count);
        std::iota(p.rotations.begin(), p.rotations.end(), std::uint32_t{0});
        p.partial.assign(rotation_count, 0.0F);
    }
    result.evaluations = rotation_count * static_cast<std::size_t>(pass_count);

    // Stages: every rotation still in the running adds the next facets of
    // `heavy` (the column of each facet lists its image under every table,
    // so the loop reads memory in order); the best partial sums are then
    // evaluated in full to raise the threshold, and every rotation whose
    // bound falls below it is dropped. Exact: a dropped rotation scores
    // below the best found, and the survivors are evaluated in full.
    std::size_t done = 0;
    std::size_t stage_end = std::min(side_m, kFirstStageFacets);
    std::array<std::pair<float, std::size_t>, kProbesPerStage> probes{};
    while (true)
    {
        for (int pass = 0; pass < pass_count; ++pass)
        {
            TablePass& p = s.passes[static_cast<std::size_t>(pass)];
            const std::size_t alive = p.rotations.size();

            const float* src = p.src;
            float* partial = p.partial.data();
            for (std::size_t k = done; k < stage_end; ++k)
            {
                const std::uint16_t* col =
                    is_b_side ? tables.inverse_column(p.facets[k]).data()
                              : tables.column(p.facets[k]).data();
                const float av = s.heavy_values[k];
                if (alive * kDenseShare >= rotation_count)
                {
                    add_column(col, src, av, partial, rotation_count);
                    continue;
                }
                add_column(col, p.rotations.data(), src, av, partial, alive);
            }
        }
        done = stage_end;
        if (done == side_m)
        {
            break;
        }
        // probe the best partial sums
        // (the k best by one scan: the lowest of the probes kept, and a
        // candidate only looked at when it beats it)
        std::size_t probe_count = 0;
        std::size_t low = 0;
        float low_value = -1.0F;
        for (int pass = 0; pass < pass_count; ++pass)
        {
            const TablePass& p = s.passes[static_cast<std::size_t>(pass)];
            for (const std::uint32_t r : p.rotations)
            {
                const float v = p.partial[r];
                if (probe_count == kProbesPerStage && v <= low_value)
                {
                    continue;
                }
                const std::pair<float, std::size_t> c{
                    v, static_cast<std::size_t>(pass) * rotation_count + r};
                if (probe_count < kProbesPerStage)
                {
                    probes[probe_count++] = c;
                }
                else
                {
                    probes[low] = c;
                }
                if (probe_count == kProbesPerStage)
                {
                    low = 0;
                    for (std::size_t i = 1; i < kProbesPerStage; ++i)
                    {
                        if (probes[i].first < probes[low].first)
                        {
                            low = i;
                        }
                    }
                    low_value = probes[low].first;
                }
            }
        }
        for (std::size_t i = 0; i < probe_count; ++i)
        {
            const int pass = probes[i].second >= rotation_count ? 1 : 0;
            const auto r = static_cast<std::uint32_t>(
                probes[i].second -
                static_cast<std::size_t>(pass) * rotation_count);
            consider(pass, r, full_dist(pass, r));
        }
        // drop what cannot reach the best
        const double rest = s.remaining[done];
        for (int pass = 0; pass < pass_count; ++pass)
        {
            TablePass& p = s.passes[static_cast<std::size_t>(pass)];
            // compacted without branches (the outcome is hard to predict)
            std::size_t kept = 0;
            for (const std::uint32_t r : p.rotations)
            {
                p.rotations[kept] = r;
                kept += static_cast<std::size_t>(
                    (float_sum_bound(p.partial[r], done) + rest) *
                        (1.0 + kPruneSlack) >=
                    best);
            }
            result.pruned_evaluations += p.rotations.size() - kept;
            p.rotations.resize(kept);
        }
        if (s.passes[0].rotations.empty() &&
            (pass_count == 1 || s.passes[1].rotations.empty()))
        {
            break;
        }
        stage_end = std::min(
            side_m, stage_end + std::max(kFirstStageFacets, stage_end / 2));
    }
    // the survivors' sums are complete (in another order): the ones that
    // may reach the best are summed again in facet order
    for (int pass = 0; pass < pass_count; ++pass)
    {
        const TablePass& p = s.passes[static_cast<std::size_t>(pass)];
        for (const std::uint32_t r : p.rotations)
        {
            if (float_sum_bound(p.partial[r], done) * (1.0 + kPruneSlack) >=
                best)
            {
                consider(pass, r, full_dist(pass, r));
            }
        }
    }
    if (best_key == none)
    {
        // nothing reaches the floor
        result.is_below_floor = true;
        return result;
    }
    const bool best_mirrored = best_key >= rotation_count;
    const std::size_t best_r = best_key - (best_mirrored ? rotation_count : 0);
    result.score = best;
    result.is_mirrored = best_mirrored;
    result.rotation = tables.rotation(best_r);
    if (best_mirrored)
    {
        result.rotation =
            result.rotation * CorrespondenceTables::mirror_matrix();
    }
    return result;
}

double table_dist(const CorrespondenceTables& tables, const Descriptor& a,
                  const Descriptor& b, std::size_t r, bool is_mirrored)
{
    check_tables(tables, a, b, "table_dist");
    if (r >= tables.rotation_count())
    {
        throw InputError("table_dist: table " + std::to_string(r) +
                         " out of range [0, " +
                         std::to_string(tables.rotation_count()) + ")");
    }
    const std::span<const std::uint16_t> row = tables.table(r);
    const std::span<const std::uint16_t> m = tables.mirror();
    double sum = 0.0;
    for (std::size_t t = 0; t < tables.facet_count(); ++t)
    {
        if (a.values[t] > 0.0F)
        {
            const std::uint16_t s = is_mirrored ? m[row[t]] : row[t];
            sum += static_cast<double>(std::min(a.values[t], b.values[s]));
        }
    }
    return sum;
}

// ---------------------------------------------------------------------------
// Accurate search
// ---------------------------------------------------------------------------

void AccurateSearchOptions::validate() const
{
    if (mirroring != Mirroring::Exclude && mirroring != Mirroring::Include)
    {
        throw InvalidOptions("AccurateSearchOptions::mirroring = " +
                             std::to_string(static_cast<int>(mirroring)) +
                             " is not a Mirroring value");
    }
    if (spin_samples < 0 || spin_samples > 360)
    {
        throw InvalidOptions("AccurateSearchOptions::spin_samples = " +
                             std::to_string(spin_samples) +
                             ", must be in [0, 360]");
    }
    if (std::isnan(pair_angle_tolerance_rad) ||
        pair_angle_tolerance_rad > std::numbers::pi)
    {
        throw InvalidOptions(
            "AccurateSearchOptions::pair_angle_tolerance_rad = " +
            num(pair_angle_tolerance_rad) +
            ", must be <= pi (negative: the spread radius)");
    }
    if (anchor_parts < 1 || anchor_parts > 1000)
    {
        throw InvalidOptions("AccurateSearchOptions::anchor_parts = " +
                             std::to_string(anchor_parts) +
                             ", must be in [1, 1000]");
    }
    if (refine_count > 64)
    {
        throw InvalidOptions("AccurateSearchOptions::refine_count = " +
                             std::to_string(refine_count) +
                             ", must be in [0, 64]");
    }
    if (refine_evaluations < 0 || refine_evaluations > 100000)
    {
        throw InvalidOptions("AccurateSearchOptions::refine_evaluations = " +
                             std::to_string(refine_evaluations) +
                             ", must be in [0, 100000]");
    }
    if (std::isnan(refine_step_rad) || refine_step_rad <= 0.0 ||
        refine_step_rad > 1.0)
    {
        throw InvalidOptions("AccurateSearchOptions::refine_step_rad = " +
                             num(refine_step_rad) + ", must be in (0, 1]");
    }
}

namespace {

void check_builder(const DescriptorBuilder& builder, const Descriptor& a,
                   const Descriptor& b, const char* who)
{
    check_pair(a, b, who, Spread::Exact, builder.facet_count());
    if (!(a.spread == builder.options()))
    {
        throw InputError(std::string(who) +
                         ": the descriptors were not built with this "
                         "DescriptorBuilder's SpreadOptions");
    }
}

// Hypotheses of step (1), appended to the workspace.
void add_hypotheses(const Descriptor& a, const Descriptor& b,
                    std::span<const std::uint32_t> anchors_a,
                    std::span<const std::uint32_t> anchors_b, bool mirrored,
                    const AccurateSearchOptions& options, double tolerance,
                    SimilarityWorkspace& ws)
{
    const Eigen::Matrix3d m = mirrored ? CorrespondenceTables::mirror_matrix()
                                       : Eigen::Matrix3d::Identity();
    ws.positions.resize(anchors_b.size());
    for (std::size_t u = 0; u < anchors_b.size(); ++u)
    {
        ws.positions[u] = m * b.positions[anchors_b[u]];
    }
    const auto push = [&](const Eigen::Matrix3d& r) {
        ws.rotations.push_back(r * m);
        ws.mirrored.push_back(mirrored ? 1 : 0);
    };
    push(Eigen::Matrix3d::Identity());
    // pairs: b_u -> a_p, great circle b_u b_v -> a_p a_q
    Eigen::Matrix3d fa;
    Eigen::Matrix3d fb;
    for (std::size_t p = 0; p < anchors_a.size(); ++p)
    {
        const Eigen::Vector3d& ap = a.positions[anchors_a[p]];
        for (std::size_t q = 0; q < anchors_a.size(); ++q)
        {
            const Eigen::Vector3d& aq = a.positions[anchors_a[q]];
            if (q == p || !tangent_frame(ap, aq, fa))
            {
                continue;
            }
            const double arc_a = great_circle(ap, aq);
            for (std::size_t u = 0; u < ws.positions.size(); ++u)
            {
                for (std::size_t v = 0; v < ws.positions.size(); ++v)
                {
                    if (v == u)
                    {
                        continue;
                    }
                    const double arc_b =
                        great_circle(ws.positions[u], ws.positions[v]);
                    if (std::abs(arc_a - arc_b) > tolerance ||
                        !tangent_frame(ws.positions[u], ws.positions[v], fb))
                    {
                        continue;
                    }
                    push(fa * fb.transpose());
                }
            }
        }
    }
    // single parts with sampled spins
    for (int s = 0; s < options.spin_samples; ++s)
    {
        const double spin = 2.0 * std::numbers::pi * s / options.spin_samples;
        for (std::size_t p = 0; p < anchors_a.size(); ++p)
        {
            const Eigen::Matrix3d fs =
                spin_frame(a.positions[anchors_a[p]], spin);
            for (std::size_t u = 0; u < ws.positions.size(); ++u)
            {
                push(fs * spin_frame(ws.positions[u], 0.0).transpose());
            }
        }
    }
}

}  // namespace

SimilarityResult accurate_similarity(const DescriptorBuilder& builder,
                                     const Descriptor& a, const Descriptor& b,
                                     const AccurateSearchOptions& options)
{
    SimilarityWorkspace ws;
    return accurate_similarity(builder, a, b, options, ws);
}

SimilarityResult accurate_similarity(const DescriptorBuilder& builder,
                                     const Descriptor& a, const Descriptor& b,
                                     const AccurateSearchOptions& options,
                                     SimilarityWorkspace& ws)
{
    options.validate();
    check_builder(builder, a, b, "accurate_similarity");
    SimilarityResult result;
    result.mass_a = a.mass;
    result.mass_b = b.mass;
    result.mass_b_rotated = b.mass;
    const std::vector<std::uint32_t> anchors_a =
        anchor_parts(a, options.anchor_parts);
    const std::vector<std::uint32_t> anchors_b =
        anchor_parts(b, options.anchor_parts);
    if (anchors_a.empty() || anchors_b.empty() || a.mass <= 0.0)
    {
        return result;
    }
    if (ws.buffer.values().size() != builder.facet_count())
    {
        ws.buffer.resize(builder.facet_count());
    }
    const double r = builder.options().radius_rad;
    const double tolerance = options.pair_angle_tolerance_rad < 0.0
                                 ? r
                                 : options.pair_angle_tolerance_rad;

    // (1) hypotheses
    ws.rotations.clear();
    ws.mirrored.clear();
    add_hypotheses(a, b, anchors_a, anchors_b, false, options, tolerance, ws);
    if (options.mirroring == Mirroring::Include)
    {
        add_hypotheses(a, b, anchors_a, anchors_b, true, options, tolerance,
                       ws);
    }
    const std::size_t count = ws.rotations.size();

    // (2) quick score: sum over B's anchors of the best kernel
    // min(V_u, V_p) kappa(angle) with an A anchor, kappa falling from 1 at
    // 0 to 0 at twice the radius (where two spreads stop overlapping)
    const double cos_reach = std::cos(std::min(2.0 * r, std::numbers::pi));
    const double reach_span = 1.0 - cos_reach;
    ws.scores.assign(count, 0.0);
    for (std::size_t h = 0; h < count; ++h)
    {
        double quick = 0.0;
        for (const std::uint32_t u : anchors_b)
        {
            const Eigen::Vector3d q = ws.rotations[h] * b.positions[u];
            double best = 0.0;
            for (const std::uint32_t p : anchors_a)
            {
                const double k = std::max(
                    0.0, (q.dot(a.positions[p]) - cos_reach) / reach_span);
                best = std::max(best,
                                std::min(b.weights[u], a.weights[p]) * k * k);
            }
            quick += best;
        }
        ws.scores[h] = quick;
    }
    ws.order.resize(count);
    std::iota(ws.order.begin(), ws.order.end(), 0U);
    const std::size_t exact_count =
        options.exact_hypotheses == 0
            ? count
            : std::min(count, options.exact_hypotheses);
    const auto by_score = [&](std::uint32_t x, std::uint32_t y) {
        return ws.scores[x] > ws.scores[y] ||
               (ws.scores[x] == ws.scores[y] && x < y);
    };
    std::partial_sort(
        ws.order.begin(),
        ws.order.begin() + static_cast<std::ptrdiff_t>(exact_count),
        ws.order.end(), by_score);
    ws.order.resize(exact_count);
    // the identity always gets an exact evaluation
    if (std::find(ws.order.begin(), ws.order.end(), 0U) == ws.order.end())
    {
        ws.order.push_back(0);
    }

    // (3) exact scores of the selected hypotheses
    const auto score = [&](const Eigen::Matrix3d& transform) {
        return exact_dist_in(builder, a, b, transform, ws.buffer);
    };
    for (const std::uint32_t h : ws.order)
    {
        ws.scores[h] = score(ws.rotations[h]);
        ++result.evaluations;
    }
    std::sort(ws.order.begin(), ws.order.end(), by_score);
    result.score = ws.scores[ws.order[0]];
    result.rotation = ws.rotations[ws.order[0]];
    result.is_mirrored = ws.mirrored[ws.order[0]] != 0;

    // (4) refine the best distinct hypotheses
    std::vector<std::uint32_t> chosen;
    for (const std::uint32_t h : ws.order)
    {
        if (chosen.size() >= options.refine_count ||
            options.refine_evaluations == 0)
        {
            break;
        }
        bool is_distinct = true;
        for (const std::uint32_t c : chosen)
        {
            if (ws.mirrored[c] == ws.mirrored[h] &&
                rotation_angle(ws.rotations[c], ws.rotations[h]) <
                    options.refine_step_rad)
            {
                is_distinct = false;
                break;
            }
        }
        if (!is_distinct)
        {
            continue;
        }
        chosen.push_back(h);
        Eigen::Matrix3d refined;
        const double value = nelder_mead(
            ws.rotations[h], ws.scores[h], options.refine_step_rad,
            options.refine_evaluations, score, refined, result.evaluations);
        if (value > result.score)
        {
            result.score = value;
            result.rotation = refined;
            result.is_mirrored = ws.mirrored[h] != 0;
        }
    }
    // the mass of R Phi_B as compared
    builder.spread_exact(b.positions, b.weights, result.rotation, ws.buffer);
    result.mass_b_rotated = 0.0;
    const std::span<const double> weights = builder.facet_weights();
    for (const std::uint32_t t : ws.buffer.touched())
    {
        result.mass_b_rotated +=
            weights[t] *
            static_cast<double>(static_cast<float>(ws.buffer.value(t)));
    }
    ws.buffer.clear();
    return result;
}

double exact_dist(const DescriptorBuilder& builder, const Descriptor& a,
                  const Descriptor& b, const Eigen::Matrix3d& transform)
{
    check_builder(builder, a, b, "exact_dist");
    if (!mesh::all_finite(transform) ||
        !(transform.transpose() * transform)
             .isApprox(Eigen::Matrix3d::Identity(), 1e-6))
    {
        throw InputError("exact_dist: the transform is not orthogonal");
    }
    SpreadBuffer buffer;
    buffer.resize(builder.facet_count());
    return exact_dist_in(builder, a, b, transform, buffer);
}

// ---------------------------------------------------------------------------
// Signatures
// ---------------------------------------------------------------------------

namespace {

// The float at or above x (bounds must not round down).
float round_up(double x)
{
    auto f = static_cast<float>(x);
    if (static_cast<double>(f) < x)
    {
        f = std::nextafter(f, std::numeric_limits<float>::infinity());
    }
    return f;
}

// Threshold x_l of level l.
double level_threshold(std::size_t l)
{
    return static_cast<double>(l) / static_cast<double>(kProfileLevels);
}

}  // namespace

RankProfile rank_profile(std::span<const float> values,
                         std::span<const double> weights)
{
    SALIENT_ASSERT(values.size() == weights.size(), "one weight per value");
    constexpr auto kLevels = static_cast<int>(kProfileLevels);
    // weight of the values above exactly k thresholds, k = 0 .. L
    std::array<double, kProfileLevels + 1> above{};
    float top = 0.0F;
    for (std::size_t f = 0; f < values.size(); ++f)
    {
        const auto x = static_cast<double>(values[f]);
        top = std::max(top, values[f]);
        int k =
            std::clamp(static_cast<int>(std::ceil(x * kLevels)), 0, kLevels);
        while (k > 0 && !(x > level_threshold(static_cast<std::size_t>(k - 1))))
        {
            --k;
        }
        while (k < kLevels && x > level_threshold(static_cast<std::size_t>(k)))
        {
            ++k;
        }
        above[static_cast<std::size_t>(k)] += weights[f];
    }
    RankProfile p;
    p.top = top;
    double running = 0.0;
    for (std::size_t l = kProfileLevels; l-- > 0;)
    {
        running += above[l + 1];
        p.level_mass[l] = round_up(running);
    }
    return p;
}

double rank_upper_bound(const RankProfile& a, const RankProfile& b)
{
    // layer cake: int_0^T min(mu{a > x}, mu{b > x}) dx, T the smaller top,
    // each measure bounded on (x_l, x_(l+1)] by its level's mass
    const double top =
        std::min(static_cast<double>(a.top), static_cast<double>(b.top));
    double sum = 0.0;
    for (std::size_t l = 0; l < kProfileLevels; ++l)
    {
        const double lo = level_threshold(l);
        if (lo >= top)
        {
            break;
        }
        const double hi = l + 1 == kProfileLevels
                              ? top
                              : std::min(top, level_threshold(l + 1));
        sum += (hi - lo) * std::min(static_cast<double>(a.level_mass[l]),
                                    static_cast<double>(b.level_mass[l]));
    }
    return sum;
}

SignatureBuilder::SignatureBuilder(const DescriptorBuilder& builder)
    : spread_(builder.options()), facet_count_(builder.facet_count())
{
    const Icosphere& sphere = builder.sphere();
    const double r = spread_.radius_rad;
    const std::span<const double> rho = sphere.circumradii();
    graph_weights_.assign(facet_count_, 1.0);
    exact_weights_.assign(builder.facet_weights().begin(),
                          builder.facet_weights().end());
    for (const double w : exact_weights_)
    {
        total_weight_ += w;
    }

    // N(rho_g), rho_g = g r / kCapRadii: for a direction p in the cone of
    // f, d(p, c_t) < rho implies d(c_f, c_t) < rho + rho_f (and the
    // candidates, sorted by distance, hold every t with d(c_f, c_t) <=
    // r + rho_f)
    cap_weights_.assign(kCapRadii + 1, 0.0);
    std::vector<double> prefix;
    for (std::uint32_t f = 0; f < facet_count_; ++f)
    {
        const std::span<const double> d = builder.exact_candidate_distances(f);
        const std::span<const std::uint32_t> t = builder.exact_candidates(f);
        prefix.assign(d.size() + 1, 0.0);
        for (std::size_t k = 0; k < d.size(); ++k)
        {
            prefix[k + 1] = prefix[k] + exact_weights_[t[k]];
        }
        for (std::size_t g = 0; g <= kCapRadii; ++g)
        {
            const double reach =
                static_cast<double>(g) * r / static_cast<double>(kCapRadii) +
                rho[f] + 1e-12;
            const auto k = static_cast<std::size_t>(
                std::lower_bound(d.begin(), d.end(), reach) - d.begin());
            cap_weights_[g] = std::max(cap_weights_[g], prefix[k]);
        }
        // M1: each term (1 - d(p, c_t) / r)_+ <= min(1, 1 - (d_ft - rho_f) / r)
        double mass = 0.0;
        for (std::size_t k = 0; k < d.size(); ++k)
        {
            mass += exact_weights_[t[k]] *
                    std::clamp(1.0 - (d[k] - rho[f]) / r, 0.0, 1.0);
        }
        part_mass_bound_ = std::max(part_mass_bound_, mass);
        // M0: each term >= (1 - (d_ft + rho_f) / r)_+
        double floor = 0.0;
        for (std::size_t k = 0; k < d.size(); ++k)
        {
            floor +=
                exact_weights_[t[k]] * std::max(0.0, 1.0 - (d[k] + rho[f]) / r);
        }
        part_mass_floor_ = f == 0 ? floor : std::min(part_mass_floor_, floor);
    }
    // against the rounding of the sums above
    for (double& c : cap_weights_)
    {
        c *= 1.0 + kBoundSlack;
    }
    part_mass_bound_ *= 1.0 + kBoundSlack;
    part_mass_floor_ *= 1.0 - kBoundSlack;

    // real orthonormal spherical harmonics Y_lm at the facet centres,
    // weighted by the facet solid angles (quadrature)
    constexpr std::size_t kCoefficients = kHarmonicBands * kHarmonicBands;
    harmonic_basis_.assign(kCoefficients * facet_count_, 0.0);
    const std::span<const Eigen::Vector3d> centres = sphere.centres();
    const std::span<const double> omega = sphere.solid_angles();
    for (std::size_t f = 0; f < facet_count_; ++f)
    {
        const double z = std::clamp(centres[f].z(), -1.0, 1.0);
        const double phi = std::atan2(centres[f].y(), centres[f].x());
        const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
        // associated Legendre P_l^m(z) by the standard recurrences
        std::array<std::array<double, kHarmonicBands>, kHarmonicBands> p{};
        double pmm = 1.0;
        for (std::size_t m = 0; m < kHarmonicBands; ++m)
        {
            const auto dm = static_cast<double>(m);
            if (m > 0)
            {
                pmm *= -(2.0 * dm - 1.0) * s;
            }
            p[m][m] = pmm;
            if (m + 1 < kHarmonicBands)
            {
                p[m + 1][m] = z * (2.0 * dm + 1.0) * pmm;
            }
            for (std::size_t l = m + 2; l < kHarmonicBands; ++l)
            {
                const auto dl = static_cast<double>(l);
                p[l][m] = ((2.0 * dl - 1.0) * z * p[l - 1][m] -
                           (dl + dm - 1.0) * p[l - 2][m]) /
                          (dl - dm);
            }
        }
        // Y_lm = K_lm P_l^|m| times sqrt 2 cos(m phi) (m > 0), 1 (m = 0) or
        // sqrt 2 sin(|m| phi) (m < 0); row l^2 + l + m
        for (std::size_t l = 0; l < kHarmonicBands; ++l)
        {
            for (std::size_t am = 0; am <= l; ++am)
            {
                double ratio = 1.0;  // (l - |m|)! / (l + |m|)!
                for (std::size_t k = l - am + 1; k <= l + am; ++k)
                {
                    ratio /= static_cast<double>(k);
                }
                const double norm =
                    std::sqrt((2.0 * static_cast<double>(l) + 1.0) /
                              (4.0 * std::numbers::pi) * ratio);
                const double y = norm * p[l][am] * omega[f];
                const double mphi = static_cast<double>(am) * phi;
                const std::size_t centre = l * l + l;
                if (am == 0)
                {
                    harmonic_basis_[centre * facet_count_ + f] = y;
                }
                else
                {
                    harmonic_basis_[(centre + am) * facet_count_ + f] =
                        y * std::numbers::sqrt2 * std::cos(mphi);
                    harmonic_basis_[(centre - am) * facet_count_ + f] =
                        y * std::numbers::sqrt2 * std::sin(mphi);
                }
            }
        }
    }
}

double SignatureBuilder::cap_weight_bound(double rho) const
{
    const double r = spread_.radius_rad;
    const double g =
        std::ceil(std::max(0.0, rho) / r * static_cast<double>(kCapRadii));
    const auto i =
        static_cast<std::size_t>(std::min(g, static_cast<double>(kCapRadii)));
    return cap_weights_[i];
}

Signature SignatureBuilder::compute(const Descriptor& d) const
{
    if (!(d.spread == spread_) || d.values.size() != facet_count_)
    {
        throw InputError(
            "SignatureBuilder::compute: the descriptor was not built with "
            "this builder's SpreadOptions");
    }
    Signature s;
    s.spread = d.spread;
    s.mode = d.mode;
    s.channel = d.channel;
    s.mass = d.mass;
    const bool is_graph = d.mode == Spread::Graph;
    s.profile =
        rank_profile(d.values, is_graph ? graph_weights_ : exact_weights_);
    if (is_graph)
    {
        // tables are permutations: R Phi holds the values of Phi
        s.envelope = s.profile;
        s.mass_envelope = s.mass;
        s.mass_floor = s.mass;
    }
    else
    {
        const double r = spread_.radius_rad;
        double weight_sum = 0.0;
        double weight_max = 0.0;
        double support = 0.0;
        for (const double w : d.weights)
        {
            if (w > 0.0)
            {
                weight_sum += w;
                weight_max = std::max(weight_max, w);
                support += cap_weight_bound(r);
            }
        }
        const bool is_max = spread_.overlap == Overlap::Max;
        const double top = is_max ? weight_max : weight_sum;
        s.envelope.top = round_up(top);
        const double total = total_weight_ * (1.0 + kBoundSlack);
        for (std::size_t l = 0; l < kProfileLevels; ++l)
        {
            const double x = level_threshold(l);
            double level = 0.0;
            if (is_max)
            {
                // R Phi > x needs some part i with d(p_i, c) < r (1 - x / V_i)
                for (const double w : d.weights)
                {
                    if (w > x)
                    {
                        level += cap_weight_bound(r * (1.0 - x / w));
                    }
                }
            }
            else if (top > x)
            {
                level = support;
            }
            s.envelope.level_mass[l] = round_up(std::min(level, total));
        }
        s.mass_envelope = std::min(total * top, weight_sum * part_mass_bound_);
    }
    // band energies, over the facets where Phi > 0
    std::vector<std::uint32_t> support;
    for (std::uint32_t f = 0; f < facet_count_; ++f)
    {
        if (d.values[f] > 0.0F)
        {
            support.push_back(f);
        }
    }
    for (std::size_t l = 0; l < kHarmonicBands; ++l)
    {
        double energy = 0.0;
        for (std::size_t row = l * l; row < (l + 1) * (l + 1); ++row)
        {
            const double* basis = harmonic_basis_.data() + row * facet_count_;
            double c = 0.0;
            for (const std::uint32_t f : support)
            {
                c += static_cast<double>(d.values[f]) * basis[f];
            }
            energy += c * c;
        }
        s.harmonics[l] = std::sqrt(energy);
    }
    return s;
}

double similarity_upper_bound(const Signature& a, const Signature& b)
{
    if (!(a.spread == b.spread) || a.mode != b.mode || a.channel != b.channel)
    {
        throw InputError(
            "similarity_upper_bound: the signatures differ in SpreadOptions, "
            "spread mode or channel");
    }
    const double bound = std::min(
        {a.mass, b.mass_envelope, rank_upper_bound(a.profile, b.envelope)});
    return bound * (1.0 + kBoundSlack) + kBoundSlack;
}

double normalized_upper_bound(const Signature& a, const Signature& b)
{
    const double bound = similarity_upper_bound(a, b);
    const double m = std::max(a.mass, b.mass_floor);
    return m > 0.0 ? bound / m : 0.0;
}

double harmonic_distance(const Signature& a, const Signature& b)
{
    double sum = 0.0;
    for (std::size_t l = 0; l < kHarmonicBands; ++l)
    {
        const double d = a.harmonics[l] - b.harmonics[l];
        sum += d * d;
    }
    return std::sqrt(sum);
}

}  // namespace salient::retrieval
