// SPDX-License-Identifier: GPL-3.0-or-later
// The Laplace–Beltrami spectrum: cotangent stiffness, lumped mass, and the
// smallest eigenvalues by shift-invert Lanczos iteration.
#include "salient/retrieval/laplace_spectrum.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <random>
#include <string>

#include <Eigen/Dense>
#include <Eigen/QR>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <boost/pending/disjoint_sets.hpp>
#include <Spectra/SymEigsShiftSolver.h>

#include "salient/core/error.h"

namespace salient::retrieval {
namespace {

constexpr std::size_t kMaxEigenvalues = 1000;
/// Systems up to this many vertices are solved densely (at most about
/// 0.1 s), where Lanczos iteration would need nearly all of them anyway.
constexpr Eigen::Index kDenseVertices = 600;
/// A face whose |e1 x e2| is below this share of |e1| |e2| (sine of its
/// angle) counts as degenerate: its cotangents would be unbounded.
constexpr double kDegenerateSine = 1e-12;
/// The search for eigenvalues Lanczos iteration skipped
/// (lanczos_eigenvalues()): vectors per round, passes per round, and the
/// largest residual |S z - theta z| / (theta - sigma) of a pair taken.
constexpr Eigen::Index kRecoveryBlock = 8;
constexpr int kRecoveryIterations = 10;
constexpr double kRecoveryResidual = 1e-3;
constexpr std::uint64_t kRecoverySeed = 0x5bec'0000'0000'0001ULL;

using SparseMatrix = Eigen::SparseMatrix<double>;

/// Spectra's shift-solve operation y = (S - sigma I)^-1 x by a sparse
/// LDL^T factorisation (S symmetric, S - sigma I positive definite for
/// sigma < 0).
class ShiftSolve
{
public:
    using Scalar = double;

    explicit ShiftSolve(const SparseMatrix& s) : s_(s) {}

    [[nodiscard]] Eigen::Index rows() const { return s_.rows(); }
    [[nodiscard]] Eigen::Index cols() const { return s_.cols(); }

    void set_shift(double sigma)
    {
        SparseMatrix identity(s_.rows(), s_.cols());
        identity.setIdentity();
        factor_.compute(s_ - sigma * identity);
        if (factor_.info() != Eigen::Success)
            throw InputError(
                "Laplace–Beltrami spectrum: the shifted stiffness matrix "
                "could not be factorised");
    }

