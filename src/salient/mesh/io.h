// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh readers and writers: OFF, OBJ, PLY (ASCII, binary little and big
// endian) and STL (ASCII and binary), plus Princeton .seg label files.
//
// Promises (docs/io.md): vertex and face order are the file's own; polygons
// with more than three corners are fan-triangulated with the triangle ->
// polygon map kept; floats are written so that they read back bit-identical
// unless a precision is requested; every write is atomic (core/atomic_file.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "salient/mesh/triangle_mesh.h"

namespace salient::mesh {

/// The file formats salient reads and writes.
enum class MeshFormat
{
    Off,
    Obj,
    Ply,
    Stl
};

/// PLY body encodings.
enum class PlyEncoding
{
    Ascii,
    BinaryLittleEndian,
    BinaryBigEndian
};

/// An 8-bit RGBA colour.
struct Rgba8
{
    std::uint8_t r = 0;
    std::uint8_t g = 0;
    std::uint8_t b = 0;
    std::uint8_t a = 255;
    bool operator==(const Rgba8&) const = default;
};

/// Per-element data that travels with a mesh through the readers and writers.
/// Every array is either empty or has one entry per element.
struct MeshAttributes
{
    std::vector<Rgba8> vertex_colors;       ///< empty or #V
    std::vector<Rgba8> face_colors;         ///< empty or #F (per triangle)
    std::vector<std::int32_t> face_labels;  ///< empty or #F, e.g. PLY `label`
    /// Empty when every polygon of the file was a triangle; otherwise #F
    /// entries giving the file polygon each triangle came from (fan
    /// triangulation keeps triangles of one polygon consecutive).
    std::vector<std::uint32_t> triangle_to_polygon;
    bool operator==(const MeshAttributes&) const = default;
};

/// What a reader did beyond copying the data.
struct ReadReport
{
    MeshFormat format = MeshFormat::Off;
    std::optional<PlyEncoding> ply_encoding;  ///< set for PLY files
    bool stl_binary = false;                  ///< set for binary STL files
    std::uint64_t polygons = 0;               ///< polygons in the file
    std::uint64_t triangulated_polygons = 0;  ///< polygons with > 3 corners
    std::uint64_t stl_corners = 0;            ///< corners before welding (STL)
    std::uint64_t welded_vertices = 0;  ///< corners merged by welding (STL)
    std::vector<std::string> warnings;  ///< one line each
};

/// A mesh as read from a file.
struct MeshFile
{
    TriangleMesh mesh;
    MeshAttributes attributes;
    ReadReport report;
};

/// Limits that protect against hostile or absurd files. Counts are checked
/// against these and against the bytes left before anything is allocated.
struct ReadOptions
{
    std::uint64_t max_vertices = std::uint64_t{1} << 31;  ///< [1, 2^32)
    std::uint64_t max_faces = std::uint64_t{1} << 31;     ///< [1, 2^32)
    std::uint64_t max_bytes = std::uint64_t{1} << 34;     ///< file size limit
    /// Integer per-face PLY property read into MeshAttributes::face_labels.
    std::string face_label_property = "label";
    /// Throws InvalidOptions naming the field if a limit is zero or too large.
    void validate() const;
};

/// How writers encode numbers.
struct WriteOptions
{
    /// Decimal digits after the point (`%.Kf`) for ASCII formats; unset means
    /// shortest round-trip representation (bit-identical on reading back).
    std::optional<int> precision;
    /// PLY body encoding.
    PlyEncoding ply_encoding = PlyEncoding::BinaryLittleEndian;
    /// STL: binary (default) or ASCII.
    bool stl_binary = true;
    /// Throws InvalidOptions if precision is outside [0, 17].
    void validate() const;
};

/// The format implied by a file name's extension (case-insensitive).
/// \throw InputError if the extension is not .off, .obj, .ply or .stl.
[[nodiscard]] MeshFormat format_from_path(const std::filesystem::path& path);

/// Reads a whole file into memory after checking its size against
/// `max_bytes` (for instance to hash the bytes a reader then parses with
/// read_mesh_from_bytes(), so that both see the same content).
/// \throw IoError if it cannot be opened or read.
/// \throw InputError if it is larger than `max_bytes`.
[[nodiscard]] std::string read_file_bytes(const std::filesystem::path& path,
                                          std::uint64_t max_bytes);

/// Reads a mesh file, choosing the reader by extension.
/// \throw InputError naming the file, the line or byte offset and the problem.
/// \throw IoError if the file cannot be opened.
[[nodiscard]] MeshFile read_mesh(const std::filesystem::path& path,
                                 const ReadOptions& opt = {});

/// Parses mesh bytes already in memory; `name` is used in messages only.
[[nodiscard]] MeshFile read_mesh_from_bytes(std::string_view bytes,
                                            MeshFormat format,
                                            const std::filesystem::path& name,
                                            const ReadOptions& opt = {});

/// Writes a mesh atomically, choosing the format by extension. Attributes the
/// format can carry are written (PLY: colours and labels; OFF: face colours);
/// a warning is returned for each that it cannot carry.
/// \throw IoError on failure, leaving any old file untouched.
std::vector<std::string> write_mesh(const std::filesystem::path& path,
                                    const TriangleMesh& mesh,
                                    const MeshAttributes& attributes = {},
                                    const WriteOptions& opt = {});

/// Serialises a mesh to bytes in the given format (what write_mesh writes).
[[nodiscard]] std::string mesh_to_bytes(const TriangleMesh& mesh,
                                        const MeshAttributes& attributes,
                                        MeshFormat format,
                                        const WriteOptions& opt = {});

/// Reads a Princeton Segmentation Benchmark .seg file: one integer label per
/// face per line.
/// \param expected_faces [in] if set, the number of labels the file must hold
/// \throw InputError on a non-integer line or a count mismatch.
[[nodiscard]] std::vector<std::int32_t> read_seg(
    const std::filesystem::path& path,
    std::optional<std::size_t> expected_faces = std::nullopt);

/// Writes one label per line, atomically.
void write_seg(const std::filesystem::path& path,
               std::span<const std::int32_t> labels);

}  // namespace salient::mesh
