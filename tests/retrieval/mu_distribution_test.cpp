// SPDX-License-Identifier: GPL-3.0-or-later
// Tests of retrieval/mu_distribution.h: a hand-computed histogram, the
// known answer of a sphere (mu is the same everywhere), invariance to
// scale and rotation, stars with K limbs nearer to K-limb stars than to
// K + 2, pdf_similarity, and bad input.
#include "salient/retrieval/mu_distribution.h"

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "salient/core/error.h"
#include "salient/mesh/dual_graph.h"
#include "salient/mesh/topology.h"
#include "salient/salience/protrusion.h"
#include "salient/shapes/shapes.h"

namespace salient::retrieval {
namespace {

MuDistribution of_mesh(const mesh::TriangleMesh& m)
{
    const mesh::Topology topo = mesh::build_topology(m);
    const mesh::DualGraph dual = mesh::build_dual_graph(m, topo);
    const salience::ProtrusionResult p = salience::compute_protrusion(dual);
    return compute_mu_distribution(p.mu, dual.areas());
}

mesh::TriangleMesh star(int limbs, std::size_t faces)
{
    shapes::StarOptions o;
    o.limb_count = limbs;
    o.resolution = {.target_faces = faces};
    return shapes::star(o).mesh;
}

TEST(MuDistribution, HistogramsByAreaInUnitsOfTheMean)
{
    // mean = (1 * 1 + 3 * 1 + 2 * 2) / 4 = 2: values 0.5, 1.5, 1 of it
    const std::vector<double> mu = {1.0, 3.0, 2.0, 7.0};
    const std::vector<double> area = {1.0, 1.0, 2.0, 0.0};
    const MuDistribution d =
        compute_mu_distribution(mu, area, {.bins = 3, .range = 3.0});
    EXPECT_DOUBLE_EQ(d.mean, 2.0);
    ASSERT_EQ(d.pdf.size(), 3U);
    EXPECT_DOUBLE_EQ(d.pdf[0], 0.25);  // 0.5
    EXPECT_DOUBLE_EQ(d.pdf[1], 0.75);  // 1.5 and 1 (the face of no area
                                       // at 3.5 adds nothing)
    EXPECT_DOUBLE_EQ(d.pdf[2], 0.0);
    EXPECT_EQ(d.overflow_fraction, 0.0);
    // beyond the range: into the last bin, counted as overflow
    const MuDistribution narrow =
        compute_mu_distribution(mu, area, {.bins = 2, .range = 1.0});
    EXPECT_DOUBLE_EQ(narrow.pdf[0], 0.0);  // [0, 0.5): nothing
    EXPECT_DOUBLE_EQ(narrow.pdf[1], 1.0);  // 0.5, and 1 and 1.5 beyond
    EXPECT_DOUBLE_EQ(narrow.overflow_fraction, 0.75);
    // mu 0 everywhere (isolated faces): all in bin 0
    const MuDistribution flat = compute_mu_distribution(
        std::vector<double>{0.0, 0.0}, std::vector<double>{1.0, 2.0});
    EXPECT_EQ(flat.pdf.size(), kDefaultMuBins);
    EXPECT_EQ(flat.pdf[0], 1.0);
}

TEST(MuDistribution, SphereConcentratesAtTheMean)
{
    // every point of a sphere has the same mean geodesic distance
    const MuDistribution d = of_mesh(shapes::icosphere(4).mesh);
    const double width = kDefaultMuRange / static_cast<double>(kDefaultMuBins);
    double near = 0.0;
    double sum = 0.0;
    for (std::size_t i = 0; i < d.pdf.size(); ++i)
    {
        sum += d.pdf[i];
        const double centre = (static_cast<double>(i) + 0.5) * width;
        if (std::abs(centre - 1.0) <= 1.5 * width)
            near += d.pdf[i];
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    EXPECT_GT(near, 0.99);
}

TEST(MuDistribution, InvariantToScaleAndRotation)
{
    const mesh::TriangleMesh m = star(4, 3000);
    const MuDistribution a = of_mesh(m);
    mesh::TriangleMesh scaled = m;
    for (Eigen::Vector3d& p : scaled.positions)
        p *= 4.0;  // a power of two: every length scales exactly
    const MuDistribution b = of_mesh(scaled);
    EXPECT_EQ(a.pdf, b.pdf);
    EXPECT_DOUBLE_EQ(b.mean, 64.0 * a.mean);  // mu is area x length
    mesh::TriangleMesh turned = m;
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, -0.5).normalized())
            .toRotationMatrix();
    for (Eigen::Vector3d& p : turned.positions)
        p = r * p;
    // not bit for bit: rounding can move eq. (2.2)'s farthest-point base
    // seeds, which changes mu a little
    EXPECT_GT(pdf_similarity(a.pdf, of_mesh(turned).pdf), 0.98);
}

TEST(MuDistribution, StarsAreNearerToTheirLimbCountThanToTwoMore)
{
    // re-triangulated copies (another resolution) of K limbs against K + 2
    for (const int k : {2, 3, 4})
    {
        const MuDistribution query = of_mesh(star(k, 5000));
        const double same =
            pdf_similarity(query.pdf, of_mesh(star(k, 3000)).pdf);
        const double more =
            pdf_similarity(query.pdf, of_mesh(star(k + 2, 3000)).pdf);
        EXPECT_GT(same, more) << "K = " << k;
    }
}

TEST(MuDistribution, SimilarityIsOneMinusHalfTheL1)
{
    const std::vector<double> a = {0.5, 0.5, 0.0};
    const std::vector<double> b = {0.0, 0.5, 0.5};
    const std::vector<double> c = {0.0, 0.0, 1.0};
    EXPECT_DOUBLE_EQ(pdf_similarity(a, a), 1.0);
    EXPECT_DOUBLE_EQ(pdf_similarity(a, b), 0.5);
    EXPECT_DOUBLE_EQ(pdf_similarity(a, c), 0.0);
    EXPECT_THROW((void)pdf_similarity(a, std::vector<double>{1.0}), InputError);
    EXPECT_THROW((void)pdf_similarity({}, {}), InputError);
}

TEST(MuDistribution, RejectsBadInput)
{
    const std::vector<double> one = {1.0};
    EXPECT_THROW((void)compute_mu_distribution(one, std::vector<double>{}),
                 InputError);
    EXPECT_THROW((void)compute_mu_distribution(std::vector<double>{-1.0}, one),
                 InputError);
    EXPECT_THROW(
        (void)compute_mu_distribution(
            std::vector<double>{std::numeric_limits<double>::quiet_NaN()}, one),
        InputError);
    EXPECT_THROW((void)compute_mu_distribution(one, std::vector<double>{0.0}),
                 InputError);
    EXPECT_THROW(
        (void)compute_mu_distribution(one, one, {.bins = 0, .range = 3.0}),
        InvalidOptions);
    EXPECT_THROW(
        (void)compute_mu_distribution(one, one, {.bins = 8, .range = 0.0}),
        InvalidOptions);
    EXPECT_THROW(
        (void)compute_mu_distribution(
            one, one,
            {.bins = 8, .range = std::numeric_limits<double>::infinity()}),
        InvalidOptions);
}

}  // namespace
}  // namespace salient::retrieval