    void perform_op(const double* x_in, double* y_out) const
    {
        const Eigen::Map<const Eigen::VectorXd> x(x_in, s_.rows());
        Eigen::Map<Eigen::VectorXd> y(y_out, s_.rows());
        y.noalias() = factor_.solve(x);
    }

private:
    const SparseMatrix& s_;
    Eigen::SimplicialLDLT<SparseMatrix> factor_;
};

/// Uniform numbers in [-1, 1) from a fixed seed, the same on every platform.
Eigen::MatrixXd random_block(Eigen::Index rows, Eigen::Index cols,
                             std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    Eigen::MatrixXd b(rows, cols);
    for (Eigen::Index j = 0; j < cols; ++j)
        for (Eigen::Index i = 0; i < rows; ++i)
            b(i, j) = static_cast<double>(rng() >> 11) * 0x1.0p-52 - 1.0;
    return b;
}

/// The `wanted` smallest eigenvalues of the symmetric positive
/// semi-definite S (area `area`), ascending.
///
/// Lanczos iteration finds one eigenvector per distinct eigenvalue of its
/// start vector's Krylov space, so on a mesh with exact symmetry (a surface
/// of revolution, a star of equal limbs, two equal components) it returns
/// one copy of a repeated eigenvalue and skips the others. Choice: after
/// it, rounds of block inverse iteration deflated against the eigenvectors
/// found look for what was skipped: kRecoveryBlock random vectors, made
/// orthogonal to those found, pass kRecoveryIterations times through the
/// shift-invert operation, and a Ritz pair of the block that lies below
/// the largest eigenvalue kept, with a small residual, is one that was
/// missed: it is kept, the largest is dropped, and another round runs,
/// until one finds nothing. A skipped eigenvalue far below the largest
/// kept converges in a few passes; one just below it may not, but then
/// taking the next one instead moves the values by about 1 / i.
/// Measured: docs/retrieval.md.
Eigen::VectorXd lanczos_eigenvalues(const SparseMatrix& s, Eigen::Index wanted,
                                    double area)
{
    const Eigen::Index n = s.rows();
    // Choice: a shift of -1 % of Weyl's first eigenvalue estimate 4 pi / A:
    // the constant modes stay well conditioned and the wanted eigenvalues
    // nearest the shift converge first.
    const double sigma = -0.01 * 4.0 * std::numbers::pi / area;
    ShiftSolve op(s);
    const Eigen::Index ncv = std::min(n, 2 * wanted + 1);
    Spectra::SymEigsShiftSolver<ShiftSolve> solver(op, wanted, ncv, sigma);
    solver.init();
    solver.compute(Spectra::SortRule::LargestMagn, 1000, 1e-10);
    if (solver.info() != Spectra::CompInfo::Successful)
        throw InputError(
            "Laplace–Beltrami spectrum: the eigensolver did not converge");
    Eigen::VectorXd values = solver.eigenvalues();
    Eigen::MatrixXd vectors = solver.eigenvectors();

    const Eigen::Index block =
        std::min<Eigen::Index>(kRecoveryBlock, n - vectors.cols());
    for (std::uint64_t round = 0; block > 0 && round < 1000; ++round)
    {
        Eigen::MatrixXd b = random_block(n, block, kRecoverySeed + round);
        const auto deflate = [&] {
            for (int twice = 0; twice < 2; ++twice)
                b -= vectors * (vectors.transpose() * b);
            const Eigen::HouseholderQR<Eigen::MatrixXd> qr(b);
            b = qr.householderQ() * Eigen::MatrixXd::Identity(n, block);
        };
        deflate();
        for (int it = 0; it < kRecoveryIterations; ++it)
        {
            for (Eigen::Index j = 0; j < block; ++j)
            {
                const Eigen::VectorXd x = b.col(j);
                op.perform_op(x.data(), b.col(j).data());
            }
            deflate();
        }
        const Eigen::MatrixXd sb = s * b;
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ritz(
            b.transpose() * sb);
        const double largest = values.maxCoeff();
        std::vector<Eigen::Index> found;
        for (Eigen::Index j = 0; j < block; ++j)
        {
            const double theta = ritz.eigenvalues()[j];
            const Eigen::VectorXd z = ritz.eigenvectors().col(j);
            const double residual = (sb * z - theta * (b * z)).norm();
            if (theta < largest &&
                residual <= kRecoveryResidual * (theta - sigma))
                found.push_back(j);
        }
        if (found.empty())
            break;
        // keep the found pairs, drop as many of the largest
        const auto k = static_cast<Eigen::Index>(found.size());
        Eigen::VectorXd all(values.size() + k);
        Eigen::MatrixXd all_vectors(n, values.size() + k);
        all.head(values.size()) = values;
        all_vectors.leftCols(values.size()) = vectors;
        for (Eigen::Index f = 0; f < k; ++f)
        {
            all[values.size() + f] =
                ritz.eigenvalues()[found[static_cast<std::size_t>(f)]];
            all_vectors.col(values.size() + f) =
                b * ritz.eigenvectors().col(found[static_cast<std::size_t>(f)]);
        }
        std::vector<Eigen::Index> order(static_cast<std::size_t>(all.size()));
        std::iota(order.begin(), order.end(), Eigen::Index{0});
        std::stable_sort(
            order.begin(), order.end(),
            [&](Eigen::Index x, Eigen::Index y) { return all[x] < all[y]; });
        for (Eigen::Index i = 0; i < wanted; ++i)
        {
            const Eigen::Index o = order[static_cast<std::size_t>(i)];
            values[i] = all[o];
            vectors.col(i) = all_vectors.col(o);
        }
    }
    return values;
}

}  // namespace

void LaplaceSpectrumOptions::validate() const
{
    if (eigenvalues < 1 || eigenvalues > kMaxEigenvalues)
    {
        throw InvalidOptions("LaplaceSpectrumOptions::eigenvalues = " +
                             std::to_string(eigenvalues) + ", must be in [1, " +
                             std::to_string(kMaxEigenvalues) + "]");
    }
}

LaplaceSpectrum compute_laplace_spectrum(const mesh::TriangleMesh& mesh,
                                         const LaplaceSpectrumOptions& options)
{
    options.validate();
    const std::size_t nv = mesh.vertex_count();
    for (const Eigen::Vector3d& p : mesh.positions)
    {
        if (!p.allFinite())
            throw InputError(
                "Laplace–Beltrami spectrum: a vertex coordinate is not finite");
    }

    // the faces of positive area, their areas, and the components they join
    struct Face
    {
        std::array<std::size_t, 3> v;
        std::array<double, 3> cot;  // at each corner
        double area;
    };
    std::vector<Face> faces;
    faces.reserve(mesh.face_count());
    boost::disjoint_sets_with_storage<> components(nv);
    for (const mesh::Triangle& t : mesh.faces)
    {
        Face f{{t[0].value(), t[1].value(), t[2].value()}, {}, 0.0};
        if (f.v[0] >= nv || f.v[1] >= nv || f.v[2] >= nv)
            throw InputError(
                "Laplace–Beltrami spectrum: a face refers to a missing vertex");
        bool degenerate = false;
        for (std::size_t c = 0; c < 3; ++c)
        {
            const Eigen::Vector3d& a = mesh.positions[f.v[c]];
            const Eigen::Vector3d u = mesh.positions[f.v[(c + 1) % 3]] - a;
            const Eigen::Vector3d w = mesh.positions[f.v[(c + 2) % 3]] - a;
            const double cross = u.cross(w).norm();
            if (!(cross > kDegenerateSine * u.norm() * w.norm()))
            {
                degenerate = true;
                break;
            }
            f.cot[c] = u.dot(w) / cross;
            if (c == 0)
                f.area = 0.5 * cross;
        }
        if (degenerate)
            continue;
        faces.push_back(f);
        components.union_set(f.v[0], f.v[1]);
        components.union_set(f.v[0], f.v[2]);
    }
    if (faces.empty())
        throw InputError(
            "Laplace–Beltrami spectrum: the mesh has no face of positive area");

    // areas per component; keep those with a large enough share
    std::vector<double> component_area(nv, 0.0);
    double total_area = 0.0;
    for (const Face& f : faces)
    {
        component_area[components.find_set(f.v[0])] += f.area;
        total_area += f.area;
    }
    LaplaceSpectrum out;
    std::vector<char> kept(nv, 0);
    double kept_area = 0.0;
    for (std::size_t v = 0; v < nv; ++v)
    {
        if (components.find_set(v) != v || component_area[v] <= 0.0)
            continue;
        if (component_area[v] >= kSpectrumMinComponentShare * total_area)
        {
            kept[v] = 1;
            kept_area += component_area[v];
            ++out.components;
        }
        else
        {
            ++out.components_left_out;
        }
    }

    // rows: the vertices of kept components that some face reaches
    std::vector<double> mass(nv, 0.0);
    for (const Face& f : faces)
    {
        if (!kept[components.find_set(f.v[0])])
            continue;
        for (const std::size_t v : f.v)
            mass[v] += f.area / 3.0;
    }
    std::vector<Eigen::Index> row(nv, -1);
    Eigen::Index n = 0;
    for (std::size_t v = 0; v < nv; ++v)
    {
        if (mass[v] > 0.0)
            row[v] = n++;
    }
    out.vertices = static_cast<std::size_t>(n);

    // S = M^-1/2 L M^-1/2, L_bc = -(cot a) / 2 summed over the faces (a the
    // corner opposite edge bc), L_bb = -sum of its row's off-diagonal
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(12 * faces.size());
    for (const Face& f : faces)
    {
        if (row[f.v[0]] < 0)
            continue;
        for (std::size_t c = 0; c < 3; ++c)
        {
            const std::size_t b = f.v[(c + 1) % 3];
            const std::size_t d = f.v[(c + 2) % 3];
            const double w = 0.5 * f.cot[c];
            const double sb = 1.0 / std::sqrt(mass[b]);
            const double sd = 1.0 / std::sqrt(mass[d]);
            triplets.emplace_back(row[b], row[d], -w * sb * sd);
            triplets.emplace_back(row[d], row[b], -w * sb * sd);
            triplets.emplace_back(row[b], row[b], w * sb * sb);
            triplets.emplace_back(row[d], row[d], w * sd * sd);
        }
    }
    SparseMatrix s(n, n);
    s.setFromTriplets(triplets.begin(), triplets.end());

    const auto zero_modes = static_cast<Eigen::Index>(out.components);
    const Eigen::Index wanted = std::min(
        static_cast<Eigen::Index>(options.eigenvalues) + zero_modes, n);
    Eigen::VectorXd values;
    if (n <= kDenseVertices || 2 * wanted + 1 > n)
    {
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> dense(
            Eigen::MatrixXd(s), Eigen::EigenvaluesOnly);
        if (dense.info() != Eigen::Success)
            throw InputError(
                "Laplace–Beltrami spectrum: the eigensolver did not converge");
        values = dense.eigenvalues().head(wanted);
    }
    else
    {
        values = lanczos_eigenvalues(s, wanted, kept_area);
    }
    std::sort(values.begin(), values.end());
    for (Eigen::Index i = zero_modes; i < values.size(); ++i)
    {
        const double v = values[i] * kept_area;
        if (!(v > 0.0) || !std::isfinite(v))
            throw InputError(
                "Laplace–Beltrami spectrum: an eigenvalue past the constant "
                "modes is not positive (" +
                std::to_string(v) + ")");
        out.eigenvalues.push_back(v);
    }
    return out;
}

double log_spectrum_similarity(std::span<const double> log_a,
                               std::span<const double> log_b)
{
    const std::size_t m = std::min(log_a.size(), log_b.size());
    double sum = 0.0;
    for (std::size_t i = 0; i < m; ++i)
        sum += std::abs(log_a[i] - log_b[i]);
    return m > 0 ? std::exp(-sum / static_cast<double>(m)) : 0.0;
}

double spectrum_similarity(std::span<const double> a, std::span<const double> b)
{
    if (a.empty() || b.empty())
        throw InputError("spectrum_similarity: an empty spectrum");
    const auto logs = [](std::span<const double> x) {
        std::vector<double> out;
        out.reserve(x.size());
        for (const double v : x)
        {
            if (!(v > 0.0) || !std::isfinite(v))
                throw InputError(
                    "spectrum_similarity: an eigenvalue is not positive and "
                    "finite (" +
                    std::to_string(v) + ")");
            out.push_back(std::log(v));
        }
        return out;
    };
    return log_spectrum_similarity(logs(a), logs(b));
}

}  // namespace salient::retrieval
