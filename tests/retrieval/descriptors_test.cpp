// SPDX-License-Identifier: GPL-3.0-or-later
// Tests of retrieval/descriptors.h: eq. (3.1) for one part in both spreads
// against brute force (the Dijkstra neighbourhood, the exact great-circle
// profile), the channels and V^re = 1, max and sum overlap, the anchors,
// continuity of the exact spread in the position, equivariance under a
// symmetry of the tessellation, and bad input.
#include "salient/retrieval/descriptors.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "salient/core/error.h"
#include "salient/mesh/geodesics.h"
#include "salient/retrieval/d2.h"
#include "salient/retrieval/synthetic.h"

namespace salient::retrieval {
namespace {

double great_circle(const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

const DescriptorBuilder& default_builder()
{
    static const DescriptorBuilder builder;
    return builder;
}

SpherePart part_at(const Eigen::Vector3d& p, double pro = 0.5, double bs = 0.25,
                   double rs = 0.125)
{
    return {.representative = p,
            .centroid = std::nullopt,
            .protrusion = pro,
            .boundary_strength = bs,
            .relative_size = rs};
}

TEST(Descriptors, GraphSpreadIsEquation31OverTheDijkstraNeighbourhood)
{
    const DescriptorBuilder& b = default_builder();
    const Icosphere& s = b.sphere();
    const mesh::GeodesicSolver solver(s.graph());
    Xoshiro256StarStar rng(3);
    for (int trial = 0; trial < 5; ++trial)
    {
        const Eigen::Vector3d p = random_direction(rng);
        const std::vector<SpherePart> parts{part_at(p, 0.8)};
        const Descriptor d = b.build(parts, Channel::Protrusion, Spread::Graph);
        const std::uint32_t fi = s.locate(p);
        ASSERT_EQ(d.facets.size(), 1U);
        EXPECT_EQ(d.facets[0], fi);
        // brute force: Dijkstra distances, dist_max over the neighbourhood
        const std::vector<double> dist = solver.distances_from(fi);
        double dist_max = 0.0;
        for (const double x : dist)
        {
            if (x <= kDefaultSpreadRadius)
            {
                dist_max = std::max(dist_max, x);
            }
        }
        double mass = 0.0;
        for (std::uint32_t f = 0; f < s.facet_count(); ++f)
        {
            const double expected = dist[f] <= kDefaultSpreadRadius
                                        ? (1.0 - dist[f] / dist_max) * 0.8
                                        : 0.0;
            ASSERT_NEAR(d.values[f], expected, 1e-6) << "facet " << f;
            mass += static_cast<double>(d.values[f]);
        }
        EXPECT_NEAR(d.mass, mass, 1e-9);
        EXPECT_FLOAT_EQ(d.values[fi], 0.8F);
        // the neighbourhood is a few dozen facets at n = 8, r = 0.5
        EXPECT_GE(b.neighborhood(fi).size(), 40U);
        EXPECT_LT(b.neighborhood(fi).size(), 120U);
    }
}

TEST(Descriptors, ExactSpreadIsTheGreatCircleProfile)
{
    const DescriptorBuilder& b = default_builder();
    const Icosphere& s = b.sphere();
    Xoshiro256StarStar rng(4);
    for (int trial = 0; trial < 20; ++trial)
    {
        const Eigen::Vector3d p = random_direction(rng);
        const std::vector<SpherePart> parts{part_at(p)};
        const Descriptor d =
            b.build(parts, Channel::BoundaryStrength, Spread::Exact);
        for (std::uint32_t f = 0; f < s.facet_count(); ++f)
        {
            const double dist = great_circle(p, s.centres()[f]);
            const double expected =
                dist < kDefaultSpreadRadius
                    ? (1.0 - dist / kDefaultSpreadRadius) * 0.25
                    : 0.0;
            ASSERT_NEAR(d.values[f], expected, 1e-7) << "facet " << f;
        }
    }
}

TEST(Descriptors, RelationIsOneAndChannelsPickTheirValues)
{
    const DescriptorBuilder& b = default_builder();
    const Eigen::Vector3d p(0.3, -0.2, 0.9);
    const std::vector<SpherePart> parts{part_at(p, 0.5, 0.25, 0.125)};
    const auto all = b.build_all(parts, Spread::Graph);
    const std::uint32_t f = b.sphere().locate(p);
    EXPECT_FLOAT_EQ(all[0].values[f], 1.0F);
    EXPECT_FLOAT_EQ(all[1].values[f], 0.5F);
    EXPECT_FLOAT_EQ(all[2].values[f], 0.25F);
    EXPECT_FLOAT_EQ(all[3].values[f], 0.125F);
    for (std::size_t k = 0; k < kChannelCount; ++k)
    {
        EXPECT_EQ(all[k].channel, kChannels[k]);
        EXPECT_EQ(all[k].mode, Spread::Graph);
    }
    // same shape of spread: every channel is V^k times the relation one
    for (std::size_t t = 0; t < b.facet_count(); ++t)
    {
        EXPECT_NEAR(all[1].values[t], 0.5F * all[0].values[t], 1e-7);
    }
    EXPECT_EQ(to_string(Channel::BoundaryStrength), "boundary-strength");
}

TEST(Descriptors, OverlapMaxKeepsOnePartSumAddsThem)
{
    const Eigen::Vector3d p(0.0, 0.6, 0.8);
    const std::vector<SpherePart> one{part_at(p)};
    const std::vector<SpherePart> two{part_at(p), part_at(p)};
    const DescriptorBuilder& max_builder = default_builder();
    const DescriptorBuilder sum_builder({.overlap = Overlap::Sum});
    for (const Spread mode : {Spread::Graph, Spread::Exact})
    {
        const Descriptor m1 = max_builder.build(one, Channel::Relation, mode);
        const Descriptor m2 = max_builder.build(two, Channel::Relation, mode);
        const Descriptor s1 = sum_builder.build(one, Channel::Relation, mode);
        const Descriptor s2 = sum_builder.build(two, Channel::Relation, mode);
        EXPECT_EQ(m1.values, m2.values);
        EXPECT_EQ(m1.values, s1.values);
        for (std::size_t f = 0; f < m1.values.size(); ++f)
        {
            EXPECT_FLOAT_EQ(s2.values[f], 2.0F * s1.values[f]);
        }
        EXPECT_NEAR(s2.mass, 2.0 * m1.mass, 1e-5);
    }
}

TEST(Descriptors, AnchorChoosesThePosition)
{
    const DescriptorBuilder& b = default_builder();
    SpherePart part = part_at(Eigen::Vector3d::UnitZ());
    part.centroid = Eigen::Vector3d(1.0, 0.0, 0.0);
    const std::vector<SpherePart> parts{part};
    const Descriptor rep = b.build(parts, Channel::Relation, Spread::Exact);
    const Descriptor cen =
        b.build(parts, Channel::Relation, Spread::Exact, PartAnchor::Centroid);
    EXPECT_EQ(rep.facets[0], b.sphere().locate(Eigen::Vector3d::UnitZ()));
    EXPECT_EQ(cen.facets[0], b.sphere().locate(Eigen::Vector3d::UnitX()));
    EXPECT_TRUE(cen.positions[0].isApprox(Eigen::Vector3d::UnitX()));
    // positions need not be unit
    const std::vector<SpherePart> scaled{part_at(Eigen::Vector3d(0, 0, 7))};
    EXPECT_EQ(b.build(scaled, Channel::Relation, Spread::Exact).values,
              rep.values);
}

TEST(Descriptors, ExactSpreadIsContinuousInThePosition)
{
    // |phi(p) - phi(p')| <= V d(p, p') / r on every facet
    const DescriptorBuilder& b = default_builder();
    Xoshiro256StarStar rng(8);
    for (int trial = 0; trial < 20; ++trial)
    {
        const Eigen::Vector3d p = random_direction(rng);
        const Eigen::Vector3d axis = random_direction(rng);
        const double step = 1e-3;
        const Eigen::Vector3d q = Eigen::AngleAxisd(step, axis) * p;
        const double moved = great_circle(p, q);
        const Descriptor dp = b.build(std::vector<SpherePart>{part_at(p)},
                                      Channel::Relation, Spread::Exact);
        const Descriptor dq = b.build(std::vector<SpherePart>{part_at(q)},
                                      Channel::Relation, Spread::Exact);
        for (std::size_t f = 0; f < dp.values.size(); ++f)
        {
            ASSERT_LE(std::abs(dp.values[f] - dq.values[f]),
                      moved / kDefaultSpreadRadius + 1e-6);
        }
    }
}

TEST(Descriptors, CommuteWithASymmetryOfTheTessellation)
{
    // a fifth of a turn about an icosahedron vertex maps the icosphere onto
    // itself; rotating the parts permutes both spreads the same way
    const DescriptorBuilder& b = default_builder();
    const Icosphere& s = b.sphere();
    const Eigen::Vector3d axis = s.mesh().positions[0];
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(2.0 * std::numbers::pi / 5.0, axis)
            .toRotationMatrix();
    std::vector<std::uint32_t> image(s.facet_count());
    for (std::uint32_t f = 0; f < s.facet_count(); ++f)
    {
        image[f] = s.locate(r * s.centres()[f]);
        ASSERT_LT(great_circle(r * s.centres()[f], s.centres()[image[f]]),
                  1e-9);
    }
    Xoshiro256StarStar rng(9);
    std::vector<SpherePart> parts;
    std::vector<SpherePart> turned;
    for (int i = 0; i < 4; ++i)
    {
        const Eigen::Vector3d p = random_direction(rng);
        parts.push_back(part_at(p, 0.2 * (i + 1)));
        turned.push_back(part_at(r * p, 0.2 * (i + 1)));
    }
    for (const Spread mode : {Spread::Graph, Spread::Exact})
    {
        const Descriptor d = b.build(parts, Channel::Protrusion, mode);
        const Descriptor e = b.build(turned, Channel::Protrusion, mode);
        for (std::uint32_t f = 0; f < s.facet_count(); ++f)
        {
            ASSERT_NEAR(e.values[image[f]], d.values[f], 1e-6) << "facet " << f;
        }
    }
}

TEST(Descriptors, ExactCandidatesHoldEveryReachableFacet)
{
    const DescriptorBuilder& b = default_builder();
    const Icosphere& s = b.sphere();
    Xoshiro256StarStar rng(10);
    for (int trial = 0; trial < 200; ++trial)
    {
        const Eigen::Vector3d p = random_direction(rng);
        const auto cand = b.exact_candidates(s.locate(p));
        for (std::uint32_t t = 0; t < s.facet_count(); ++t)
        {
            if (great_circle(p, s.centres()[t]) < kDefaultSpreadRadius)
            {
                ASSERT_NE(std::find(cand.begin(), cand.end(), t), cand.end());
            }
        }
    }
}

TEST(Descriptors, EmptyShapeHasNoMass)
{
    const Descriptor d =
        default_builder().build({}, Channel::Relation, Spread::Exact);
    EXPECT_EQ(d.mass, 0.0);
    EXPECT_EQ(d.part_count(), 0U);
    EXPECT_EQ(d.values.size(), 1280U);
}

TEST(Descriptors, TinyRadiusPutsThePartOnItsFacet)
{
    const DescriptorBuilder b({.frequency = 4, .radius_rad = 1e-3});
    const Eigen::Vector3d p(0.1, 0.2, 0.97);
    const Descriptor d = b.build(std::vector<SpherePart>{part_at(p)},
                                 Channel::Relation, Spread::Graph);
    EXPECT_FLOAT_EQ(d.values[b.sphere().locate(p)], 1.0F);
    EXPECT_FLOAT_EQ(static_cast<float>(d.mass), 1.0F);
}

TEST(Descriptors, RejectsBadInput)
{
    const DescriptorBuilder& b = default_builder();
    const Eigen::Vector3d p = Eigen::Vector3d::UnitZ();
    const auto expect_message = [&](const std::vector<SpherePart>& parts,
                                    const std::string& text,
                                    PartAnchor anchor) {
        try
        {
            (void)b.build(parts, Channel::Relation, Spread::Exact, anchor);
            FAIL() << "expected InputError containing " << text;
        }
        catch (const InputError& e)
        {
            EXPECT_NE(std::string(e.what()).find(text), std::string::npos)
                << e.what();
        }
    };
    expect_message({part_at(p), part_at(Eigen::Vector3d::Zero())},
                   "part 1: representative", PartAnchor::Representative);
    expect_message({part_at(Eigen::Vector3d(std::nan(""), 0, 1))},
                   "part 0: representative", PartAnchor::Representative);
    expect_message({part_at(p, 1.5)}, "part 0: protrusion = 1.5",
                   PartAnchor::Representative);
    expect_message({part_at(p, 0.5, -0.1)}, "part 0: boundary strength",
                   PartAnchor::Representative);
    expect_message({part_at(p)}, "part 0 has no centroid",
                   PartAnchor::Centroid);
    EXPECT_THROW(DescriptorBuilder({.frequency = 0}), InvalidOptions);
    EXPECT_THROW(DescriptorBuilder({.radius_rad = 0.0}), InvalidOptions);
    EXPECT_THROW(DescriptorBuilder({.radius_rad = 4.0}), InvalidOptions);
    EXPECT_THROW(DescriptorBuilder({.radius_rad = std::nan("")}),
                 InvalidOptions);
    const std::vector<Eigen::Vector3d> positions{p};
    const std::vector<double> weights{0.5, 0.5};
    EXPECT_THROW((void)b.build_weighted(positions, weights, Channel::Relation,
                                        Spread::Exact),
                 InputError);
}

TEST(SyntheticParts, DrawsAreUniformAndInRange)
{
    Xoshiro256StarStar rng(5);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    constexpr int kDraws = 4000;
    for (int i = 0; i < kDraws; ++i)
    {
        const Eigen::Vector3d d = random_direction(rng);
        EXPECT_NEAR(d.norm(), 1.0, 1e-12);
        mean += d;
    }
    // the mean of n uniform directions has standard deviation 1/sqrt(3n)
    // per coordinate: 0.009 here
    EXPECT_LT((mean / kDraws).norm(), 0.05);
    for (int i = 0; i < 50; ++i)
    {
        const Eigen::Matrix3d r = random_rotation(rng);
        EXPECT_TRUE((r.transpose() * r).isIdentity(1e-12));
        EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    }
    const std::vector<SpherePart> parts = random_sphere_parts(rng, 200, 0.2);
    ASSERT_EQ(parts.size(), 200U);
    double lowest = 1.0;
    for (const SpherePart& p : parts)
    {
        for (const double v :
             {p.protrusion, p.boundary_strength, p.relative_size})
        {
            EXPECT_GE(v, 0.2);
            EXPECT_LT(v, 1.0);
            lowest = std::min(lowest, v);
        }
        EXPECT_FALSE(p.centroid.has_value());
    }
    EXPECT_LT(lowest, 0.25) << "values reach down to the minimum";
    EXPECT_TRUE(random_sphere_parts(rng, 0).empty());
    EXPECT_THROW((void)random_sphere_parts(rng, 3, 1.5), InvalidOptions);
    EXPECT_THROW((void)random_sphere_parts(rng, 3, std::nan("")),
                 InvalidOptions);
}

TEST(SyntheticParts, ASeedNamesASet)
{
    Xoshiro256StarStar a(77);
    Xoshiro256StarStar b(77);
    const std::vector<SpherePart> x = random_sphere_parts(a, 6);
    const std::vector<SpherePart> y = random_sphere_parts(b, 6);
    ASSERT_EQ(x.size(), y.size());
    for (std::size_t i = 0; i < x.size(); ++i)
    {
        EXPECT_EQ(x[i].representative, y[i].representative);
        EXPECT_EQ(x[i].protrusion, y[i].protrusion);
        EXPECT_EQ(x[i].relative_size, y[i].relative_size);
    }
}

}  // namespace
}  // namespace salient::retrieval
