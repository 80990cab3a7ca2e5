// SPDX-License-Identifier: GPL-3.0-or-later
// The distribution of the ratio of geodesic to Euclidean distance between
// points of the surface, beyond the seed: for pairs (s, f) of a source s
// and any face f, g(s, f) / |c_f - c_s|, weighted by the areas both stand
// for. A compact shape has ratios near 1; limbs folded back against the
// body, fingers side by side and long thin parts make long detours and
// push the mass up. Invariant to rigid motion and scale, it says how far
// the surface is folded, which neither D2 (Euclidean only) nor the mu
// distribution (geodesic only) can see (docs/retrieval.md).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "salient/core/ids.h"
#include "salient/mesh/dual_graph.h"

namespace salient::retrieval {

/// Default number of histogram bins.
inline constexpr std::size_t kDefaultRatioBins = 64;
/// Default upper end of the histogram (the lower end is 1: a dual-graph
/// path between two centroids is never shorter than the segment joining
/// them). Choice: on psb-dev the last bin (4 - 3/64 and beyond) holds a
/// median 0.05 % of a mesh's weight, at most 10.7 % (curled tentacles);
/// anything beyond goes to the last bin (docs/retrieval.md).
inline constexpr double kDefaultRatioRange = 4.0;

/// Options of compute_ratio_distribution().
struct RatioDistributionOptions
{
    /// Histogram bins, [1, 2^16].
    std::size_t bins = kDefaultRatioBins;
    /// Upper end of the range, finite and > 1.
    double range = kDefaultRatioRange;

    /// \throw InvalidOptions naming the field and its value.
    void validate() const;
};

/// The distribution of geodesic / Euclidean distance ratios.
struct RatioDistribution
{
    /// Share of the pair weight in each bin (sums to 1): bin i holds the
    /// ratios in [1 + i w, 1 + (i + 1) w), w = (range - 1) / bins; the last
    /// bin also holds everything beyond.
    std::vector<double> pdf{};
    /// Share of the weight beyond the range (counted in the last bin).
    double overflow_fraction = 0.0;
    RatioDistributionOptions options{};
};

/// One full Dijkstra on the dual graph per source; each face f reached
/// from source s at a positive straight distance adds weight(s) area(f) to
/// the bin of g(s, f) / |c_f - c_s| (c the face centroids). Faces of other
/// components are not reached and add nothing. The sources are meant to
/// stand for equal shares of the surface: the base faces of eq. (2.2) with
/// their patch areas as weights (salience::ProtrusionResult::base_faces,
/// patch_areas) are what describe_mesh() uses. The sources run in
/// parallel, and their histograms are added in source order, so the
/// result does not depend on the thread count. O(S F log F).
/// \throw InputError if the spans differ in size, there is no source, a
///        source is out of range, a weight is negative or not finite, or
///        no pair has weight.
/// \throw InvalidOptions if `options` is invalid.
[[nodiscard]] RatioDistribution compute_ratio_distribution(
    const mesh::DualGraph& dual, std::span<const FaceId> sources,
    std::span<const double> weights,
    const RatioDistributionOptions& options = {});

}  // namespace salient::retrieval
