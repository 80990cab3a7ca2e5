// SPDX-License-Identifier: GPL-3.0-or-later
// Wall-clock timing of pipeline stages (the seconds the results report).
#pragma once

#include <chrono>

namespace salient {

/// The monotonic clock every stage timing is taken with.
using Clock = std::chrono::steady_clock;

/// Seconds of wall time since `t0`.
[[nodiscard]] inline double seconds_since(Clock::time_point t0)
{
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace salient
