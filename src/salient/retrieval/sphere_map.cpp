// SPDX-License-Identifier: GPL-3.0-or-later
// The sphere map of §3.2.3: input checks, the choice of path (genus 0,
// handles cut, proxy), the map's quality, and the point transfer that the
// descriptors of eq. (3.1) use (a face's point, a part's centre of mass on
// the sphere).
#include "salient/retrieval/sphere_map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "salient/core/clock.h"
#include "salient/core/error.h"
#include "salient/retrieval/detail/sphere_internal.h"

namespace salient::retrieval {
namespace {

using Eigen::Vector3d;

constexpr double kMaxLevelGrowth = 16.0;
constexpr int kMaxSweepsLimit = 1000;
constexpr double kMaxAreaWeight = 1000.0;
constexpr std::size_t kMaxHandlesLimit = 100000;
constexpr int kMaxProxySubdivisions = 7;
constexpr int kMaxProxyIterations = 1000;
constexpr double kFourPi = 4.0 * std::numbers::pi;
// Fraction of the faces at the 95th percentile of the distortion.
constexpr double kDistortionQuantile = 0.95;

std::string text(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

bool has_repeated_vertex(const mesh::Triangle& t)
{
    return t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
}

// Checked before anything else touches the coordinates.
void check_coordinates(const mesh::TriangleMesh& mesh)
{
    if (mesh.face_count() == 0)
    {
        throw InputError("sphere map: the mesh has no faces");
    }
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v)
    {
        if (!mesh::all_finite(mesh.positions[v]))
        {
            throw InputError("sphere map: vertex " + std::to_string(v) +
                             " has a coordinate that is not finite");
        }
    }
}

void check_input(const mesh::TriangleMesh& mesh, const mesh::Topology& topology)
{
    check_coordinates(mesh);
    if (topology.face_count() != mesh.face_count() ||
        topology.vertex_count() != mesh.vertex_count())
    {
        throw InputError("sphere map: the topology has " +
                         std::to_string(topology.face_count()) + " faces and " +
                         std::to_string(topology.vertex_count()) +
                         " vertices, the mesh " +
                         std::to_string(mesh.face_count()) + " and " +
                         std::to_string(mesh.vertex_count()));
    }
    if (!(mesh::surface_area(mesh) > 0.0))
    {
        throw InputError("sphere map: the surface area is zero");
    }
}

// The path for this mesh, and its genus when it has one.
SphereMapPath choose_path(const mesh::TriangleMesh& mesh,
                          const mesh::Topology& topology,
                          const SphereMapOptions& options,
                          SphereMapStats& stats)
{
    const std::span<const mesh::ComponentInfo> comps = topology.components();
    stats.components = comps.size();
    if (comps.size() != 1 || !comps[0].is_manifold || !comps[0].is_oriented ||
        !comps[0].genus)
    {
        return SphereMapPath::Proxy;
    }
    // a face with a repeated vertex takes its vertices' images, which exist
    // only if other faces use them
    for (const FaceId f : topology.faces_with_repeated_vertex())
    {
        for (const VertexId v : mesh.face(f))
        {
            if (topology.vertex_kind(v) == mesh::VertexKind::Isolated)
            {
                return SphereMapPath::Proxy;
            }
        }
    }
    const mesh::ComponentInfo& c = comps[0];
    stats.genus = *c.genus;
    if (c.is_closed && *c.genus == 0)
    {
        return SphereMapPath::Genus0;
    }
    const auto repairs = static_cast<std::size_t>(*c.genus) + c.boundary_loops;
    if (options.non_genus0 == NonGenus0Policy::CutHandles &&
        repairs <= options.max_handles)
    {
        return SphereMapPath::CutHandles;
    }
    return SphereMapPath::Proxy;
}

// Face areas on the sphere and the quality figures of SphereMapStats.
void measure(const mesh::TriangleMesh& mesh, SphereMap& map)
{
    const std::size_t nf = mesh.face_count();
    map.face_areas.assign(nf, 0.0);
    const double total_area = mesh::surface_area(mesh);
    double signed_total = 0.0;
    Vector3d moment = Vector3d::Zero();
    std::vector<double> distortion;
    distortion.reserve(nf);
    SphereMapStats& st = map.stats;
    st.flipped_faces = 0;
    st.collapsed_faces = 0;
    for (std::size_t f = 0; f < nf; ++f)
    {
        const std::array<std::uint32_t, 3>& c = map.corners[f];
        const Vector3d& a = map.positions[c[0]];
        const Vector3d& b = map.positions[c[1]];
        const Vector3d& d = map.positions[c[2]];
        const double area = spherical_triangle_area(a, b, d);
        map.face_areas[f] = std::abs(area);
        if (has_repeated_vertex(mesh.faces[f]))
        {
            continue;
        }
        signed_total += area;
        if (!(area > 0.0))
        {
            ++st.flipped_faces;
        }
        if (std::abs(area) < kCollapsedAreaFraction * kFourPi)
        {
            ++st.collapsed_faces;
        }
        const double surface =
            mesh::face_area(mesh, FaceId(static_cast<std::uint32_t>(f)));
        if (surface > 0.0)
        {
            const double sphere_fraction =
                std::max(std::abs(area), std::numeric_limits<double>::min()) /
                kFourPi;
            distortion.push_back(
                std::abs(std::log(sphere_fraction / (surface / total_area))));
            const Vector3d m = a + b + d;
            if (m.squaredNorm() > 0.0)
            {
                moment += surface * m.normalized();
            }
        }
    }
    st.coverage = signed_total / kFourPi;
    st.centroid_norm = moment.norm() / total_area;
    if (!distortion.empty())
    {
        double sum = 0.0;
        for (const double x : distortion)
        {
            sum += x;
        }
        st.area_distortion_mean = sum / static_cast<double>(distortion.size());
        const auto k = static_cast<std::size_t>(std::floor(
            kDistortionQuantile * static_cast<double>(distortion.size() - 1)));
        std::nth_element(distortion.begin(),
                         distortion.begin() + static_cast<std::ptrdiff_t>(k),
                         distortion.end());
        st.area_distortion_p95 = distortion[k];
    }
}

// The input faces as corner triples into the input's own vertices.
void identity_corners(const mesh::TriangleMesh& mesh, SphereMap& map)
{
    for (std::size_t f = 0; f < mesh.face_count(); ++f)
    {
        const mesh::Triangle& t = mesh.faces[f];
        map.corners[f] = {t[0].value(), t[1].value(), t[2].value()};
    }
}

void map_genus0_path(const mesh::TriangleMesh& mesh,
                     const SphereMapOptions& options, SphereMap& map)
{
    // the surface: every face but those with a repeated vertex
    identity_corners(mesh, map);
    std::vector<detail::Tri> faces;
    faces.reserve(mesh.face_count());
    for (std::size_t f = 0; f < mesh.face_count(); ++f)
    {
        if (!has_repeated_vertex(mesh.faces[f]))
        {
            faces.push_back(map.corners[f]);
        }
    }
    detail::Genus0Map g = detail::map_genus0(mesh.positions, faces, options);
    map.positions = std::move(g.sphere);
    map.stats.levels = g.levels;
    map.stats.stretch = g.stretch;
}

void map_cut_path(const mesh::TriangleMesh& mesh,
                  const mesh::Topology& topology,
                  const SphereMapOptions& options, SphereMap& map)
{
    const detail::Genus0Surface surface = detail::make_genus0(mesh, topology);
    std::vector<detail::Tri> faces;
    faces.reserve(surface.surface_faces.size());
    for (const std::uint32_t f : surface.surface_faces)
    {
        faces.push_back(surface.faces[f]);
    }
    detail::Genus0Map g = detail::map_genus0(surface.positions, faces, options);
    for (std::size_t f = 0; f < mesh.face_count(); ++f)
    {
        map.corners[f] = surface.faces[f];
    }
    map.positions = std::move(g.sphere);
    map.stats.levels = g.levels;
    map.stats.stretch = g.stretch;
    map.stats.holes_filled = surface.holes_filled;
    map.stats.handles_cut = surface.handles_cut;
}

void map_proxy_path(const mesh::TriangleMesh& mesh,
                    const SphereMapOptions& options, SphereMap& map)
{
    detail::ProxyMap p = detail::map_by_proxy(mesh, options);
    identity_corners(mesh, map);
    map.positions = std::move(p.vertex_images);
    map.stats.levels = p.levels;
    map.stats.stretch = p.stretch;
}

void check_face(const SphereMap& map, FaceId f)
{
    if (!f.is_valid() || f.value() >= map.corners.size())
    {
        throw InputError("sphere map: face " + std::to_string(f.value()) +
                         " out of range [0, " +
                         std::to_string(map.corners.size()) + ")");
    }
}

}  // namespace

std::string_view to_string(SphereMapPath path)
{
    switch (path)
    {
        case SphereMapPath::Genus0:
            return "genus0";
        case SphereMapPath::CutHandles:
            return "cut";
        case SphereMapPath::Proxy:
            return "proxy";
    }
    return "unknown";
}

void SphereMapOptions::validate() const
{
    // isnan first: an ordered comparison with NaN raises FE_INVALID
    if (std::isnan(level_growth) ||
        !(level_growth > 1.0 && level_growth <= kMaxLevelGrowth))
    {
        throw InvalidOptions("SphereMapOptions::level_growth = " +
                             text(level_growth) + ": must be in (1, 16]");
    }
    if (max_sweeps < 1 || max_sweeps > kMaxSweepsLimit)
    {
        throw InvalidOptions(
            "SphereMapOptions::max_sweeps = " + std::to_string(max_sweeps) +
            ": must be in [1, 1000]");
    }
    if (std::isnan(sweep_tolerance) ||
        !(sweep_tolerance >= 0.0 && sweep_tolerance < 1.0))
    {
        throw InvalidOptions("SphereMapOptions::sweep_tolerance = " +
                             text(sweep_tolerance) + ": must be in [0, 1)");
    }
    if (std::isnan(area_weight) ||
        !(area_weight >= 0.0 && area_weight <= kMaxAreaWeight))
    {
        throw InvalidOptions("SphereMapOptions::area_weight = " +
                             text(area_weight) + ": must be in [0, 1000]");
    }
    if (centering != Centering::None && centering != Centering::Mobius)
    {
        throw InvalidOptions("SphereMapOptions::centering = " +
                             std::to_string(static_cast<int>(centering)) +
                             ": not a Centering value");
    }
    if (non_genus0 != NonGenus0Policy::CutHandles &&
        non_genus0 != NonGenus0Policy::Proxy)
    {
        throw InvalidOptions("SphereMapOptions::non_genus0 = " +
                             std::to_string(static_cast<int>(non_genus0)) +
                             ": not a NonGenus0Policy value");
    }
    if (max_handles > kMaxHandlesLimit)
    {
        throw InvalidOptions(
            "SphereMapOptions::max_handles = " + std::to_string(max_handles) +
            ": must be in [0, 100000]");
    }
    if (proxy_subdivisions < 1 || proxy_subdivisions > kMaxProxySubdivisions)
    {
        throw InvalidOptions("SphereMapOptions::proxy_subdivisions = " +
                             std::to_string(proxy_subdivisions) +
                             ": must be in [1, 7]");
    }
    if (proxy_iterations < 1 || proxy_iterations > kMaxProxyIterations)
    {
        throw InvalidOptions("SphereMapOptions::proxy_iterations = " +
                             std::to_string(proxy_iterations) +
                             ": must be in [1, 1000]");
    }
}

SphereMap map_to_sphere(const mesh::TriangleMesh& mesh,
                        const mesh::Topology& topology,
                        const SphereMapOptions& options)
{
    const auto t0 = Clock::now();
    options.validate();
    check_input(mesh, topology);
    SphereMap map;
    // 1. the path this mesh takes
    map.path = choose_path(mesh, topology, options, map.stats);
    map.corners.resize(mesh.face_count());
    // 2. the map. Choice: should the stretch map ever fail (not seen on any
    // test or benchmark mesh), the mesh still gets one through the proxy.
    try
    {
        if (map.path == SphereMapPath::Genus0)
        {
            map_genus0_path(mesh, options, map);
        }
        else if (map.path == SphereMapPath::CutHandles)
        {
            map_cut_path(mesh, topology, options, map);
        }
    }
    catch (const NumericalError&)
    {
        map.path = SphereMapPath::Proxy;
        map.stats.holes_filled = 0;
        map.stats.handles_cut = 0;
    }
    if (map.path == SphereMapPath::Proxy)
    {
        map_proxy_path(mesh, options, map);
    }
    // 3. its quality
    measure(mesh, map);
    map.stats.seconds = seconds_since(t0);
    return map;
}

SphereMap map_to_sphere(const mesh::TriangleMesh& mesh,
                        const SphereMapOptions& options)
{
    options.validate();
    check_coordinates(mesh);
    return map_to_sphere(mesh, mesh::build_topology(mesh), options);
}

double spherical_triangle_area(const Vector3d& a, const Vector3d& b,
                               const Vector3d& c)
{
    // tan(E / 2) = det(a, b, c) / (1 + a.b + b.c + c.a), the determinant
    // from edge differences so that it stays accurate for small triangles.
    const double det = (b - a).cross(c - a).dot(a);
    const double den = 1.0 + a.dot(b) + b.dot(c) + c.dot(a);
    return 2.0 * std::atan2(det, den);
}

Vector3d sphere_point(const SphereMap& map, FaceId f,
                      const Vector3d& barycentric)
{
    check_face(map, f);
    if (!mesh::all_finite(barycentric))
    {
        throw InputError("sphere map: barycentric coordinates of face " +
                         std::to_string(f.value()) + " are not finite");
    }
    const std::array<std::uint32_t, 3>& c = map.corners[f.value()];
    const Vector3d s = barycentric(0) * map.positions[c[0]] +
                       barycentric(1) * map.positions[c[1]] +
                       barycentric(2) * map.positions[c[2]];
    const double n = s.norm();
    return n > 0.0 ? Vector3d(s / n) : map.positions[c[0]];
}

Vector3d face_centre_on_sphere(const SphereMap& map, FaceId f)
{
    return sphere_point(map, f, Vector3d::Constant(1.0 / 3.0));
}

SphereRegion region_on_sphere(const SphereMap& map,
                              std::span<const FaceId> faces)
{
    SphereRegion r;
    Vector3d moment = Vector3d::Zero();
    double area = 0.0;
    double largest = -1.0;
    FaceId largest_face;
    for (const FaceId f : faces)
    {
        check_face(map, f);
        const double a = map.face_areas[f.value()];
        moment += a * face_centre_on_sphere(map, f);
        area += a;
        if (a > largest)
        {
            largest = a;
            largest_face = f;
        }
    }
    r.face_count = faces.size();
    r.area_fraction = area / kFourPi;
    if (faces.empty())
    {
        return r;
    }
    const double n = moment.norm();
    r.centre = n > kCollapsedAreaFraction * std::max(area, 1e-300)
                   ? Vector3d(moment / n)
                   : face_centre_on_sphere(map, largest_face);
    return r;
}

std::vector<SphereRegion> part_regions(const SphereMap& map,
                                       std::span<const std::int32_t> labels,
                                       std::size_t part_count)
{
    if (labels.size() != map.corners.size())
    {
        throw InputError("sphere map: " + std::to_string(labels.size()) +
                         " labels for " + std::to_string(map.corners.size()) +
                         " faces");
    }
    std::vector<Vector3d> moment(part_count, Vector3d::Zero());
    std::vector<double> largest(part_count, -1.0);
    std::vector<FaceId> largest_face(part_count);
    std::vector<SphereRegion> out(part_count);
    for (std::size_t f = 0; f < labels.size(); ++f)
    {
        const std::int32_t label = labels[f];
        if (label < 0)
        {
            continue;
        }
        const auto k = static_cast<std::size_t>(label);
        if (k >= part_count)
        {
            throw InputError("sphere map: face " + std::to_string(f) +
                             " has label " + std::to_string(label) +
                             ", but there are " + std::to_string(part_count) +
                             " parts");
        }
        const FaceId id(static_cast<std::uint32_t>(f));
        const double a = map.face_areas[f];
        moment[k] += a * face_centre_on_sphere(map, id);
        out[k].area_fraction += a;
        ++out[k].face_count;
        if (a > largest[k])
        {
            largest[k] = a;
            largest_face[k] = id;
        }
    }
    for (std::size_t k = 0; k < part_count; ++k)
    {
        const double area = out[k].area_fraction;
        out[k].area_fraction = area / kFourPi;
        if (out[k].face_count == 0)
        {
            continue;
        }
        const double n = moment[k].norm();
        out[k].centre = n > kCollapsedAreaFraction * std::max(area, 1e-300)
                            ? Vector3d(moment[k] / n)
                            : face_centre_on_sphere(map, largest_face[k]);
    }
    return out;
}

}  // namespace salient::retrieval
