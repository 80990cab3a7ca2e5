// SPDX-License-Identifier: GPL-3.0-or-later
// Tests of retrieval/similarity.h: eqs. (3.2)-(3.4) in both searches.
// Self-similarity is the mass and maximal; the accurate search scores a
// rotated copy exactly as the shape itself; the tables are permutations and
// exact on the tessellation's own symmetries; the table search comes close
// to the accurate one on random rotations; a star-like configuration of K
// parts is nearer to another K configuration than to K + 2; mirror images;
// and the signatures' upper bounds never fall below the exact scores.
#include "salient/retrieval/similarity.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "salient/core/error.h"
#include "salient/retrieval/d2.h"
#include "salient/retrieval/descriptors.h"
#include "salient/shapes/shapes.h"
#include "salient/retrieval/synthetic.h"

namespace salient::retrieval {
namespace {

// K parts at random positions with random salience in [0.2, 1].
std::vector<SpherePart> random_parts(Xoshiro256StarStar& rng, int k)
{
    return random_sphere_parts(rng, static_cast<std::size_t>(k), 0.2);
}

std::vector<SpherePart> transformed(const std::vector<SpherePart>& parts,
                                    const Eigen::Matrix3d& r)
{
    std::vector<SpherePart> out = parts;
    for (SpherePart& p : out)
    {
        p.representative = r * p.representative;
    }
    return out;
}

// A star-like configuration: K limb directions spread evenly, rotated and
// jittered by up to `jitter` radians.
std::vector<SpherePart> star_parts(int k, Xoshiro256StarStar& rng,
                                   double jitter)
{
    const Eigen::Matrix3d r = random_rotation(rng);
    std::vector<SpherePart> parts;
    for (const Eigen::Vector3d& d : shapes::spread_directions(k))
    {
        const Eigen::Vector3d axis = random_direction(rng);
        const double angle = jitter * rng.next_double();
        SpherePart p;
        p.representative = r * (Eigen::AngleAxisd(angle, axis) * d);
        p.protrusion = 0.5;
        p.boundary_strength = 0.5;
        p.relative_size = 0.1;
        parts.push_back(p);
    }
    return parts;
}

const DescriptorBuilder& builder8()
{
    static const DescriptorBuilder builder;
    return builder;
}

const DescriptorBuilder& builder4()
{
    static const DescriptorBuilder builder({.frequency = 4});
    return builder;
}

const DescriptorBuilder& builder3()
{
    static const DescriptorBuilder builder({.frequency = 3});
    return builder;
}

// n = 3 keeps the table build cheap under the sanitizers; the properties
// tested on it do not depend on n
const CorrespondenceTables& tables3()
{
    static const CorrespondenceTables tables(builder3().sphere());
    return tables;
}

const CorrespondenceTables& tables4()
{
    static const CorrespondenceTables tables(builder4().sphere());
    return tables;
}

TEST(AccurateSimilarity, SelfSimilarityIsTheMassAtTheIdentity)
{
    Xoshiro256StarStar rng(1);
    for (int k = 1; k <= 6; ++k)
    {
        const auto parts = random_parts(rng, k);
        const Descriptor a =
            builder8().build(parts, Channel::Protrusion, Spread::Exact);
        const SimilarityResult s = accurate_similarity(builder8(), a, a);
        EXPECT_NEAR(s.score, a.mass, 1e-6 * a.mass) << "k = " << k;
        EXPECT_NEAR(s.normalized(), 1.0, 1e-6);
        EXPECT_FALSE(s.is_mirrored);
        EXPECT_GT(s.evaluations, 0U);
    }
}

TEST(AccurateSimilarity, RotatedCopyScoresAsTheShapeItself)
{
    // Similarity(A, A) is the mass of A (SelfSimilarityIsTheMassAtTheIdentity)
    Xoshiro256StarStar rng(2);
    SimilarityWorkspace ws;
    for (int trial = 0; trial < 10; ++trial)
    {
        const int k = 2 + trial % 6;
        const auto parts = random_parts(rng, k);
        const Eigen::Matrix3d r = random_rotation(rng);
        const Channel c =
            trial % 2 == 0 ? Channel::Relation : Channel::RelativeSize;
        const Descriptor a = builder8().build(parts, c, Spread::Exact);
        const Descriptor ra =
            builder8().build(transformed(parts, r), c, Spread::Exact);
        const SimilarityResult rot =
            accurate_similarity(builder8(), a, ra, {}, ws);
        EXPECT_NEAR(rot.score, a.mass, 1e-5 * a.mass)
            << "trial " << trial << " k = " << k;
        EXPECT_NEAR(rot.normalized(), 1.0, 1e-5);
        // the rotation found undoes r (two parts have a symmetry)
        if (k > 2)
        {
            EXPECT_LT((rot.rotation * r - Eigen::Matrix3d::Identity()).norm(),
                      1e-3)
                << "trial " << trial;
        }
    }
}

TEST(AccurateSimilarity, SelfIsMaximalAndNearlySymmetric)
{
    Xoshiro256StarStar rng(3);
    double worst_asymmetry = 0.0;
    for (int trial = 0; trial < 15; ++trial)
    {
        const auto pa = random_parts(rng, 1 + trial % 5);
        const auto pb = random_parts(rng, 1 + (trial / 5) % 5);
        const Descriptor a =
            builder8().build(pa, Channel::BoundaryStrength, Spread::Exact);
        const Descriptor b =
            builder8().build(pb, Channel::BoundaryStrength, Spread::Exact);
        const double ab = accurate_similarity(builder8(), a, b).score;
        const double ba = accurate_similarity(builder8(), b, a).score;
        EXPECT_LE(ab, a.mass * (1.0 + 1e-9));
        EXPECT_LE(ba, b.mass * (1.0 + 1e-9));
        EXPECT_LE(ab, accurate_similarity(builder8(), a, a).score + 1e-9);
        const double scale = std::max({ab, ba, 1e-12});
        worst_asymmetry = std::max(worst_asymmetry, std::abs(ab - ba) / scale);
    }
    // sampling Phi at facet centres makes Dist(A, B, R) and
    // Dist(B, A, R^T) differ slightly
    EXPECT_LT(worst_asymmetry, 0.1);
}

TEST(AccurateSimilarity, MirrorImagesOnlyWhenAsked)
{
    // a chiral configuration: three parts of different weights off a
    // fourth
    std::vector<SpherePart> parts(4);
    const std::array<Eigen::Vector3d, 4> dirs{
        Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 0.2),
        Eigen::Vector3d(-0.3, 1, 0.1), Eigen::Vector3d(-0.5, -0.6, -0.8)};
    const std::array<double, 4> v{1.0, 0.8, 0.55, 0.3};
    for (std::size_t i = 0; i < 4; ++i)
    {
        parts[i].representative = dirs[i];
        parts[i].protrusion = v[i];
    }
    const Eigen::Matrix3d m = Eigen::Vector3d(-1.0, 1.0, 1.0).asDiagonal();
    const Descriptor a =
        builder8().build(parts, Channel::Protrusion, Spread::Exact);
    const Descriptor b = builder8().build(transformed(parts, m),
                                          Channel::Protrusion, Spread::Exact);
    const SimilarityResult proper = accurate_similarity(builder8(), a, b);
    const SimilarityResult both = accurate_similarity(
        builder8(), a, b, {.mirroring = Mirroring::Include});
    EXPECT_LT(proper.score, 0.95 * a.mass);
    EXPECT_NEAR(both.score, a.mass, 1e-5 * a.mass);
    EXPECT_TRUE(both.is_mirrored);
    EXPECT_NEAR(both.rotation.determinant(), -1.0, 1e-9);
    EXPECT_NEAR(proper.rotation.determinant(), 1.0, 1e-9);
    EXPECT_NEAR(exact_dist(builder8(), a, b, both.rotation), both.score,
                1e-9 * a.mass);
}

TEST(AccurateSimilarity, EmptyShapesScoreZero)
{
    Xoshiro256StarStar rng(4);
    const Descriptor a = builder8().build(random_parts(rng, 3),
                                          Channel::Relation, Spread::Exact);
    const Descriptor e = builder8().build({}, Channel::Relation, Spread::Exact);
    EXPECT_EQ(accurate_similarity(builder8(), a, e).score, 0.0);
    EXPECT_EQ(accurate_similarity(builder8(), e, a).score, 0.0);
    EXPECT_EQ(accurate_similarity(builder8(), e, e).normalized(), 0.0);
}

TEST(CorrespondenceTables, EveryTableIsAPermutation)
{
    const CorrespondenceTables& t = tables3();
    const std::size_t n = t.facet_count();
    ASSERT_EQ(t.rotation_count(), 3 * n);
    std::vector<int> seen(n);
    for (std::size_t r = 0; r < t.rotation_count(); ++r)
    {
        std::fill(seen.begin(), seen.end(), 0);
        for (const std::uint16_t s : t.table(r))
        {
            ++seen[s];
        }
        ASSERT_TRUE(
            std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }))
            << "table " << r;
        const Eigen::Matrix3d& rot = t.rotation(r);
        ASSERT_TRUE((rot.transpose() * rot).isIdentity(1e-12));
        ASSERT_NEAR(rot.determinant(), 1.0, 1e-12);
    }
    for (std::size_t f = 0; f < n; ++f)
    {
        EXPECT_EQ(t.table(0)[f], f) << "table 0 is the identity";
        EXPECT_EQ(t.mirror()[t.mirror()[f]], f)
            << "the reflection is an involution";
    }
    // the permutation stays within about a facet of the rotation
    EXPECT_LT(t.max_assignment_error_rad(),
              3.0 * builder3().sphere().max_circumradius());
    EXPECT_LT(t.reassigned_fraction(), 0.2);
}

