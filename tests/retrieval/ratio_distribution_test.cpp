// SPDX-License-Identifier: GPL-3.0-or-later
// Tests of retrieval/ratio_distribution.h: a hand-computed path graph, the
// known answer of a sphere (geodesic over chord is arc over chord, so at
// most pi/2), a folded shape above a straight one, invariance to scale and
// rotation, independence of the thread count, and bad input.
#include "salient/retrieval/ratio_distribution.h"

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "salient/core/error.h"
#include "salient/mesh/topology.h"
#include "salient/retrieval/mu_distribution.h"
#include "salient/salience/protrusion.h"
#include "salient/shapes/shapes.h"

namespace salient::retrieval {
namespace {

RatioDistribution of_mesh(const mesh::TriangleMesh& m)
{
    const mesh::Topology topo = mesh::build_topology(m);
    const mesh::DualGraph dual = mesh::build_dual_graph(m, topo);
    const salience::ProtrusionResult p = salience::compute_protrusion(dual);
    return compute_ratio_distribution(dual, p.base_faces, p.patch_areas);
}

// The share of the weight at ratios of at least x.
double tail(const RatioDistribution& d, double x)
{
    const double width =
        (d.options.range - 1.0) / static_cast<double>(d.pdf.size());
    double t = 0.0;
    for (std::size_t i = 0; i < d.pdf.size(); ++i)
        if (1.0 + static_cast<double>(i) * width >= x)
            t += d.pdf[i];
    return t;
}

// The mean ratio of a distribution (bin centres).
double mean_ratio(const RatioDistribution& d)
{
    const double width =
        (d.options.range - 1.0) / static_cast<double>(d.pdf.size());
    double m = 0.0;
    for (std::size_t i = 0; i < d.pdf.size(); ++i)
        m += d.pdf[i] * (1.0 + (static_cast<double>(i) + 0.5) * width);
    return m;
}

TEST(RatioDistribution, StripOfTrianglesHasTheRatiosOfItsZigZag)
{
    // a strip of 4 triangles along x: dual paths zig-zag between centroids
    mesh::TriangleMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0},
                   {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
    m.faces = {{VertexId(0), VertexId(1), VertexId(4)},
               {VertexId(0), VertexId(4), VertexId(3)},
               {VertexId(1), VertexId(2), VertexId(5)},
               {VertexId(1), VertexId(5), VertexId(4)}};
    const mesh::DualGraph dual =
        mesh::build_dual_graph(m, mesh::build_topology(m));
    const std::vector<FaceId> sources = {FaceId(0)};
    const std::vector<double> weights = {1.0};
    const RatioDistribution d = compute_ratio_distribution(
        dual, sources, weights, {.bins = 1000, .range = 4.0});
    // the expected ratio of each reached face, from the graph itself
    const mesh::GeodesicSolver solver(dual.graph());
    const std::vector<double> g = solver.distances_from(0);
    std::vector<double> expected(1000, 0.0);
    double total = 0.0;
    for (std::uint32_t f = 1; f < 4; ++f)
    {
        const double straight =
            (dual.centroids()[f] - dual.centroids()[0]).norm();
        const double r = g[f] / straight;
        EXPECT_GE(r, 1.0);
        expected[static_cast<std::size_t>((r - 1.0) / 3.0 * 1000.0)] +=
            dual.areas()[f];
        total += dual.areas()[f];
    }
    for (std::size_t i = 0; i < expected.size(); ++i)
        EXPECT_NEAR(d.pdf[i], expected[i] / total, 1e-12) << "bin " << i;
    EXPECT_EQ(d.overflow_fraction, 0.0);
}

TEST(RatioDistribution, SphereRatiosAreArcsOverChords)
{
    // arc / chord = t / (2 sin(t / 2)) is at most pi / 2 on a sphere, and
    // its mean over uniform pairs is pi - 2 = 1.14; the dual graph's
    // zig-zag between centroids lengthens every path (measured 1.41 at
    // 5120 faces, 24 % more), which the bounds below allow
    const RatioDistribution d = of_mesh(shapes::icosphere(4).mesh);
    double sum = 0.0;
    for (const double v : d.pdf)
        sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_EQ(tail(d, 1.3 * M_PI / 2.0), 0.0);
    EXPECT_GT(mean_ratio(d), M_PI - 2.0);
    EXPECT_LT(mean_ratio(d), 1.3 * (M_PI - 2.0));
}

TEST(RatioDistribution, LimbsSideBySideDetourMoreThanSpreadOnes)
{
    // four limbs spread out (109 degrees apart) against four gathered 55
    // degrees apart on one side: the gathered tips are near in space but
    // as far apart on the surface, so their ratios are higher
    shapes::StarOptions o;
    o.limb_count = 4;
    o.resolution = {.target_faces = 4000};
    const RatioDistribution spread = of_mesh(shapes::star(o).mesh);
    const double c = std::cos(55.0 * M_PI / 180.0 / std::sqrt(2.0));
    const double s = std::sqrt(1.0 - c * c) / std::sqrt(2.0);
    o.limb_directions = {{s, s, c}, {-s, s, c}, {-s, -s, c}, {s, -s, c}};
    const RatioDistribution gathered = of_mesh(shapes::star(o).mesh);
    // measured: 2.7 % of the weight at 1.8 or more against 0.4 %
    EXPECT_GT(tail(gathered, 1.8), 3.0 * tail(spread, 1.8));
    EXPECT_GT(tail(gathered, 2.0), 3.0 * tail(spread, 2.0));
    EXPECT_LT(pdf_similarity(spread.pdf, gathered.pdf), 0.95);
}

TEST(RatioDistribution, InvariantToScaleRotationAndThreads)
{
    shapes::StarOptions o;
    o.limb_count = 3;
    o.resolution = {.target_faces = 3000};
    const mesh::TriangleMesh m = shapes::star(o).mesh;
    const RatioDistribution a = of_mesh(m);
    mesh::TriangleMesh scaled = m;
    for (Eigen::Vector3d& p : scaled.positions)
        p *= 8.0;  // a power of two: every length scales exactly
    EXPECT_EQ(a.pdf, of_mesh(scaled).pdf);
    mesh::TriangleMesh turned = m;
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -1.0, 0.4).normalized())
            .toRotationMatrix();
    for (Eigen::Vector3d& p : turned.positions)
        p = r * p;
    // not bit for bit: rounding can move eq. (2.2)'s base seeds
    EXPECT_GT(pdf_similarity(a.pdf, of_mesh(turned).pdf), 0.97);
    {
        const tbb::global_control one(
            tbb::global_control::max_allowed_parallelism, 1);
        EXPECT_EQ(a.pdf, of_mesh(m).pdf);
    }
}

