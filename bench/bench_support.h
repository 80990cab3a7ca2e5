// SPDX-License-Identifier: GPL-3.0-or-later
// Small pieces shared by the bench programs: wall-clock timing, the median
// of a sample, and the process's peak resident memory.
#pragma once

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <vector>

#include "salient/core/clock.h"

namespace salient::bench {

using salient::Clock;
using salient::seconds_since;

/// The median of `v` (the mean of the two middle values for an even count);
/// 0 for an empty sample.
inline double median(std::vector<double> v)
{
    if (v.empty())
    {
        return 0.0;
    }
    std::sort(v.begin(), v.end());
    const std::size_t h = v.size() / 2;
    return v.size() % 2 == 1 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

/// Smallest value; 0 for an empty list.
inline double minimum(const std::vector<double>& v)
{
    return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
}

/// Largest value; 0 for an empty list.
inline double maximum(const std::vector<double>& v)
{
    return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

/// CPU time of the whole process so far (every thread, user and system),
/// seconds: with other jobs on the machine, a steadier measure of work than
/// wall time.
inline double process_cpu_s()
{
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const auto seconds = [](const timeval& t) {
        return static_cast<double>(t.tv_sec) +
               1e-6 * static_cast<double>(t.tv_usec);
    };
    return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

/// Peak resident memory of the process so far, MiB (Linux reports KiB).
inline double peak_rss_mib()
{
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

}  // namespace salient::bench