TEST(TableSimilarity, SelfSimilarityIsTheMass)
{
    Xoshiro256StarStar rng(5);
    for (int k = 1; k <= 5; ++k)
    {
        const Descriptor a = builder3().build(random_parts(rng, k),
                                              Channel::Relation, Spread::Graph);
        const SimilarityResult s = table_similarity(tables3(), a, a);
        EXPECT_NEAR(s.score, a.mass, 1e-9 * a.mass);
        EXPECT_TRUE(s.rotation.isIdentity(1e-12));
        EXPECT_EQ(s.evaluations, tables3().rotation_count());
        EXPECT_NEAR(table_dist(tables3(), a, a, 0), a.mass, 1e-9 * a.mass);
    }
}

TEST(TableSimilarity, ExactOnTheSymmetriesOfTheTessellation)
{
    // a fifth of a turn about an icosahedron vertex: one of the tables
    const Icosphere& s = builder3().sphere();
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(2.0 * std::numbers::pi / 5.0, s.mesh().positions[3])
            .toRotationMatrix();
    Xoshiro256StarStar rng(6);
    for (int trial = 0; trial < 5; ++trial)
    {
        const auto parts = random_parts(rng, 4);
        const Descriptor a =
            builder3().build(parts, Channel::Protrusion, Spread::Graph);
        const Descriptor ra = builder3().build(
            transformed(parts, r), Channel::Protrusion, Spread::Graph);
        const SimilarityResult t = table_similarity(tables3(), a, ra);
        EXPECT_NEAR(t.score, a.mass, 1e-5 * a.mass) << "trial " << trial;
        EXPECT_LT((t.rotation * r - Eigen::Matrix3d::Identity()).norm(), 1e-9);
    }
}

