// SPDX-License-Identifier: GPL-3.0-or-later
// Tests of retrieval/laplace_spectrum.h: the known spectrum of the sphere
// (lambda A = 4 pi l (l + 1), 2 l + 1 times), the dense and the sparse
// solver agreeing, invariance to rigid motion and scale, invariance to
// bending a strip without stretching it (and not to stretching it),
// components and debris, degenerate faces, determinism, the similarity,
// and bad input. The LaplaceSpectrumSlow cases take several seconds under
// the sanitizers and run in the Release pass only.
#include "salient/retrieval/laplace_spectrum.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "salient/core/error.h"
#include "salient/shapes/shapes.h"

namespace salient::retrieval {
namespace {

constexpr double kPi = std::numbers::pi;

// A W x H rectangle in the plane z = 0, nx x ny squares of two triangles.
mesh::TriangleMesh strip(double w, double h, int nx, int ny)
{
    mesh::TriangleMesh m;
    for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i)
            m.positions.emplace_back(w * i / nx, h * j / ny, 0.0);
    const auto at = [&](int i, int j) {
        return VertexId{static_cast<std::uint32_t>(j * (nx + 1) + i)};
    };
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i)
        {
            m.faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            m.faces.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return m;
}

void expect_near_relative(const std::vector<double>& a,
                          const std::vector<double>& b, double tolerance)
{
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i)
        EXPECT_NEAR(a[i] / b[i], 1.0, tolerance) << "eigenvalue " << i;
}

TEST(LaplaceSpectrum, SphereHasTheSphericalHarmonicsEigenvalues)
{
    // lambda_l = l (l + 1) / R^2 with multiplicity 2 l + 1, A = 4 pi R^2:
    // lambda A = 8 pi three times, then 24 pi five times, for any R; the
    // coarse sphere is solved densely, the fine one by Lanczos iteration
    for (const auto& [level, tolerance] :
         {std::pair{2, 0.06}, std::pair{4, 0.01}})
    {
        const mesh::TriangleMesh m = shapes::icosphere(level, 3.0).mesh;
        const LaplaceSpectrum s =
            compute_laplace_spectrum(m, {.eigenvalues = 8});
        ASSERT_EQ(s.eigenvalues.size(), 8U);
        EXPECT_EQ(s.components, 1U);
        EXPECT_EQ(s.vertices, m.vertex_count());
        for (std::size_t i = 0; i < 8; ++i)
        {
            const double expected = i < 3 ? 8.0 * kPi : 24.0 * kPi;
            EXPECT_NEAR(s.eigenvalues[i] / expected, 1.0, tolerance)
                << "level " << level << ", eigenvalue " << i;
        }
        for (std::size_t i = 1; i < 8; ++i)
            EXPECT_GE(s.eigenvalues[i], s.eigenvalues[i - 1]);
    }
}

TEST(LaplaceSpectrumSlow, DenseAndSparseSolversAgree)
{
    // 642 vertices: 8 eigenvalues go to Lanczos iteration, 400 to the
    // dense solver (it would need nearly every Lanczos vector)
    const mesh::TriangleMesh m = shapes::icosphere(3).mesh;
    const LaplaceSpectrum sparse =
        compute_laplace_spectrum(m, {.eigenvalues = 8});
    LaplaceSpectrum dense = compute_laplace_spectrum(m, {.eigenvalues = 400});
    ASSERT_EQ(dense.eigenvalues.size(), 400U);
    dense.eigenvalues.resize(8);
    expect_near_relative(sparse.eigenvalues, dense.eigenvalues, 1e-8);
}

TEST(LaplaceSpectrum, SmallMeshGivesEveryNonZeroEigenvalue)
{
    const LaplaceSpectrum s = compute_laplace_spectrum(shapes::tetrahedron());
    EXPECT_EQ(s.eigenvalues.size(), 3U);  // 4 vertices, one constant mode
    for (const double v : s.eigenvalues)
        EXPECT_GT(v, 0.0);
}

