// SPDX-License-Identifier: GPL-3.0-or-later
// The Laplace–Beltrami spectrum of a surface ("Shape-DNA", Reuter, Wolter
// and Peinecke, CAD 2006), beyond the seed: the smallest eigenvalues of
//   L phi = lambda M phi,
// L the cotangent stiffness matrix and M the lumped (barycentric) mass
// matrix of the piecewise-linear surface, times its area. The spectrum is
// an isometry invariant: it does not change when the surface is moved,
// scaled (after the area normalisation) or bent without stretching, so a
// figure with its arms raised has nearly the spectrum of one with its arms
// down, which no Euclidean descriptor (D2) grants. It is also the least
// local of the descriptors here: the low eigenvalues are set by the
// overall proportions (how long the limbs are against the body), the
// higher ones by finer structure. Compared in the log domain, where Weyl's
// law (lambda_i A ~ 4 pi i) makes every index count alike
// (docs/retrieval.md).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "salient/mesh/triangle_mesh.h"

namespace salient::retrieval {

/// Default number of eigenvalues kept. Choice: Reuter et al. describe
/// shapes by their first 50 or so; on psb-dev 50 ranked best of 10, 20, 30
/// and 50 alone and is what fuses (docs/retrieval.md, with the others'
/// figures).
inline constexpr std::size_t kDefaultSpectrumEigenvalues = 50;
/// Components with less than this share of the surface area are left out.
/// Choice: a component of area a has its first non-zero eigenvalue near
/// 4 pi / a (Weyl), so one with 1 % of the area starts around the 100th
/// eigenvalue of the whole and cannot change the first 50; leaving out
/// the debris keeps the number of zero eigenvalues to solve past small.
inline constexpr double kSpectrumMinComponentShare = 0.01;

/// Options of compute_laplace_spectrum().
struct LaplaceSpectrumOptions
{
    /// Non-zero eigenvalues to compute, [1, 1000].
    std::size_t eigenvalues = kDefaultSpectrumEigenvalues;

    /// \throw InvalidOptions naming the field and its value.
    void validate() const;
};

/// The low end of a surface's Laplace–Beltrami spectrum.
struct LaplaceSpectrum
{
    /// The smallest non-zero eigenvalues times the area of the surface
    /// described, ascending; as many as asked for, or fewer on a mesh with
    /// fewer vertices (one zero eigenvalue per component is dropped).
    std::vector<double> eigenvalues{};
    /// Connected components described (those with at least
    /// kSpectrumMinComponentShare of the area) and left out.
    std::size_t components = 0;
    std::size_t components_left_out = 0;
    /// Vertices of the system solved (those of the described components).
    std::size_t vertices = 0;
};

/// Assembles L and M over the faces of positive area (a face whose edge
/// cross product is below 1e-12 of its edges' lengths' product adds neither
/// stiffness nor mass), groups the vertices into components through those
/// faces, drops the components below kSpectrumMinComponentShare of the
/// area, and solves the symmetric problem M^-1/2 L M^-1/2 by Lanczos
/// iteration in shift-invert mode about a small negative shift (Spectra,
/// sparse Cholesky factorisation; a dense solver below a few hundred
/// vertices). The c smallest eigenvalues, one constant mode per component,
/// are dropped. Deterministic.
/// \throw InputError if the mesh has no face of positive area, a
///        coordinate is not finite, or the eigensolver does not converge.
/// \throw InvalidOptions if `options` is invalid.
[[nodiscard]] LaplaceSpectrum compute_laplace_spectrum(
    const mesh::TriangleMesh& mesh, const LaplaceSpectrumOptions& options = {});

/// Similarity of two spectra in (0, 1]: exp(-d), d the mean of
/// |log a_i - log b_i| over the first min(|a|, |b|) eigenvalues. 1 for
/// equal spectra; a uniform stretch of every eigenvalue by 10 % gives
/// exp(-log 1.1) = 1/1.1.
/// \throw InputError if either is empty or holds a value that is not
///        positive and finite.
[[nodiscard]] double spectrum_similarity(std::span<const double> a,
                                         std::span<const double> b);

/// The same from the eigenvalues' logarithms (as SearchIndex keeps them):
/// exp(-mean |a_i - b_i|) over the first min(|a|, |b|). No checks.
[[nodiscard]] double log_spectrum_similarity(std::span<const double> log_a,
                                             std::span<const double> log_b);

}  // namespace salient::retrieval