TEST(TableSimilarity, MirrorTablesFindTheMirrorImage)
{
    Xoshiro256StarStar rng(7);
    const auto parts = random_parts(rng, 5);
    const Descriptor a =
        builder3().build(parts, Channel::Protrusion, Spread::Graph);
    const Descriptor ma = builder3().build(
        transformed(parts, CorrespondenceTables::mirror_matrix()),
        Channel::Protrusion, Spread::Graph);
    const SimilarityResult t =
        table_similarity(tables3(), a, ma, {.mirroring = Mirroring::Include});
    EXPECT_NEAR(t.score, a.mass, 1e-5 * a.mass);
    EXPECT_TRUE(t.is_mirrored);
    EXPECT_NEAR(t.rotation.determinant(), -1.0, 1e-12);
    EXPECT_EQ(t.evaluations, 2 * tables3().rotation_count());
}

// The table search as eq. (3.4) reads: every table (and its mirror image if
// asked) summed over the facets where Phi_A > 0 in facet order, the first
// best in table order kept.
struct ReferenceTableResult
{
    double score = 0.0;
    std::size_t key = 0;  // pass * rotation_count + table
};

ReferenceTableResult reference_table_search(const CorrespondenceTables& t,
                                            const Descriptor& a,
                                            const Descriptor& b,
                                            Mirroring mirroring)
{
    const std::size_t n = t.facet_count();
    ReferenceTableResult out;
    double best = -1.0;
    const int passes = mirroring == Mirroring::Include ? 2 : 1;
    for (int pass = 0; pass < passes; ++pass)
    {
        for (std::size_t r = 0; r < t.rotation_count(); ++r)
        {
            double sum = 0.0;
            for (std::size_t f = 0; f < n; ++f)
            {
                if (a.values[f] > 0.0F)
                {
                    const std::uint16_t s = t.table(r)[f];
                    const float bv = b.values[pass == 0 ? s : t.mirror()[s]];
                    sum += static_cast<double>(std::min(a.values[f], bv));
                }
            }
            if (sum > best)
            {
                best = sum;
                out.key =
                    static_cast<std::size_t>(pass) * t.rotation_count() + r;
            }
        }
    }
    out.score = best;
    return out;
}

