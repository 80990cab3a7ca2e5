// SPDX-License-Identifier: GPL-3.0-or-later
// Tests of retrieval/icosphere.h: the counts of Fig. 3.7, unit and centred
// vertices, outward facets, solid angles summing to 4 pi, the facet dual
// graph (three counter-clockwise neighbours, great-circle costs), and exact
// point location (against a linear scan, on centres, vertices and edges,
// whatever the scale), plus bad input.
#include "salient/retrieval/icosphere.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "salient/core/error.h"
#include "salient/mesh/topology.h"
#include "salient/retrieval/d2.h"
#include "salient/retrieval/synthetic.h"

namespace salient::retrieval {
namespace {

double great_circle(const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

TEST(Icosphere, CountsFollowFigure37)
{
    for (int n = 1; n <= 8; ++n)
    {
        const Icosphere s(n);
        const auto nn = static_cast<std::size_t>(n * n);
        EXPECT_EQ(s.facet_count(), 20 * nn) << "n = " << n;
        EXPECT_EQ(s.vertex_count(), 10 * nn + 2) << "n = " << n;
        const mesh::Topology topo = mesh::build_topology(s.mesh());
        ASSERT_EQ(topo.components().size(), 1U);
        EXPECT_TRUE(topo.components()[0].is_closed);
        EXPECT_TRUE(topo.components()[0].is_manifold);
        EXPECT_TRUE(topo.components()[0].is_oriented);
        EXPECT_EQ(topo.components()[0].genus, std::optional<std::int64_t>(0));
    }
    EXPECT_EQ(Icosphere().frequency(), kDefaultFrequency);
    EXPECT_EQ(Icosphere().facet_count(), 1280U);
}

TEST(Icosphere, VerticesAreUnitAndCentred)
{
    const Icosphere s(5);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& v : s.mesh().positions)
    {
        EXPECT_NEAR(v.norm(), 1.0, 1e-15);
        sum += v;
    }
    EXPECT_LT(sum.norm() / static_cast<double>(s.vertex_count()), 1e-15);
    for (const Eigen::Vector3d& c : s.centres())
    {
        EXPECT_NEAR(c.norm(), 1.0, 1e-15);
    }
}

TEST(Icosphere, FacetsFaceOutwardAndTileTheSphere)
{
    for (const int n : {1, 3, 8})
    {
        const Icosphere s(n);
        double total = 0.0;
        double smallest = 1e9;
        double largest = 0.0;
        for (std::size_t f = 0; f < s.facet_count(); ++f)
        {
            const auto& t = s.mesh().faces[f];
            const Eigen::Vector3d& a = s.mesh().positions[t[0].value()];
            const Eigen::Vector3d& b = s.mesh().positions[t[1].value()];
            const Eigen::Vector3d& c = s.mesh().positions[t[2].value()];
            EXPECT_GT((b - a).cross(c - a).dot(a + b + c), 0.0)
                << "facet " << f;
            total += s.solid_angles()[f];
            smallest = std::min(smallest, s.solid_angles()[f]);
            largest = std::max(largest, s.solid_angles()[f]);
        }
        EXPECT_NEAR(total, 4.0 * std::numbers::pi, 1e-10) << "n = " << n;
        // the geodesic icosahedron is nearly uniform: largest / smallest
        // facet 1.74 at n = 8 (and below 1.9 up to n = 16)
        EXPECT_LT(largest / smallest, 1.75) << "n = " << n;
    }
}

TEST(Icosphere, DualGraphHasThreeCounterClockwiseNeighbours)
{
    const Icosphere s(4);
    const mesh::GraphView g = s.graph();
    ASSERT_EQ(g.node_count(), s.facet_count());
    ASSERT_EQ(g.arc_count(), 3 * s.facet_count());
    for (std::uint32_t f = 0; f < s.facet_count(); ++f)
    {
        const auto nbr = s.neighbors(f);
        const auto& t = s.mesh().faces[f];
        for (std::size_t k = 0; k < 3; ++k)
        {
            const std::uint32_t u = nbr[k];
            ASSERT_NE(u, f);
            // the neighbour across edge k holds corners k and k + 1
            const auto& tu = s.mesh().faces[u];
            const auto has = [&](VertexId v) {
                return std::find(tu.begin(), tu.end(), v) != tu.end();
            };
            EXPECT_TRUE(has(t[k]) && has(t[(k + 1) % 3])) << f << " " << k;
            // symmetric arcs with the great-circle cost between centres
            const auto back = s.neighbors(u);
            EXPECT_NE(std::find(back.begin(), back.end(), f), back.end());
            EXPECT_NEAR(g.weights[3 * f + k],
                        great_circle(s.centres()[f], s.centres()[u]), 1e-15);
        }
        EXPECT_GE(s.vertex_neighbors(f).size(), 9U);
        EXPECT_LE(s.vertex_neighbors(f).size(), 12U);
    }
}

TEST(Icosphere, FrequencyOneIsTheRegularIcosahedron)
{
    const Icosphere s(1);
    const double arc = s.graph().weights[0];
    for (const double w : s.graph().weights)
    {
        EXPECT_NEAR(w, arc, 1e-14);
    }
    // adjacent face centres of the icosahedron are 41.81 degrees apart
    EXPECT_NEAR(arc, std::acos(std::sqrt(5.0) / 3.0), 1e-14);
    for (std::uint32_t f = 0; f < 20; ++f)
    {
        EXPECT_EQ(s.vertex_neighbors(f).size(), 9U);
    }
}

TEST(Icosphere, LocateAgreesWithTheLinearScan)
{
    Xoshiro256StarStar rng(11);
    for (const int n : {1, 2, 7, 8})
    {
        const Icosphere s(n);
        for (int i = 0; i < 400; ++i)
        {
            const Eigen::Vector3d p = random_direction(rng);
            const std::uint32_t f = s.locate(p);
            ASSERT_EQ(f, s.locate_linear(p)) << "n = " << n << " sample " << i;
            EXPECT_LE(great_circle(p, s.centres()[f]),
                      s.circumradii()[f] + 1e-12);
        }
        for (std::uint32_t f = 0; f < s.facet_count(); ++f)
        {
            ASSERT_EQ(s.locate(s.centres()[f]), f);
        }
    }
}

TEST(Icosphere, LocateBreaksTiesBySmallestFacet)
{
    const Icosphere s(3);
    const mesh::Topology topo = mesh::build_topology(s.mesh());
    // a vertex lies exactly on the cones of all its facets
    for (std::uint32_t v = 0; v < s.vertex_count(); ++v)
    {
        std::uint32_t smallest = 0xffffffffU;
        for (const FaceId f : topo.vertex_faces(VertexId(v)))
        {
            smallest = std::min(smallest, f.value());
        }
        EXPECT_EQ(s.locate(s.mesh().positions[v]), smallest) << "vertex " << v;
    }
    // points on (or within rounding of) an edge: the exact scan decides
    for (std::uint32_t f = 0; f < s.facet_count(); ++f)
    {
        const auto& t = s.mesh().faces[f];
        for (std::size_t k = 0; k < 3; ++k)
        {
            const Eigen::Vector3d m =
                s.mesh().positions[t[k].value()] +
                s.mesh().positions[t[(k + 1) % 3].value()];
            EXPECT_EQ(s.locate(m), s.locate_linear(m));
        }
    }
}

TEST(Icosphere, LocateIgnoresTheLength)
{
    const Icosphere s(8);
    Xoshiro256StarStar rng(5);
    for (int i = 0; i < 500; ++i)
    {
        const Eigen::Vector3d p = random_direction(rng);
        const std::uint32_t f = s.locate(p);
        EXPECT_EQ(s.locate(1e-6 * p), f);
        EXPECT_EQ(s.locate(1e6 * p), f);
    }
}

TEST(Icosphere, RejectsBadInput)
{
    EXPECT_THROW(Icosphere(0), InvalidOptions);
    EXPECT_THROW(Icosphere(kMaxFrequency + 1), InvalidOptions);
    const Icosphere s(2);
    EXPECT_THROW((void)s.locate(Eigen::Vector3d::Zero()), InputError);
    EXPECT_THROW((void)s.locate(Eigen::Vector3d(std::nan(""), 0.0, 1.0)),
                 InputError);
    try
    {
        (void)s.locate(Eigen::Vector3d(0.0, 0.0, 0.0));
        FAIL() << "expected InputError";
    }
    catch (const InputError& e)
    {
        EXPECT_NE(std::string(e.what()).find("zero or not finite"),
                  std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace salient::retrieval
