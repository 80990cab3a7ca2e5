// SPDX-License-Identifier: GPL-3.0-or-later
// The distribution of the geodesic integral mu over the surface, beyond the
// seed: the area-weighted histogram of mu(f) / mean(mu), where mu is the
// integral of geodesic distance of eq. (2.1) that the decomposition already
// computes for protrusion (eq. 2.2). Hilaga et al. (SIGGRAPH 2001), whose
// integral §2.2.1 adopts, built their Reeb graphs on the same function. It
// is invariant to rigid motion, uniform scale and, since mu is intrinsic,
// to bending a limb at a joint, which D2's Euclidean distances are not: it
// separates articulated shapes that D2 confuses (docs/retrieval.md).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace salient::retrieval {

/// Default number of histogram bins. Choice: on psb-dev, d2-mu ranks
/// within 0.01 (NN, FT, DCG) with 128 bins and 0.01 to 0.04 worse with 32
/// or 16 (docs/retrieval.md); 64 bins of width 0.047 mean.
inline constexpr std::size_t kDefaultMuBins = 64;
/// Default histogram range in units of the area-weighted mean of mu.
/// Choice: mu / mean(mu) lies in [0.61, 2.44] on the psb-dev meshes
/// (never below 1/2 on a connected surface: by the triangle inequality
/// the mean of g(u, w) is at most 2 mu(v) / area); anything beyond goes to
/// the last bin.
inline constexpr double kDefaultMuRange = 3.0;

/// Options of compute_mu_distribution().
struct MuDistributionOptions
{
    /// Histogram bins, [1, 2^16].
    std::size_t bins = kDefaultMuBins;
    /// Range in units of the mean, finite and > 0.
    double range = kDefaultMuRange;

    /// \throw InvalidOptions naming the field and its value.
    void validate() const;
};

/// The distribution of mu over a surface.
struct MuDistribution
{
    /// Share of the surface area in each bin (sums to 1): bin i holds the
    /// faces with mu / mean in [i w, (i + 1) w), w = range / bins; the last
    /// bin also holds everything beyond.
    std::vector<double> pdf{};
    /// The area-weighted mean of mu the values were divided by.
    double mean = 0.0;
    /// Share of the area beyond the range (counted in the last bin).
    double overflow_fraction = 0.0;
    MuDistributionOptions options{};
};

/// Histograms mu (salience::ProtrusionResult::mu) weighted by face area
/// (mesh::DualGraph::areas()). Faces without area add nothing. Every face
/// is divided by the one mean over the whole surface: on a mesh of several
/// components mu is each component's own integral (eq. 2.2 per component),
/// so a small loose piece lands low in the histogram, as it should. A
/// surface whose mu is 0 everywhere (every face a component of its own)
/// has all its area in bin 0. O(F).
/// \throw InputError if the spans differ in size, a value is negative or
///        not finite, or the surface has no area.
/// \throw InvalidOptions if `options` is invalid.
[[nodiscard]] MuDistribution compute_mu_distribution(
    std::span<const double> mu, std::span<const double> areas,
    const MuDistributionOptions& options = {});

/// Similarity of two distributions in [0, 1]: 1 - L1 / 2 of the PDFs
/// (1 for identical ones, 0 for disjoint ones).
/// \throw InputError if the sizes differ or either is empty.
[[nodiscard]] double pdf_similarity(std::span<const double> a,
                                    std::span<const double> b);

}  // namespace salient::retrieval