// A descriptor of the n = 3 tessellation with random values: zero on about
// half the facets, else uniform in (0, 1], or (quantised) one of four
// levels, which makes many rotations tie.
Descriptor random_descriptor(Xoshiro256StarStar& rng, bool is_quantised)
{
    Descriptor d = builder3().build(random_parts(rng, 1), Channel::Relation,
                                    Spread::Graph);
    d.mass = 0.0;
    for (float& v : d.values)
    {
        const double u = rng.next_double();
        double x = 0.0;
        if (u >= 0.5)
        {
            x = is_quantised ? std::ceil(8.0 * (u - 0.5)) / 4.0
                             : 2.0 * (u - 0.5);
        }
        v = static_cast<float>(x);
        d.mass += x;
    }
    return d;
}

void expect_same_as_reference(const Descriptor& a, const Descriptor& b,
                              const std::string& what)
{
    const CorrespondenceTables& t = tables3();
    for (const Mirroring mir : {Mirroring::Exclude, Mirroring::Include})
    {
        const ReferenceTableResult ref = reference_table_search(t, a, b, mir);
        const SimilarityResult got =
            table_similarity(t, a, b, {.mirroring = mir});
        const bool is_mirrored = ref.key >= t.rotation_count();
        Eigen::Matrix3d rotation = t.rotation(ref.key % t.rotation_count());
        if (is_mirrored)
        {
            rotation *= CorrespondenceTables::mirror_matrix();
        }
        // bit for bit: the same sum in the same order, the same table
        EXPECT_EQ(got.score, ref.score) << what;
        EXPECT_EQ(got.is_mirrored, is_mirrored) << what;
        EXPECT_EQ(got.rotation, rotation) << what;
        EXPECT_FALSE(got.is_below_floor) << what;
        EXPECT_EQ(got.evaluations,
                  t.rotation_count() *
                      (is_mirrored || mir == Mirroring::Include ? 2U : 1U))
            << what;
        // a floor at or below the score changes nothing; above it, the
        // search says so
        const SimilarityResult at_floor = table_similarity(
            t, a, b, {.mirroring = mir, .score_floor = ref.score});
        EXPECT_EQ(at_floor.score, ref.score) << what;
        EXPECT_EQ(at_floor.rotation, rotation) << what;
        const SimilarityResult below = table_similarity(
            t, a, b, {.mirroring = mir, .score_floor = 0.7 * ref.score});
        EXPECT_EQ(below.score, ref.score) << what;
        EXPECT_EQ(below.rotation, rotation) << what;
        const SimilarityResult above = table_similarity(
            t, a, b,
            {.mirroring = mir, .score_floor = ref.score * 1.001 + 1e-6});
        EXPECT_TRUE(above.is_below_floor) << what;
    }
}

