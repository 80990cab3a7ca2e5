// SPDX-License-Identifier: GPL-3.0-or-later
// Generated part sets on the sphere, for the known-answer tests of the
// descriptors and the rotation search and for the synthetic databases of
// the benchmarks (docs/retrieval.md, "Speed and scale"). Every draw comes
// from an explicit Xoshiro256StarStar, so a seed names a set.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "salient/retrieval/d2.h"
#include "salient/retrieval/descriptors.h"

namespace salient::retrieval {

/// A direction uniform on the unit sphere: z uniform in [-1, 1), longitude
/// uniform in [0, 2 pi) (two draws, in that order).
[[nodiscard]] Eigen::Vector3d random_direction(Xoshiro256StarStar& rng);

/// A rotation uniform on SO(3), from Shoemake's uniform unit quaternion
/// (three draws).
[[nodiscard]] Eigen::Matrix3d random_rotation(Xoshiro256StarStar& rng);

/// `count` parts at random_direction() positions (no centroid), each with
/// protrusion, boundary strength and relative size uniform in
/// [min_salience, 1) (five draws per part: position, then the three values
/// in that order).
/// \throw InvalidOptions if min_salience is not in [0, 1].
[[nodiscard]] std::vector<SpherePart> random_sphere_parts(
    Xoshiro256StarStar& rng, std::size_t count, double min_salience = 0.0);

}  // namespace salient::retrieval
