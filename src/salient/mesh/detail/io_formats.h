// SPDX-License-Identifier: GPL-3.0-or-later
// Per-format entry points that mesh/io.cpp dispatches to, and small helpers
// shared by the writers (locale-independent double formatting) and readers
// (polygon fan triangulation). Internal to the mesh module.
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "salient/core/assert.h"
#include "salient/mesh/detail/text_scanner.h"
#include "salient/mesh/io.h"
#include "salient/mesh/triangle_mesh.h"

namespace salient::mesh::detail {

/// Parses OFF bytes (also COFF/NOFF/CNOFF). \throw InputError
[[nodiscard]] MeshFile read_off(std::string_view bytes,
                                const std::filesystem::path& name,
                                const ReadOptions& opt);
/// Parses Wavefront OBJ bytes. \throw InputError
[[nodiscard]] MeshFile read_obj(std::string_view bytes,
                                const std::filesystem::path& name,
                                const ReadOptions& opt);
/// Parses PLY bytes (ASCII, binary little or big endian). \throw InputError
[[nodiscard]] MeshFile read_ply(std::string_view bytes,
                                const std::filesystem::path& name,
                                const ReadOptions& opt);
/// Parses STL bytes (ASCII or binary). \throw InputError
[[nodiscard]] MeshFile read_stl(std::string_view bytes,
                                const std::filesystem::path& name,
                                const ReadOptions& opt);

/// Serialises to OFF. Appends one line to `warnings` per attribute that the
/// format cannot carry. \pre opt.validate() passed; attribute arrays are empty
/// or sized to the mesh.
[[nodiscard]] std::string write_off(const TriangleMesh& mesh,
                                    const MeshAttributes& attributes,
                                    const WriteOptions& opt,
                                    std::vector<std::string>& warnings);
/// Serialises to OBJ (see write_off for `warnings`).
[[nodiscard]] std::string write_obj(const TriangleMesh& mesh,
                                    const MeshAttributes& attributes,
                                    const WriteOptions& opt,
                                    std::vector<std::string>& warnings);
/// Serialises to PLY (see write_off for `warnings`).
[[nodiscard]] std::string write_ply(const TriangleMesh& mesh,
                                    const MeshAttributes& attributes,
                                    const WriteOptions& opt,
                                    std::vector<std::string>& warnings);
/// Serialises to STL (see write_off for `warnings`).
[[nodiscard]] std::string write_stl(const TriangleMesh& mesh,
                                    const MeshAttributes& attributes,
                                    const WriteOptions& opt,
                                    std::vector<std::string>& warnings);

/// Parses the bytes of a .seg label file (one integer per line; blank lines
/// at the end are allowed); `name` is used in messages only.
/// \throw InputError on a non-integer line or when `expected_faces` is set
/// and differs from the number of labels.
[[nodiscard]] std::vector<std::int32_t> parse_seg(
    std::string_view bytes, const std::filesystem::path& name,
    std::optional<std::size_t> expected_faces);

/// Appends `value` as locale-independent decimal text: the shortest string
/// that reads back bit-identical (std::to_chars), or `%.Kf` fixed notation
/// when `opt.precision` is K. \pre value is finite.
inline void append_double(std::string& out, double value,
                          const WriteOptions& opt)
{
    // Fixed notation of 1.8e308 with 17 decimals needs 309 + 1 + 17 digits
    // plus a sign; shortest notation needs at most 24 characters.
    std::array<char, 400> buffer{};
    const std::to_chars_result r =
        opt.precision
            ? std::to_chars(buffer.data(), buffer.data() + buffer.size(), value,
                            std::chars_format::fixed, *opt.precision)
            : std::to_chars(buffer.data(), buffer.data() + buffer.size(),
                            value);
    SALIENT_ASSERT(r.ec == std::errc(), "double does not fit the buffer");
    out.append(buffer.data(), r.ptr);
}

/// Appends an unsigned integer in decimal.
inline void append_uint(std::string& out, std::uint64_t value)
{
    std::array<char, 24> buffer{};
    const std::to_chars_result r =
        std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
    out.append(buffer.data(), r.ptr);
}

/// Appends a signed integer in decimal.
inline void append_int(std::string& out, std::int64_t value)
{
    std::array<char, 24> buffer{};
    const std::to_chars_result r =
        std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
    out.append(buffer.data(), r.ptr);
}

/// The part of `line` before a `#` comment.
inline std::string_view strip_comment(std::string_view line)
{
    const std::size_t hash = line.find('#');
    return hash == std::string_view::npos ? line : line.substr(0, hash);
}

/// Parses 3 or 4 colour components (RGB or RGBA): integers in [0, 255], or,
/// when any component is written with a '.', 'e' or 'E', reals in [0, 1]
/// scaled by 255 and rounded. Alpha defaults to 255. Returns false if the
/// tokens do not form such a colour.
inline bool parse_color(std::span<const std::string_view> tokens, Rgba8& out)
{
    if (tokens.size() != 3 && tokens.size() != 4)
    {
        return false;
    }
    bool is_real = false;
    for (const std::string_view t : tokens)
    {
        is_real = is_real || t.find_first_of(".eE") != std::string_view::npos;
    }
    std::array<std::uint8_t, 4> c{0, 0, 0, 255};
    for (std::size_t i = 0; i < tokens.size(); ++i)
    {
        std::string why;
        if (is_real)
        {
            double v = 0.0;
            if (!parse_finite_double(tokens[i], v, why) || v < 0.0 || v > 1.0)
            {
                return false;
            }
            c[i] = static_cast<std::uint8_t>(std::lround(v * 255.0));
        }
        else
        {
            std::int64_t v = 0;
            if (!parse_int64(tokens[i], v, why) || v < 0 || v > 255)
            {
                return false;
            }
            c[i] = static_cast<std::uint8_t>(v);
        }
    }
    out = {.r = c[0], .g = c[1], .b = c[2], .a = c[3]};
    return true;
}

/// Appends the fan triangulation (c0, ci, ci+1) of one polygon to `mesh` and
/// records `polygon` for each new triangle in `triangle_to_polygon`.
/// \pre corners.size() >= 3 and every corner indexes a vertex.
inline void append_polygon_fan(std::span<const VertexId> corners,
                               std::uint32_t polygon, TriangleMesh& mesh,
                               std::vector<std::uint32_t>& triangle_to_polygon)
{
    SALIENT_ASSERT(corners.size() >= 3, "polygon with fewer than 3 corners");
    for (std::size_t i = 1; i + 1 < corners.size(); ++i)
    {
        mesh.faces.push_back({corners[0], corners[i], corners[i + 1]});
        triangle_to_polygon.push_back(polygon);
    }
}

}  // namespace salient::mesh::detail