TEST(TableSimilarity, StagedSearchIsThePlainSearchOnRandomValues)
{
    Xoshiro256StarStar rng(21);
    for (int trial = 0; trial < 12; ++trial)
    {
        const bool is_quantised = trial % 2 == 1;
        const Descriptor a = random_descriptor(rng, is_quantised);
        const Descriptor b = random_descriptor(rng, is_quantised);
        expect_same_as_reference(a, b, "random trial " + std::to_string(trial));
    }
}

TEST(TableSimilarity, StagedSearchIsThePlainSearchOnStars)
{
    Xoshiro256StarStar rng(22);
    for (int k = 1; k <= 8; ++k)
    {
        const auto pa = star_parts(k, rng, 0.2);
        const auto pb =
            k % 2 == 0 ? star_parts(k, rng, 0.2) : random_parts(rng, k + 1);
        for (const Channel c : {Channel::Relation, Channel::Protrusion})
        {
            const Descriptor a = builder3().build(pa, c, Spread::Graph);
            const Descriptor b = builder3().build(pb, c, Spread::Graph);
            expect_same_as_reference(a, b,
                                     "star k = " + std::to_string(k) + " " +
                                         std::string(to_string(c)));
            expect_same_as_reference(a, a, "self, k = " + std::to_string(k));
        }
    }
}

TEST(TableSimilarity, RejectsANonFiniteFloor)
{
    Xoshiro256StarStar rng(23);
    const Descriptor a = builder3().build(random_parts(rng, 2),
                                          Channel::Relation, Spread::Graph);
    EXPECT_THROW((void)table_similarity(
                     tables3(), a, a,
                     {.score_floor = std::numeric_limits<double>::infinity()}),
                 InvalidOptions);
}

// Slow under the sanitizers (the n = 4 tables): the suite name ends in
// Slow so that the sanitizer pass skips it; Release runs it.
TEST(TableSimilaritySlow, BelowTheAccurateSearchByItsSpinResolution)
{
    // The tables try three spins per facet correspondence (120 degrees
    // apart, about 60 with the alternating facet orientations), so on an
    // arbitrary rotation they lose part of the overlap that the accurate
    // search, which does not quantise the spin, recovers in full. Measured
    // (docs/retrieval.md): 0.49 of the self-overlap on average at n = 4,
    // 0.57 at n = 8, 0.71 at n = 8 with 12 spins.
    const DescriptorBuilder& b = builder4();
    Xoshiro256StarStar rng(8);
    double table_sum = 0.0;
    double worst = 1.0;
    const int trials = 20;
    for (int trial = 0; trial < trials; ++trial)
    {
        const auto parts = random_parts(rng, 3 + trial % 4);
        const Eigen::Matrix3d r = random_rotation(rng);
        const Descriptor a = b.build(parts, Channel::Relation, Spread::Graph);
        const Descriptor ra =
            b.build(transformed(parts, r), Channel::Relation, Spread::Graph);
        const double table = table_similarity(tables4(), a, ra).normalized();
        const Descriptor ea = b.build(parts, Channel::Relation, Spread::Exact);
        const Descriptor era =
            b.build(transformed(parts, r), Channel::Relation, Spread::Exact);
        const double accurate = accurate_similarity(b, ea, era).normalized();
        EXPECT_NEAR(accurate, 1.0, 1e-5) << "trial " << trial;
        EXPECT_GE(accurate, table) << "trial " << trial;
        table_sum += table;
        worst = std::min(worst, table);
    }
    EXPECT_GT(table_sum / trials, 0.4);
    EXPECT_GT(worst, 0.3);
}