TEST(RatioDistribution, RejectsBadInput)
{
    const mesh::TriangleMesh m = shapes::icosphere(1).mesh;
    const mesh::DualGraph dual =
        mesh::build_dual_graph(m, mesh::build_topology(m));
    const std::vector<FaceId> one = {FaceId(0)};
    const std::vector<double> w = {1.0};
    EXPECT_THROW((void)compute_ratio_distribution(dual, {}, {}), InputError);
    EXPECT_THROW((void)compute_ratio_distribution(dual, one, {}), InputError);
    EXPECT_THROW((void)compute_ratio_distribution(
                     dual, std::vector<FaceId>{FaceId(80)}, w),
                 InputError);
    EXPECT_THROW(
        (void)compute_ratio_distribution(dual, one, std::vector<double>{-1.0}),
        InputError);
    EXPECT_THROW(
        (void)compute_ratio_distribution(
            dual, one,
            std::vector<double>{std::numeric_limits<double>::quiet_NaN()}),
        InputError);
    EXPECT_THROW(
        (void)compute_ratio_distribution(dual, one, std::vector<double>{0.0}),
        InputError);
    EXPECT_THROW((void)compute_ratio_distribution(dual, one, w,
                                                  {.bins = 0, .range = 4.0}),
                 InvalidOptions);
    EXPECT_THROW((void)compute_ratio_distribution(dual, one, w,
                                                  {.bins = 8, .range = 1.0}),
                 InvalidOptions);
}

}  // namespace
}  // namespace salient::retrieval
