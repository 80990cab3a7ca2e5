// SPDX-License-Identifier: GPL-3.0-or-later
// Format dispatch for the mesh readers and writers (mesh/io.h), option
// validation, whole-file reading with a size limit, and the checks every
// writer relies on (finite positions, indices in range, attribute sizes).
#include "salient/mesh/io.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>

#include "salient/core/atomic_file.h"
#include "salient/core/error.h"
#include "salient/mesh/detail/io_formats.h"

namespace salient::mesh {
namespace {

constexpr std::uint64_t kMaxIndexable = std::uint64_t{1} << 32;

std::string lower_ascii(std::string s)
{
    for (char& c : s)
    {
        if (c >= 'A' && c <= 'Z')
        {
            c = static_cast<char>(c - 'A' + 'a');
        }
    }
    return s;
}

void check_attribute_size(std::size_t have, std::size_t want, const char* field,
                          const char* element)
{
    if (have != 0 && have != want)
    {
        throw InputError("mesh attributes: " + std::string(field) + " has " +
                         std::to_string(have) + " entries, the mesh has " +
                         std::to_string(want) + " " + element);
    }
}

// Writers print what they are given; these checks make sure that what they
// print can be read back (no NaN text, no dangling indices).
void check_writable(const TriangleMesh& mesh, const MeshAttributes& attr)
{
    if (mesh.vertex_count() >= kMaxIndexable)
    {
        throw InputError("mesh has " + std::to_string(mesh.vertex_count()) +
                         " vertices, more than 32-bit indices can address");
    }
    for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    {
        const Eigen::Vector3d& p = mesh.positions[v];
        if (!std::isfinite(p.x()) || !std::isfinite(p.y()) ||
            !std::isfinite(p.z()))
        {
            throw InputError("mesh vertex " + std::to_string(v) +
                             " has a non-finite coordinate; not writing it");
        }
    }
    for (std::size_t f = 0; f < mesh.faces.size(); ++f)
    {
        for (const VertexId v : mesh.faces[f])
        {
            if (v.value() >= mesh.vertex_count())
            {
                throw InputError("mesh face " + std::to_string(f) +
                                 ": vertex index " + std::to_string(v.value()) +
                                 " out of range [0, " +
                                 std::to_string(mesh.vertex_count()) + ")");
            }
        }
    }
    check_attribute_size(attr.vertex_colors.size(), mesh.vertex_count(),
                         "vertex_colors", "vertices");
    check_attribute_size(attr.face_colors.size(), mesh.face_count(),
                         "face_colors", "faces");
    check_attribute_size(attr.face_labels.size(), mesh.face_count(),
                         "face_labels", "faces");
    check_attribute_size(attr.triangle_to_polygon.size(), mesh.face_count(),
                         "triangle_to_polygon", "faces");
}

std::string serialise(const TriangleMesh& mesh, const MeshAttributes& attr,
                      MeshFormat format, const WriteOptions& opt,
                      std::vector<std::string>& warnings)
{
    opt.validate();
    check_writable(mesh, attr);
    switch (format)
    {
        case MeshFormat::Off:
            return detail::write_off(mesh, attr, opt, warnings);
        case MeshFormat::Obj:
            return detail::write_obj(mesh, attr, opt, warnings);
        case MeshFormat::Ply:
            return detail::write_ply(mesh, attr, opt, warnings);
        case MeshFormat::Stl:
            return detail::write_stl(mesh, attr, opt, warnings);
    }
    SALIENT_ASSERT(false, "unknown MeshFormat");
    return {};
}

}  // namespace

std::string read_file_bytes(const std::filesystem::path& path,
                            std::uint64_t max_bytes)
{
    std::error_code ec;
    const std::filesystem::file_status st = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(st))
    {
        throw IoError(path.string() + ": cannot open: " +
                      (ec ? ec.message() : std::string("no such file")));
    }
    if (std::filesystem::is_directory(st))
    {
        throw IoError(path.string() + ": cannot open: is a directory");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in)
    {
        throw IoError(path.string() + ": cannot open: " + std::strerror(errno));
    }
    // Size from the open stream, so that a regular file is checked against
    // the limit before its bytes are allocated.
    in.seekg(0, std::ios::end);
    const std::streamoff end = in.tellg();
    in.seekg(0, std::ios::beg);
    if (end < 0)
    {
        throw IoError(path.string() + ": cannot determine the file size");
    }
    const auto size = static_cast<std::uint64_t>(end);
    if (size > max_bytes)
    {
        throw InputError(path, {},
                         "file size " + std::to_string(size) +
                             " bytes exceeds the limit max_bytes = " +
                             std::to_string(max_bytes));
    }
    std::string bytes(static_cast<std::size_t>(size), '\0');
    in.read(bytes.data(), static_cast<std::streamsize>(size));
    if (static_cast<std::uint64_t>(in.gcount()) != size)
    {
        throw IoError(path.string() + ": read failed after " +
                      std::to_string(in.gcount()) + " of " +
                      std::to_string(size) + " bytes");
    }
    return bytes;
}

