// SPDX-License-Identifier: GPL-3.0-or-later
// The area-weighted distribution of the geodesic integral mu, normalised by
// its mean.
#include "salient/retrieval/mu_distribution.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "salient/core/error.h"

namespace salient::retrieval {
namespace {

constexpr std::size_t kMaxBins = std::size_t{1} << 16;

}  // namespace

void MuDistributionOptions::validate() const
{
    if (bins < 1 || bins > kMaxBins)
    {
        throw InvalidOptions(
            "MuDistributionOptions::bins = " + std::to_string(bins) +
            ", must be in [1, " + std::to_string(kMaxBins) + "]");
    }
    if (!std::isfinite(range) || range <= 0.0)
    {
        throw InvalidOptions(
            "MuDistributionOptions::range = " + std::to_string(range) +
            ", must be finite and > 0");
    }
}

MuDistribution compute_mu_distribution(std::span<const double> mu,
                                       std::span<const double> areas,
                                       const MuDistributionOptions& options)
{
    options.validate();
    if (mu.size() != areas.size())
    {
        throw InputError("compute_mu_distribution: " +
                         std::to_string(mu.size()) + " values of mu for " +
                         std::to_string(areas.size()) + " face areas");
    }
    double area = 0.0;
    double weighted = 0.0;
    for (std::size_t f = 0; f < mu.size(); ++f)
    {
        if (!(std::isfinite(mu[f]) && mu[f] >= 0.0 && std::isfinite(areas[f]) &&
              areas[f] >= 0.0))
        {
            throw InputError(
                "compute_mu_distribution: face " + std::to_string(f) +
                " has mu " + std::to_string(mu[f]) + " and area " +
                std::to_string(areas[f]) + " (both must be finite and >= 0)");
        }
        area += areas[f];
        weighted += areas[f] * mu[f];
    }
    if (!(area > 0.0))
        throw InputError("compute_mu_distribution: the surface has no area");
    MuDistribution out;
    out.options = options;
    out.mean = weighted / area;
    out.pdf.assign(options.bins, 0.0);
    if (!(out.mean > 0.0))
    {
        // every face a component of its own: no geodesic spread at all
        out.pdf[0] = 1.0;
        return out;
    }
    const double per_unit = static_cast<double>(options.bins) / options.range;
    double beyond = 0.0;
    for (std::size_t f = 0; f < mu.size(); ++f)
    {
        if (areas[f] == 0.0)
            continue;
        const double x = mu[f] / out.mean * per_unit;
        std::size_t bin = options.bins - 1;
        if (x < static_cast<double>(options.bins))
            bin = static_cast<std::size_t>(x);
        else
            beyond += areas[f];
        out.pdf[bin] += areas[f] / area;
    }
    out.overflow_fraction = beyond / area;
    return out;
}

double pdf_similarity(std::span<const double> a, std::span<const double> b)
{
    if (a.size() != b.size() || a.empty())
    {
        throw InputError("distributions of different or no sizes (" +
                         std::to_string(a.size()) + " and " +
                         std::to_string(b.size()) + " bins)");
    }
    double l1 = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
        l1 += std::abs(a[i] - b[i]);
    return 1.0 - 0.5 * l1;
}

}  // namespace salient::retrieval