// For k = 2..7 and both channels: a star of k parts scores higher against
// another star of k parts than against one of k + 2, by `score(a, b, c)`.
template <typename Score>
void expect_k_nearer_than_k_plus_two(Score score, const char* what)
{
    Xoshiro256StarStar rng(9);
    for (int k = 2; k <= 7; ++k)
    {
        const auto a = star_parts(k, rng, 0.1);
        const auto same = star_parts(k, rng, 0.1);
        const auto more = star_parts(k + 2, rng, 0.1);
        for (const Channel c : {Channel::Relation, Channel::Protrusion})
        {
            EXPECT_GT(score(a, same, c), score(a, more, c))
                << what << ", k = " << k;
        }
    }
}

TEST(Similarity, StarOfKPartsIsNearerToKThanToKPlusTwo)
{
    expect_k_nearer_than_k_plus_two(
        [](const auto& a, const auto& b, Channel c) {
            return accurate_similarity(builder8(),
                                       builder8().build(a, c, Spread::Exact),
                                       builder8().build(b, c, Spread::Exact))
                .normalized();
        },
        "accurate");
}

TEST(SimilaritySlow, StarOfKPartsIsNearerToKThanToKPlusTwoByTables)
{
    expect_k_nearer_than_k_plus_two(
        [](const auto& a, const auto& b, Channel c) {
            return table_similarity(tables4(),
                                    builder4().build(a, c, Spread::Graph),
                                    builder4().build(b, c, Spread::Graph))
                .normalized();
        },
        "tables");
}

TEST(Similarity, RejectsMismatchedDescriptors)
{
    Xoshiro256StarStar rng(10);
    const auto parts = random_parts(rng, 3);
    const Descriptor exact =
        builder8().build(parts, Channel::Relation, Spread::Exact);
    const Descriptor graph =
        builder8().build(parts, Channel::Relation, Spread::Graph);
    const Descriptor other =
        builder8().build(parts, Channel::Protrusion, Spread::Exact);
    const Descriptor small =
        builder3().build(parts, Channel::Relation, Spread::Graph);
    EXPECT_THROW((void)accurate_similarity(builder8(), exact, graph),
                 InputError);
    EXPECT_THROW((void)accurate_similarity(builder8(), exact, other),
                 InputError);
    EXPECT_THROW((void)accurate_similarity(builder3(), exact, exact),
                 InputError);
    EXPECT_THROW((void)table_similarity(tables3(), small, exact), InputError);
    EXPECT_THROW((void)table_similarity(tables3(), graph, graph), InputError);
    EXPECT_THROW((void)table_dist(tables3(), small, small, 1U << 20),
                 InputError);
    EXPECT_THROW((void)exact_dist(builder8(), exact, exact,
                                  2.0 * Eigen::Matrix3d::Identity()),
                 InputError);
    EXPECT_THROW((void)accurate_similarity(builder8(), exact, exact,
                                           {.spin_samples = -1}),
                 InvalidOptions);
    EXPECT_THROW((void)accurate_similarity(builder8(), exact, exact,
                                           {.refine_step_rad = 0.0}),
                 InvalidOptions);
    EXPECT_THROW((void)accurate_similarity(builder8(), exact, exact,
                                           {.anchor_parts = 0}),
                 InvalidOptions);
}

