// SPDX-License-Identifier: GPL-3.0-or-later
#include "salient/retrieval/synthetic.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <Eigen/Geometry>

#include "salient/core/error.h"

namespace salient::retrieval {

Eigen::Vector3d random_direction(Xoshiro256StarStar& rng)
{
    const double z = 2.0 * rng.next_double() - 1.0;
    const double phi = 2.0 * std::numbers::pi * rng.next_double();
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {s * std::cos(phi), s * std::sin(phi), z};
}

Eigen::Matrix3d random_rotation(Xoshiro256StarStar& rng)
{
    const double u1 = rng.next_double();
    const double a = 2.0 * std::numbers::pi * rng.next_double();
    const double b = 2.0 * std::numbers::pi * rng.next_double();
    const Eigen::Quaterniond q(
        std::sqrt(u1) * std::cos(b), std::sqrt(1.0 - u1) * std::sin(a),
        std::sqrt(1.0 - u1) * std::cos(a), std::sqrt(u1) * std::sin(b));
    return q.normalized().toRotationMatrix();
}

std::vector<SpherePart> random_sphere_parts(Xoshiro256StarStar& rng,
                                            std::size_t count,
                                            double min_salience)
{
    if (!std::isfinite(min_salience) || min_salience < 0.0 ||
        min_salience > 1.0)
    {
        throw InvalidOptions("random_sphere_parts: min_salience = " +
                             std::to_string(min_salience) +
                             " is not in [0, 1]");
    }
    const double span = 1.0 - min_salience;
    std::vector<SpherePart> parts(count);
    for (SpherePart& p : parts)
    {
        p.representative = random_direction(rng);
        p.protrusion = min_salience + span * rng.next_double();
        p.boundary_strength = min_salience + span * rng.next_double();
        p.relative_size = min_salience + span * rng.next_double();
    }
    return parts;
}

}  // namespace salient::retrieval