TEST(LaplaceSpectrumSlow, InvariantToRigidMotionAndScale)
{
    const mesh::TriangleMesh m =
        shapes::make_shape("star", {.target_faces = 4000}).mesh;
    const LaplaceSpectrum a = compute_laplace_spectrum(m);
    mesh::TriangleMesh moved = m;
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, 2, -0.5).normalized())
            .toRotationMatrix();
    for (Eigen::Vector3d& p : moved.positions)
        p = 7.0 * (r * p) + Eigen::Vector3d(3, -4, 10);
    const LaplaceSpectrum b = compute_laplace_spectrum(moved);
    ASSERT_EQ(a.eigenvalues.size(), kDefaultSpectrumEigenvalues);
    expect_near_relative(a.eigenvalues, b.eigenvalues, 1e-7);
    EXPECT_GT(spectrum_similarity(a.eigenvalues, b.eigenvalues), 1.0 - 1e-7);
}

TEST(LaplaceSpectrumSlow, BendingWithoutStretchingKeepsTheSpectrum)
{
    // a pi x 1 strip rolled into a half cylinder of radius 1 is the same
    // surface intrinsically (edge lengths change by chord / arc, below
    // 1e-4); stretching it to 2 pi x 1 is not
    const mesh::TriangleMesh flat = strip(kPi, 1.0, 60, 20);
    mesh::TriangleMesh bent = flat;
    for (Eigen::Vector3d& p : bent.positions)
        p = {std::sin(p.x()), p.y(), 1.0 - std::cos(p.x())};
    mesh::TriangleMesh stretched = flat;
    for (Eigen::Vector3d& p : stretched.positions)
        p.x() *= 2.0;
    const LaplaceSpectrum f = compute_laplace_spectrum(flat);
    const LaplaceSpectrum b = compute_laplace_spectrum(bent);
    const LaplaceSpectrum s = compute_laplace_spectrum(stretched);
    expect_near_relative(f.eigenvalues, b.eigenvalues, 2e-3);
    EXPECT_GT(spectrum_similarity(f.eigenvalues, b.eigenvalues), 0.999);
    EXPECT_LT(spectrum_similarity(f.eigenvalues, s.eigenvalues), 0.95);
    // the flat strip's Neumann eigenvalues: pi^2 (m^2 / pi^2 + n^2) A with
    // A = pi; the first is m = 1, n = 0, lambda A = pi
    EXPECT_NEAR(f.eigenvalues[0] / kPi, 1.0, 0.01);
}

TEST(LaplaceSpectrum, ComponentsAreDescribedAndDebrisLeftOut)
{
    // two equal unit spheres: each eigenvalue twice, lambda A = 2 * 8 pi
    const LaplaceSpectrum two =
        compute_laplace_spectrum(shapes::two_spheres(3), {.eigenvalues = 6});
    EXPECT_EQ(two.components, 2U);
    ASSERT_EQ(two.eigenvalues.size(), 6U);
    for (const double v : two.eigenvalues)
        EXPECT_NEAR(v / (16.0 * kPi), 1.0, 0.03);

    // a sphere with a speck of 0.1 % of its area beside it: the speck is
    // left out and the spectrum is the sphere's
    const mesh::TriangleMesh sphere = shapes::icosphere(3).mesh;
    mesh::TriangleMesh with_speck = sphere;
    const auto base = static_cast<std::uint32_t>(with_speck.vertex_count());
    const mesh::TriangleMesh speck = shapes::icosphere(1, 0.03).mesh;
    for (const Eigen::Vector3d& p : speck.positions)
        with_speck.positions.push_back(p + Eigen::Vector3d(5, 0, 0));
    for (const mesh::Triangle& t : speck.faces)
        with_speck.faces.push_back({VertexId{t[0].value() + base},
                                    VertexId{t[1].value() + base},
                                    VertexId{t[2].value() + base}});
    const LaplaceSpectrum a = compute_laplace_spectrum(sphere);
    const LaplaceSpectrum b = compute_laplace_spectrum(with_speck);
    EXPECT_EQ(b.components, 1U);
    EXPECT_EQ(b.components_left_out, 1U);
    EXPECT_EQ(b.vertices, sphere.vertex_count());
    expect_near_relative(a.eigenvalues, b.eigenvalues, 1e-7);
}

