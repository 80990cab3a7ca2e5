// SPDX-License-Identifier: GPL-3.0-or-later
// The distribution of geodesic / Euclidean distance ratios from a set of
// weighted sources, one Dijkstra per source on the dual graph.
#include "salient/retrieval/ratio_distribution.h"

#include <cmath>
#include <string>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "salient/core/error.h"
#include "salient/mesh/geodesics.h"

namespace salient::retrieval {
namespace {

constexpr std::size_t kMaxBins = std::size_t{1} << 16;

}  // namespace

void RatioDistributionOptions::validate() const
{
    if (bins < 1 || bins > kMaxBins)
    {
        throw InvalidOptions(
            "RatioDistributionOptions::bins = " + std::to_string(bins) +
            ", must be in [1, " + std::to_string(kMaxBins) + "]");
    }
    if (!std::isfinite(range) || range <= 1.0)
    {
        throw InvalidOptions(
            "RatioDistributionOptions::range = " + std::to_string(range) +
            ", must be finite and > 1");
    }
}

RatioDistribution compute_ratio_distribution(
    const mesh::DualGraph& dual, std::span<const FaceId> sources,
    std::span<const double> weights, const RatioDistributionOptions& options)
{
    options.validate();
    if (sources.size() != weights.size() || sources.empty())
    {
        throw InputError(
            "compute_ratio_distribution: " + std::to_string(sources.size()) +
            " sources and " + std::to_string(weights.size()) +
            " weights (need as many, at least one)");
    }
    const std::size_t faces = dual.node_count();
    for (std::size_t i = 0; i < sources.size(); ++i)
    {
        if (sources[i].value() >= faces || !std::isfinite(weights[i]) ||
            weights[i] < 0.0)
        {
            throw InputError("compute_ratio_distribution: source " +
                             std::to_string(i) + " (face " +
                             std::to_string(sources[i].value()) + ", weight " +
                             std::to_string(weights[i]) +
                             ") is out of range or has a bad weight");
        }
    }
    const std::size_t bins = options.bins;
    const double per_unit = static_cast<double>(bins) / (options.range - 1.0);
    const std::span<const Eigen::Vector3d> centre = dual.centroids();
    const std::span<const double> area = dual.areas();
    const mesh::GeodesicSolver solver(dual.graph());
    tbb::enumerable_thread_specific<mesh::DijkstraWorkspace> workspaces;
    // per source: the histogram (bins) and the weight beyond (last entry)
    std::vector<std::vector<double>> per_source(sources.size());
    tbb::parallel_for(std::size_t{0}, sources.size(), [&](std::size_t i) {
        mesh::DijkstraWorkspace& ws = workspaces.local();
        solver.run(sources[i].value(), ws);
        std::vector<double>& h = per_source[i];
        h.assign(bins + 1, 0.0);
        const Eigen::Vector3d& cs = centre[sources[i].value()];
        for (const mesh::SettledNode& n : ws.settled())
        {
            const double straight = (centre[n.node] - cs).norm();
            if (!(straight > 0.0))
                continue;
            const double w = weights[i] * area[n.node];
            const double x = (n.distance / straight - 1.0) * per_unit;
            if (x < static_cast<double>(bins))
            {
                h[x > 0.0 ? static_cast<std::size_t>(x) : 0] += w;
            }
            else
            {
                h[bins - 1] += w;
                h[bins] += w;
            }
        }
    });
    RatioDistribution out;
    out.options = options;
    out.pdf.assign(bins, 0.0);
    double beyond = 0.0;
    for (const std::vector<double>& h : per_source)  // in source order
    {
        for (std::size_t b = 0; b < bins; ++b)
            out.pdf[b] += h[b];
        beyond += h[bins];
    }
    double total = 0.0;
    for (const double v : out.pdf)
        total += v;
    if (!(total > 0.0))
    {
        throw InputError(
            "compute_ratio_distribution: no pair of faces at a positive "
            "distance has weight");
    }
    for (double& v : out.pdf)
        v /= total;
    out.overflow_fraction = beyond / total;
    return out;
}

}  // namespace salient::retrieval
