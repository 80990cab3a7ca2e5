// SPDX-License-Identifier: GPL-3.0-or-later
// CGAL's Shape Diameter Function segmentation as a baseline (the issue's
// `--method sdf`): convert once to a CGAL::Surface_mesh, run
// CGAL::sdf_values and CGAL::segmentation_from_sdf_values with vector-backed
// property maps, and copy the labels back in our face order.
#include "salient/decompose/sdf_baseline.h"

#include <numbers>
#include <string>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/mesh_segmentation.h>

#include "salient/core/assert.h"
#include "salient/core/clock.h"
#include "salient/core/error.h"

namespace salient::decompose {
namespace {

// The kernel of CGAL's own segmentation examples.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;

constexpr std::size_t kMaxRays = 1000;
constexpr std::size_t kMaxClusters = 64;
constexpr double kMaxSmoothingLambda = 10.0;

// Our mesh as a Surface_mesh with the same vertex and face indices: vertex
// i is vertex_index(i), face f is face_index(f).
CgalMesh to_surface_mesh(const mesh::TriangleMesh& m)
{
    CgalMesh sm;
    sm.reserve(static_cast<CgalMesh::size_type>(m.vertex_count()),
               static_cast<CgalMesh::size_type>(3 * m.face_count() / 2),
               static_cast<CgalMesh::size_type>(m.face_count()));
    for (const Eigen::Vector3d& p : m.positions)
    {
        sm.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z()));
    }
    for (std::size_t f = 0; f < m.face_count(); ++f)
    {
        const mesh::Triangle& t = m.faces[f];
        for (const VertexId v : t)
        {
            if (v.value() >= m.vertex_count())
            {
                throw InputError(
                    "face " + std::to_string(f) + " uses vertex " +
                    std::to_string(v.value()) + ", but the mesh has " +
                    std::to_string(m.vertex_count()) + " vertices");
            }
        }
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
        {
            throw InputError("face " + std::to_string(f) +
                             " repeats a vertex; the SDF segmentation needs a "
                             "halfedge mesh");
        }
        const CgalMesh::Face_index added =
            sm.add_face(CgalMesh::Vertex_index(t[0].value()),
                        CgalMesh::Vertex_index(t[1].value()),
                        CgalMesh::Vertex_index(t[2].value()));
        if (added == CgalMesh::null_face())
        {
            throw InputError(
                "face " + std::to_string(f) +
                " cannot be added to a halfedge mesh (an edge with more than "
                "two faces, or faces oriented inconsistently); the SDF "
                "segmentation needs a manifold, oriented mesh");
        }
        SALIENT_ASSERT(static_cast<std::size_t>(added) == f,
                       "Surface_mesh numbers faces in insertion order");
    }
    return sm;
}

}  // namespace

void SdfOptions::validate() const
{
    if (!(cone_angle_rad > 0.0 && cone_angle_rad < std::numbers::pi))
    {
        throw InvalidOptions(
            "sdf.cone_angle_rad = " + std::to_string(cone_angle_rad) +
            " is outside (0, pi)");
    }
    if (rays < 1 || rays > kMaxRays)
    {
        throw InvalidOptions("sdf.rays = " + std::to_string(rays) +
                             " is outside [1, " + std::to_string(kMaxRays) +
                             "]");
    }
    if (clusters < 1 || clusters > kMaxClusters)
    {
        throw InvalidOptions("sdf.clusters = " + std::to_string(clusters) +
                             " is outside [1, " + std::to_string(kMaxClusters) +
                             "]");
    }
    if (!(smoothing_lambda >= 0.0 && smoothing_lambda <= kMaxSmoothingLambda))
    {
        throw InvalidOptions(
            "sdf.smoothing_lambda = " + std::to_string(smoothing_lambda) +
            " is outside [0, 10]");
    }
}

SdfSegmentation segment_by_sdf(const mesh::TriangleMesh& mesh,
                               const SdfOptions& opt)
{
    opt.validate();
    if (mesh.face_count() < opt.clusters)
    {
        throw InputError("the SDF segmentation needs at least " +
                         std::to_string(opt.clusters) +
                         " faces (one per cluster), the mesh has " +
                         std::to_string(mesh.face_count()));
    }
    const Clock::time_point start = Clock::now();
    SdfSegmentation out;

    // convert once, at the module boundary
    CgalMesh sm = to_surface_mesh(mesh);
    using Face = CgalMesh::Face_index;
    auto sdf_map = sm.add_property_map<Face, double>("f:sdf", 0.0).first;
    auto segment_map =
        sm.add_property_map<Face, std::size_t>("f:segment", 0).first;

    // SDF per face: rays in a cone opposite the normal, then CGAL's
    // post-processing (bilateral smoothing, linear normalisation to [0, 1])
    const Clock::time_point sdf_start = Clock::now();
    CGAL::sdf_values(sm, sdf_map, opt.cone_angle_rad, opt.rays, true);
    out.sdf_seconds = seconds_since(sdf_start);

    // soft clustering (GMM on log-normalised SDF) and the alpha-expansion
    // graph cut; segments are connected regions of one cluster
    const Clock::time_point seg_start = Clock::now();
    out.segment_count = CGAL::segmentation_from_sdf_values(
        sm, sdf_map, segment_map, opt.clusters, opt.smoothing_lambda, false);
    out.segmentation_seconds = seconds_since(seg_start);

    out.labels.resize(mesh.face_count());
    out.sdf.resize(mesh.face_count());
    for (std::size_t f = 0; f < mesh.face_count(); ++f)
    {
        const Face face(static_cast<CgalMesh::size_type>(f));
        out.labels[f] = static_cast<std::int32_t>(segment_map[face]);
        out.sdf[f] = sdf_map[face];
        SALIENT_ASSERT(segment_map[face] < out.segment_count,
                       "CGAL segment ids lie in [0, segment count)");
    }
    out.total_seconds = seconds_since(start);
    return out;
}

}  // namespace salient::decompose