TEST(LaplaceSpectrum, DegenerateFacesAndUnusedVerticesAddNothing)
{
    const mesh::TriangleMesh m = shapes::icosphere(3).mesh;
    mesh::TriangleMesh extra = m;
    // a zero-area face on three existing vertices' line, and a vertex that
    // no face uses
    const Eigen::Vector3d a = extra.positions[0];
    const Eigen::Vector3d b = extra.positions[1];
    extra.positions.push_back(0.5 * (a + b));
    extra.positions.emplace_back(9, 9, 9);
    const auto mid = static_cast<std::uint32_t>(extra.vertex_count() - 2);
    extra.faces.push_back({VertexId{0}, VertexId{1}, VertexId{mid}});
    const LaplaceSpectrum s = compute_laplace_spectrum(m);
    const LaplaceSpectrum t = compute_laplace_spectrum(extra);
    EXPECT_EQ(t.vertices, m.vertex_count());
    expect_near_relative(s.eigenvalues, t.eigenvalues, 1e-7);
}

TEST(LaplaceSpectrumSlow, IsDeterministic)
{
    const mesh::TriangleMesh m =
        shapes::make_shape("animal", {.target_faces = 4000}).mesh;
    EXPECT_EQ(compute_laplace_spectrum(m).eigenvalues,
              compute_laplace_spectrum(m).eigenvalues);
}

TEST(LaplaceSpectrum, SimilarityIsOneForEqualAndFallsWithTheLogRatio)
{
    const std::vector<double> a{1.0, 2.0, 5.0, 9.0};
    std::vector<double> b = a;
    EXPECT_DOUBLE_EQ(spectrum_similarity(a, a), 1.0);
    for (double& v : b)
        v *= 1.1;
    EXPECT_NEAR(spectrum_similarity(a, b), 1.0 / 1.1, 1e-12);
    EXPECT_NEAR(spectrum_similarity(b, a), 1.0 / 1.1, 1e-12);
    // only the common length counts
    const std::vector<double> longer{1.0, 2.0, 5.0, 9.0, 100.0};
    EXPECT_DOUBLE_EQ(spectrum_similarity(a, longer), 1.0);
    // one eigenvalue off by e: mean |log| = 1 / 4
    std::vector<double> c = a;
    c[2] *= std::numbers::e;
    EXPECT_NEAR(spectrum_similarity(a, c), std::exp(-0.25), 1e-12);
}

TEST(LaplaceSpectrum, BadInputIsRejected)
{
    EXPECT_THROW((void)compute_laplace_spectrum(shapes::tetrahedron(),
                                                {.eigenvalues = 0}),
                 InvalidOptions);
    EXPECT_THROW((void)compute_laplace_spectrum(shapes::tetrahedron(),
                                                {.eigenvalues = 1001}),
                 InvalidOptions);
    mesh::TriangleMesh nan = shapes::tetrahedron();
    nan.positions[2].y() = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW((void)compute_laplace_spectrum(nan), InputError);
    mesh::TriangleMesh flat;
    flat.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    flat.faces = {{VertexId{0}, VertexId{1}, VertexId{2}}};
    EXPECT_THROW((void)compute_laplace_spectrum(flat), InputError);
    EXPECT_THROW((void)compute_laplace_spectrum(mesh::TriangleMesh{}),
                 InputError);
    const std::vector<double> good{1.0, 2.0};
    const std::vector<double> zero{1.0, 0.0};
    const std::vector<double> empty;
    EXPECT_THROW((void)spectrum_similarity(good, zero), InputError);
    EXPECT_THROW((void)spectrum_similarity(good, empty), InputError);
}

}  // namespace
}  // namespace salient::retrieval