// ---------------------------------------------------------------------------
// Signatures and bounds
// ---------------------------------------------------------------------------

TEST(RankProfile, BoundsTheSortedIntersection)
{
    const std::vector<float> a{1.0F, 0.5F, 0.0F, 0.25F};
    const std::vector<float> b{0.5F, 0.5F, 0.5F, 0.0F};
    const std::vector<double> unit(4, 1.0);
    const RankProfile pa = rank_profile(a, unit);
    const RankProfile pb = rank_profile(b, unit);
    EXPECT_EQ(pa.level_mass[0], 3.0F);
    EXPECT_EQ(pa.level_mass[16], 1.0F) << "only 1.0 exceeds 0.5";
    EXPECT_EQ(pb.level_mass[15], 3.0F);
    EXPECT_EQ(pb.level_mass[16], 0.0F);
    EXPECT_FLOAT_EQ(pa.top, 1.0F);
    // sorted: (1, .5, .25) vs (.5, .5, .5): .5 + .5 + .25 = 1.25
    const double bound = rank_upper_bound(pa, pb);
    EXPECT_GE(bound, 1.25);
    EXPECT_LE(bound, 1.25 + 3.0 / kProfileLevels);
    EXPECT_DOUBLE_EQ(rank_upper_bound(pa, pb), rank_upper_bound(pb, pa));
    EXPECT_EQ(
        rank_upper_bound(pa, rank_profile(std::vector<float>(4, 0.0F), unit)),
        0.0);
    // weights scale the measure of each facet
    const std::vector<double> heavy{2.0, 1.0, 1.0, 1.0};
    EXPECT_EQ(rank_profile(a, heavy).level_mass[0], 4.0F);
    EXPECT_EQ(rank_profile(a, heavy).level_mass[16], 2.0F);
}

TEST(Signature, BoundsNeverFallBelowTheTableScore)
{
    const SignatureBuilder sig(builder3());
    Xoshiro256StarStar rng(11);
    for (int trial = 0; trial < 60; ++trial)
    {
        const Channel c = kChannels[static_cast<std::size_t>(trial) % 4];
        const Descriptor a = builder3().build(random_parts(rng, 1 + trial % 7),
                                              c, Spread::Graph);
        const Descriptor b = builder3().build(
            random_parts(rng, 1 + (trial / 7) % 7), c, Spread::Graph);
        const Signature sa = sig.compute(a);
        const Signature sb = sig.compute(b);
        const double bound = similarity_upper_bound(sa, sb);
        const SimilarityResult result = table_similarity(
            tables3(), a, b, {.mirroring = Mirroring::Include});
        EXPECT_LE(result.score, bound) << "trial " << trial;
        EXPECT_LE(result.normalized(), normalized_upper_bound(sa, sb));
        EXPECT_LE(bound, std::min(a.mass, b.mass) * (1.0 + 1e-6) + 1e-6);
    }
}

