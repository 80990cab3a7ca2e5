// SPDX-License-Identifier: GPL-3.0-or-later
// Tests of retrieval/overlap_bound.h: the single-part overlap bounds never
// fall below eq. (3.4) for any table, are exact for parts that do not
// share facets, and the search through them is the table search, bit for
// bit. n = 3 and 4 keep the tables cheap under the sanitizers.
#include "salient/retrieval/overlap_bound.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "salient/core/error.h"
#include "salient/retrieval/synthetic.h"

namespace salient::retrieval {
namespace {

const DescriptorBuilder& builder_for(int n, Overlap overlap)
{
    static const DescriptorBuilder b3({.frequency = 3});
    static const DescriptorBuilder b4({.frequency = 4});
    static const DescriptorBuilder b4_sum(
        {.frequency = 4, .overlap = Overlap::Sum});
    if (n == 3)
        return b3;
    return overlap == Overlap::Sum ? b4_sum : b4;
}

const CorrespondenceTables& tables_for(int n)
{
    static const CorrespondenceTables t3(builder_for(3, Overlap::Max).sphere());
    static const CorrespondenceTables t4(builder_for(4, Overlap::Max).sphere());
    return n == 3 ? t3 : t4;
}

// Dist of every key (table, then its mirror image), summed as the search
// sums it.
std::vector<double> every_dist(const CorrespondenceTables& t,
                               const Descriptor& a, const Descriptor& b,
                               Mirroring mirroring)
{
    std::vector<double> out;
    for (const bool mirrored : {false, true})
    {
        if (mirrored && mirroring == Mirroring::Exclude)
            break;
        for (std::size_t r = 0; r < t.rotation_count(); ++r)
            out.push_back(table_dist(t, a, b, r, mirrored));
    }
    return out;
}

struct Case
{
    int n;
    Overlap overlap;
    Channel channel;
    int levels;
};

std::string name(const Case& c, int trial)
{
    return "n " + std::to_string(c.n) +
           (c.overlap == Overlap::Sum ? " sum" : " max") + " " +
           std::string(to_string(c.channel)) + " levels " +
           std::to_string(c.levels) + " trial " + std::to_string(trial);
}

constexpr Case kCases[] = {
    {3, Overlap::Max, Channel::Relation, 1},
    {3, Overlap::Max, Channel::Protrusion, 1},
    {3, Overlap::Max, Channel::RelativeSize, 4},
    {4, Overlap::Max, Channel::BoundaryStrength, 3},
    {4, Overlap::Sum, Channel::Relation, 1},
    {4, Overlap::Sum, Channel::Protrusion, 2},
};

// A graph-spread descriptor of 1 to 8 random parts.
Descriptor random_graph(const DescriptorBuilder& builder,
                        Xoshiro256StarStar& rng, Channel channel)
{
    return builder.build(random_sphere_parts(rng, 1 + rng.next() % 8), channel,
                         Spread::Graph);
}

TEST(TableOverlapBound, NoTableScoresAboveItsBound)
{
    Xoshiro256StarStar rng(41);
    for (const Case& c : kCases)
    {
        const DescriptorBuilder& builder = builder_for(c.n, c.overlap);
        const CorrespondenceTables& t = tables_for(c.n);
        for (int trial = 0; trial < 3; ++trial)
        {
            const std::string what = name(c, trial);
            const Descriptor a = random_graph(builder, rng, c.channel);
            const Descriptor b = random_graph(builder, rng, c.channel);
            const Mirroring mir =
                trial % 2 == 0 ? Mirroring::Include : Mirroring::Exclude;
            const TableOverlapBound bound(t, builder, a, mir, c.levels);
            const std::vector<double> dist = every_dist(t, a, b, mir);
            ASSERT_EQ(dist.size(), bound.key_count()) << what;
            const double best = *std::max_element(dist.begin(), dist.end());
            EXPECT_GE(bound.upper_bound(b.facets, b.weights), best) << what;
            // at any floor, every key reaching it is listed
            std::vector<double> sorted = dist;
            std::sort(sorted.begin(), sorted.end());
            for (const double q : {0.0, 0.5, 0.9, 0.99, 1.0})
            {
                const double floor = sorted[static_cast<std::size_t>(
                    q * static_cast<double>(sorted.size() - 1))];
                std::vector<std::uint32_t> keys;
                bound.reaching_keys(b.facets, b.weights, floor, keys);
                EXPECT_TRUE(std::is_sorted(keys.begin(), keys.end())) << what;
                std::size_t reaching = 0;
                for (std::uint32_t k = 0; k < dist.size(); ++k)
                {
                    if (dist[k] >= floor)
                    {
                        ++reaching;
                        EXPECT_TRUE(
                            std::binary_search(keys.begin(), keys.end(), k))
                            << what << " key " << k << " dist " << dist[k]
                            << " floor " << floor;
                    }
                }
                EXPECT_GE(keys.size(), reaching) << what;
                EXPECT_EQ(bound.may_reach(b.facets, b.weights, floor),
                          !keys.empty())
                    << what;
            }
            // above the largest bound nothing reaches, and at it a key
            // does (the branch and bound finds the largest key's bound)
            const double top = bound.upper_bound(b.facets, b.weights);
            EXPECT_FALSE(
                bound.may_reach(b.facets, b.weights, top * 1.001 + 1e-9))
                << what;
            EXPECT_TRUE(bound.may_reach(b.facets, b.weights, top)) << what;
            // with a cap: the maximum itself at or below the cap, else a
            // value between the cap and the maximum
            EXPECT_EQ(bound.upper_bound(b.facets, b.weights, top), top) << what;
            EXPECT_EQ(bound.upper_bound(b.facets, b.weights, 2.0 * top + 1.0),
                      top)
                << what;
            for (const double f : {0.0, 0.3, 0.9})
            {
                const double got =
                    bound.upper_bound(b.facets, b.weights, f * top);
                EXPECT_GE(got, f * top) << what;
                EXPECT_LE(got, top) << what;
            }
        }
    }
}

TEST(TableOverlapBound, ExactWhenThePartsShareNoFacet)
{
    // two parts at opposite poles: their neighbourhoods (0.5 rad) are
    // disjoint, so the union bound loses nothing on any table
    const DescriptorBuilder& builder = builder_for(4, Overlap::Max);
    const CorrespondenceTables& t = tables_for(4);
    Xoshiro256StarStar rng(42);
    for (int trial = 0; trial < 3; ++trial)
    {
        const Eigen::Vector3d d = random_direction(rng);
        std::vector<SpherePart> parts = random_sphere_parts(rng, 2, 0.3);
        parts[0].representative = d;
        parts[1].representative = -d;
        const Descriptor b =
            builder.build(parts, Channel::Protrusion, Spread::Graph);
        const Descriptor a = builder.build(random_sphere_parts(rng, 5, 0.3),
                                           Channel::Protrusion, Spread::Graph);
        // the bound rounds values up to the next of its 8 levels: B's
        // values rounded up to 1/8 steps are the truth
        for (const Descriptor* query : {&a, &b})
        {
            const TableOverlapBound bound(t, builder, *query,
                                          Mirroring::Include, 8);
            Descriptor rounded = b;
            for (double& w : rounded.weights)
                w = std::ceil(w * 8.0) / 8.0;
            rounded = builder.build(
                [&] {
                    std::vector<SpherePart> p = parts;
                    for (std::size_t i = 0; i < p.size(); ++i)
                        p[i].protrusion = rounded.weights[i];
                    return p;
                }(),
                Channel::Protrusion, Spread::Graph);
            const std::vector<double> dist =
                every_dist(t, *query, rounded, Mirroring::Include);
            const double best = *std::max_element(dist.begin(), dist.end());
            const double got = bound.upper_bound(b.facets, b.weights);
            EXPECT_GE(got, best) << "trial " << trial;
            EXPECT_LE(got, best * (1.0 + 1e-4) + 1e-9) << "trial " << trial;
        }
    }
}

TEST(TableOverlapBound, SearchIsTheTableSearch)
{
    Xoshiro256StarStar rng(43);
    for (const Case& c : kCases)
    {
        const DescriptorBuilder& builder = builder_for(c.n, c.overlap);
        const CorrespondenceTables& t = tables_for(c.n);
        for (int trial = 0; trial < 3; ++trial)
        {
            const std::string what = name(c, trial);
            const Descriptor a = random_graph(builder, rng, c.channel);
            // B: another shape, or A itself (many tables tie on a shape's
            // symmetric parts)
            const Descriptor b =
                trial == 2 ? a : random_graph(builder, rng, c.channel);
            for (const Mirroring mir : {Mirroring::Exclude, Mirroring::Include})
            {
                const TableOverlapBound bound(t, builder, a, mir, c.levels);
                const double score =
                    table_similarity(t, a, b, {.mirroring = mir}).score;
                for (const double f : {0.0, 0.3, 0.8, 0.999, 1.0, 1.001})
                {
                    const double floor = f * score;
                    const SimilarityResult want = table_similarity(
                        t, a, b, {.mirroring = mir, .score_floor = floor});
                    const SimilarityResult got = bound.search(b, floor);
                    EXPECT_EQ(got.is_below_floor, want.is_below_floor)
                        << what << " f " << f;
                    EXPECT_EQ(got.score, want.score) << what << " f " << f;
                    EXPECT_EQ(got.is_mirrored, want.is_mirrored)
                        << what << " f " << f;
                    EXPECT_EQ(got.rotation, want.rotation)
                        << what << " f " << f;
                    EXPECT_EQ(got.evaluations, want.evaluations) << what;
                    EXPECT_EQ(got.mass_a, want.mass_a) << what;
                    EXPECT_EQ(got.mass_b, want.mass_b) << what;
                    EXPECT_EQ(got.normalized(), want.normalized()) << what;
                    // with the reaching keys given: the same result
                    std::vector<std::uint32_t> keys;
                    bound.reaching_keys(b.facets, b.weights, floor, keys);
                    const SimilarityResult given = bound.search(b, floor, keys);
                    EXPECT_EQ(given.score, got.score) << what << " f " << f;
                    EXPECT_EQ(given.rotation, got.rotation) << what;
                    EXPECT_EQ(given.is_mirrored, got.is_mirrored) << what;
                    EXPECT_EQ(given.is_below_floor, got.is_below_floor) << what;
                    EXPECT_EQ(given.pruned_evaluations, got.pruned_evaluations)
                        << what;
                }
            }
        }
    }
}

TEST(TableOverlapBound, RulesOutMostTablesAtAHighFloor)
{
    // the point of the bound: at 90 % of the best score, only a few of
    // the tables of two random shapes remain to be summed
    const DescriptorBuilder& builder = builder_for(4, Overlap::Max);
    const CorrespondenceTables& t = tables_for(4);
    Xoshiro256StarStar rng(44);
    std::size_t kept = 0;
    std::size_t total = 0;
    for (int trial = 0; trial < 6; ++trial)
    {
        const Descriptor a = builder.build(random_sphere_parts(rng, 4),
                                           Channel::Relation, Spread::Graph);
        const Descriptor b = builder.build(random_sphere_parts(rng, 4),
                                           Channel::Relation, Spread::Graph);
        const TableOverlapBound bound(t, builder, a, Mirroring::Include);
        const double score =
            table_similarity(t, a, b, {.mirroring = Mirroring::Include}).score;
        const SimilarityResult r = bound.search(b, 0.9 * score);
        kept += r.evaluations - r.pruned_evaluations;
        total += r.evaluations;
    }
    EXPECT_LT(static_cast<double>(kept), 0.1 * static_cast<double>(total));
}

TEST(TableOverlapBound, RejectsBadArguments)
{
    const DescriptorBuilder& builder = builder_for(3, Overlap::Max);
    const CorrespondenceTables& t = tables_for(3);
    Xoshiro256StarStar rng(45);
    const std::vector<SpherePart> parts = random_sphere_parts(rng, 3);
    const Descriptor a = builder.build(parts, Channel::Relation, Spread::Graph);
    EXPECT_THROW(TableOverlapBound(t, builder, a, Mirroring::Include, 0),
                 InvalidOptions);
    EXPECT_THROW(TableOverlapBound(t, builder, a, Mirroring::Include,
                                   kMaxOverlapLevels + 1),
                 InvalidOptions);
    EXPECT_THROW(
        TableOverlapBound(
            t, builder, builder.build(parts, Channel::Relation, Spread::Exact),
            Mirroring::Include),
        InputError);
    // a descriptor of another tessellation
    const Descriptor other =
        builder_for(4, Overlap::Max)
            .build(parts, Channel::Relation, Spread::Graph);
    EXPECT_THROW(TableOverlapBound(t, builder, other, Mirroring::Include),
                 InputError);
    const TableOverlapBound bound(t, builder, a, Mirroring::Include);
    EXPECT_THROW(
        (void)bound.search(
            builder.build(parts, Channel::Protrusion, Spread::Graph), 0.5),
        InputError);
    EXPECT_THROW(
        (void)bound.search(a, std::numeric_limits<double>::quiet_NaN()),
        InvalidOptions);
    const std::vector<std::uint32_t> facets{0, 1};
    const std::vector<double> values{0.5};
    EXPECT_THROW((void)bound.upper_bound(facets, values), InputError);
    const std::vector<double> too_big{0.5, 1.5};
    EXPECT_THROW((void)bound.upper_bound(facets, too_big), InputError);
}

}  // namespace
}  // namespace salient::retrieval