void ReadOptions::validate() const
{
    const auto check_limit = [](std::uint64_t value, const char* field) {
        if (value == 0 || value >= kMaxIndexable)
        {
            throw InvalidOptions("ReadOptions::" + std::string(field) + " = " +
                                 std::to_string(value) +
                                 " is outside [1, 2^32)");
        }
    };
    check_limit(max_vertices, "max_vertices");
    check_limit(max_faces, "max_faces");
    if (max_bytes == 0)
    {
        throw InvalidOptions("ReadOptions::max_bytes = 0 must be positive");
    }
}

void WriteOptions::validate() const
{
    if (precision && (*precision < 0 || *precision > 17))
    {
        throw InvalidOptions(
            "WriteOptions::precision = " + std::to_string(*precision) +
            " is outside [0, 17]");
    }
}

MeshFormat format_from_path(const std::filesystem::path& path)
{
    const std::string ext = lower_ascii(path.extension().string());
    if (ext == ".off")
    {
        return MeshFormat::Off;
    }
    if (ext == ".obj")
    {
        return MeshFormat::Obj;
    }
    if (ext == ".ply")
    {
        return MeshFormat::Ply;
    }
    if (ext == ".stl")
    {
        return MeshFormat::Stl;
    }
    throw InputError(path, {},
                     "unknown mesh file extension '" +
                         path.extension().string() +
                         "' (expected .off, .obj, .ply or .stl)");
}

MeshFile read_mesh(const std::filesystem::path& path, const ReadOptions& opt)
{
    opt.validate();
    const MeshFormat format = format_from_path(path);
    const std::string bytes = read_file_bytes(path, opt.max_bytes);
    return read_mesh_from_bytes(bytes, format, path, opt);
}

MeshFile read_mesh_from_bytes(std::string_view bytes, MeshFormat format,
                              const std::filesystem::path& name,
                              const ReadOptions& opt)
{
    opt.validate();
    if (bytes.size() > opt.max_bytes)
    {
        throw InputError(name, {},
                         "input size " + std::to_string(bytes.size()) +
                             " bytes exceeds the limit max_bytes = " +
                             std::to_string(opt.max_bytes));
    }
    if (bytes.empty())
    {
        throw InputError(name, {}, "empty file");
    }
    MeshFile out;
    switch (format)
    {
        case MeshFormat::Off:
            out = detail::read_off(bytes, name, opt);
            break;
        case MeshFormat::Obj:
            out = detail::read_obj(bytes, name, opt);
            break;
        case MeshFormat::Ply:
            out = detail::read_ply(bytes, name, opt);
            break;
        case MeshFormat::Stl:
            out = detail::read_stl(bytes, name, opt);
            break;
    }
    out.report.format = format;
    return out;
}

std::vector<std::string> write_mesh(const std::filesystem::path& path,
                                    const TriangleMesh& mesh,
                                    const MeshAttributes& attributes,
                                    const WriteOptions& opt)
{
    const MeshFormat format = format_from_path(path);
    std::vector<std::string> warnings;
    // Serialise in full before the file is created (nothing half-written).
    const std::string bytes =
        serialise(mesh, attributes, format, opt, warnings);
    write_file_atomically(path, bytes);
    return warnings;
}

std::string mesh_to_bytes(const TriangleMesh& mesh,
                          const MeshAttributes& attributes, MeshFormat format,
                          const WriteOptions& opt)
{
    std::vector<std::string> warnings;
    return serialise(mesh, attributes, format, opt, warnings);
}

}  // namespace salient::mesh