TEST(Signature, BoundsNeverFallBelowTheAccurateScore)
{
    for (const Overlap overlap : {Overlap::Max, Overlap::Sum})
    {
        const DescriptorBuilder b({.overlap = overlap});
        const SignatureBuilder sig(b);
        Xoshiro256StarStar rng(12);
        double tightness = 0.0;
        const int trials = 16;
        for (int trial = 0; trial < trials; ++trial)
        {
            const Channel c = kChannels[static_cast<std::size_t>(trial) % 4];
            const Descriptor da =
                b.build(random_parts(rng, 1 + trial % 7), c, Spread::Exact);
            const Descriptor db = b.build(
                random_parts(rng, 1 + (trial / 7) % 7), c, Spread::Exact);
            const Signature sa = sig.compute(da);
            const Signature sb = sig.compute(db);
            const double bound = similarity_upper_bound(sa, sb);
            const SimilarityResult result = accurate_similarity(
                b, da, db, {.mirroring = Mirroring::Include});
            const double score = result.score;
            EXPECT_LE(score, bound) << "trial " << trial;
            EXPECT_LE(result.normalized(), normalized_upper_bound(sa, sb))
                << "trial " << trial;
            EXPECT_GE(result.mass_b_rotated, sb.mass_floor);
            EXPECT_LE(result.mass_b_rotated, sb.mass_envelope);
            // every rotation, not only the optimum: also bounds R Phi_B
            for (int k = 0; k < 8; ++k)
            {
                const Eigen::Matrix3d r = random_rotation(rng);
                EXPECT_LE(exact_dist(b, da, db, r), bound);
                EXPECT_LE(exact_dist(b, db, db, r),
                          similarity_upper_bound(sb, sb));
            }
            tightness += score / bound;
        }
        // admissible, but not vacuous
        EXPECT_GT(tightness / trials, 0.3);
    }
}

TEST(Signature, EnvelopeBoundsTheMassOfEveryRotation)
{
    const SignatureBuilder sig(builder8());
    Xoshiro256StarStar rng(13);
    for (int trial = 0; trial < 30; ++trial)
    {
        const auto parts = random_parts(rng, 1 + trial % 6);
        const Descriptor d =
            builder8().build(parts, Channel::Relation, Spread::Exact);
        const Signature s = sig.compute(d);
        const Eigen::Matrix3d r = random_rotation(rng);
        const Descriptor rd = builder8().build(
            transformed(parts, r), Channel::Relation, Spread::Exact);
        EXPECT_LE(rd.mass, s.mass_envelope);
        const RankProfile p =
            rank_profile(rd.values, builder8().facet_weights());
        for (std::size_t l = 0; l < kProfileLevels; ++l)
        {
            EXPECT_LE(p.level_mass[l], s.envelope.level_mass[l])
                << "level " << l;
        }
        EXPECT_LE(p.top, s.envelope.top);
    }
    EXPECT_GT(sig.part_mass_bound(), 0.0);
    EXPECT_GE(sig.cap_weight_bound(kDefaultSpreadRadius),
              sig.cap_weight_bound(0.1));
}

TEST(Signature, HarmonicEnergiesAreNearlyRotationInvariant)
{
    const SignatureBuilder sig(builder8());
    Xoshiro256StarStar rng(14);
    double same = 0.0;
    double different = 0.0;
    for (int trial = 0; trial < 10; ++trial)
    {
        const auto parts = random_parts(rng, 4);
        const auto others = random_parts(rng, 4);
        const Signature s = sig.compute(
            builder8().build(parts, Channel::Relation, Spread::Exact));
        const Signature rs = sig.compute(
            builder8().build(transformed(parts, random_rotation(rng)),
                             Channel::Relation, Spread::Exact));
        const Signature o = sig.compute(
            builder8().build(others, Channel::Relation, Spread::Exact));
        same += harmonic_distance(s, rs);
        different += harmonic_distance(s, o);
        EXPECT_NEAR(s.harmonics[0], rs.harmonics[0], 0.02 * s.harmonics[0]);
    }
    EXPECT_LT(same, 0.2 * different);
}

TEST(Signature, RejectsMismatchedSignatures)
{
    const SignatureBuilder sig(builder8());
    Xoshiro256StarStar rng(15);
    const auto parts = random_parts(rng, 2);
    const Signature e =
        sig.compute(builder8().build(parts, Channel::Relation, Spread::Exact));
    const Signature g =
        sig.compute(builder8().build(parts, Channel::Relation, Spread::Graph));
    EXPECT_THROW((void)similarity_upper_bound(e, g), InputError);
    EXPECT_THROW((void)sig.compute(
                     builder4().build(parts, Channel::Relation, Spread::Exact)),
                 InputError);
}

}  // namespace
}  // namespace salient::retrieval
