// SPDX-License-Identifier: GPL-3.0-or-later
// Princeton Segmentation Benchmark .seg files: one integer label per face,
// one per line, in face order.
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "salient/core/atomic_file.h"
#include "salient/core/error.h"
#include "salient/mesh/detail/io_formats.h"
#include "salient/mesh/detail/text_scanner.h"
#include "salient/mesh/io.h"

namespace salient::mesh {
namespace {

// A .seg file holds one short line per face; this bounds the bytes read for
// a face count of up to 2^32 (eleven characters per line, with a sign).
constexpr std::uint64_t kMaxSegBytes = std::uint64_t{12} << 32;

}  // namespace

namespace detail {

std::vector<std::int32_t> parse_seg(std::string_view bytes,
                                    const std::filesystem::path& name,
                                    std::optional<std::size_t> expected_faces)
{
    TextScanner s(bytes, name);
    std::vector<std::int32_t> labels;
    // Each label takes at least two bytes ("0\n"), except perhaps the last.
    labels.reserve(expected_faces &&
                           count_fits(*expected_faces, 2, s.remaining() + 1)
                       ? *expected_faces
                       : 0);
    std::uint64_t first_blank = 0;  // line of a blank line not yet followed
    while (!s.at_end())
    {
        std::string_view rest = s.next_line();
        const std::string_view token = next_token(rest);
        if (token.empty())
        {
            if (first_blank == 0)
            {
                first_blank = s.last_line();
            }
            continue;
        }
        if (first_blank != 0)
        {
            throw InputError(name, {.line = first_blank, .byte_offset = {}},
                             "blank line before the last label");
        }
        std::int64_t v = 0;
        std::string why;
        if (!parse_int64(token, v, why))
        {
            s.fail_at_line("label: " + why);
        }
        if (v < std::numeric_limits<std::int32_t>::min() ||
            v > std::numeric_limits<std::int32_t>::max())
        {
            s.fail_at_line("label " + quote_token(token) +
                           " does not fit in 32 bits");
        }
        if (!next_token(rest).empty())
        {
            s.fail_at_line("expected one label per line, found more");
        }
        labels.push_back(static_cast<std::int32_t>(v));
    }
    if (labels.empty() && expected_faces.value_or(1) != 0)
    {
        s.fail(bytes.empty() ? "empty file" : "no labels");
    }
    if (expected_faces && labels.size() != *expected_faces)
    {
        s.fail("the file holds " + std::to_string(labels.size()) +
               " labels, the mesh has " + std::to_string(*expected_faces) +
               " faces");
    }
    return labels;
}

}  // namespace detail

std::vector<std::int32_t> read_seg(const std::filesystem::path& path,
                                   std::optional<std::size_t> expected_faces)
{
    const std::string bytes = read_file_bytes(path, kMaxSegBytes);
    return detail::parse_seg(bytes, path, expected_faces);
}

void write_seg(const std::filesystem::path& path,
               std::span<const std::int32_t> labels)
{
    std::string out;
    out.reserve(labels.size() * 4);
    for (const std::int32_t label : labels)
    {
        detail::append_int(out, label);
        out += '\n';
    }
    write_file_atomically(path, out);
}

}  // namespace salient::mesh
