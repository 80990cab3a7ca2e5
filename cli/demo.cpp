// SPDX-License-Identifier: GPL-3.0-or-later
// `salient demo [-o DIR]`: generates the built-in test shapes, runs every
// analysis that exists on them, writes the results into DIR and prints a
// summary with the paths.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/colours.h"
#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "salient/core/atomic_file.h"
#include "salient/core/clock.h"
#include "salient/core/error.h"
#include "salient/decompose/decomposition.h"
#include "salient/decompose/segmentation_metrics.h"
#include "salient/mesh/dual_graph.h"
#include "salient/mesh/io.h"
#include "salient/mesh/statistics.h"
#include "salient/mesh/topology.h"
#include "salient/salience/protrusion.h"
#include "salient/shapes/shapes.h"

namespace salient::cli {
namespace {

struct DemoArgs
{
    std::string output = "salient-demo";
    std::size_t faces = 20'000;
};

struct DemoShape
{
    const char* file;
    shapes::Shape shape;
};

std::vector<DemoShape> demo_shapes(std::size_t faces)
{
    const shapes::Resolution res{.target_faces = faces};
    std::vector<DemoShape> out;
    out.push_back({"sphere", shapes::sphere({.resolution = res})});
    out.push_back({"torus", shapes::torus({.resolution = res})});
    out.push_back({"double_torus", shapes::double_torus({.resolution = res})});
    out.push_back(
        {"star3", shapes::star({.limb_count = 3, .resolution = res})});
    out.push_back(
        {"star5", shapes::star({.limb_count = 5, .resolution = res})});
    out.push_back({"animal", shapes::animal({.resolution = res})});
    return out;
}

int run_demo(const DemoArgs& a)
{
    namespace fs = std::filesystem;
    const fs::path root = fs::absolute(a.output);
    std::error_code ec;
    fs::create_directories(root / "shapes", ec);
    if (ec)
    {
        throw IoError(root.string() +
                      ": cannot create directory: " + ec.message());
    }

    std::printf("salient demo: generating built-in shapes (~%zu faces each)\n",
                a.faces);
    std::printf("%-14s %8s %8s %6s %6s %6s %5s %6s %7s %10s\n", "shape",
                "vertices", "faces", "genus", "chi", "truth", "reps", "parts",
                "1-RI", "seconds");
    nlohmann::json summary = nlohmann::json::array();
    for (DemoShape& d : demo_shapes(a.faces))
    {
        const auto t0 = Clock::now();
        const shapes::Shape& s = d.shape;
        mesh::MeshAttributes attributes;
        if (s.label_names.size() > 1)
        {
            attributes.face_labels = s.labels;
        }
        const fs::path mesh_path =
            root / "shapes" / (std::string(d.file) + ".ply");
        mesh::write_mesh(mesh_path, s.mesh, attributes);
        if (s.label_names.size() > 1)
        {
            mesh::write_seg(
                root / "shapes" / (std::string(d.file) + ".truth.seg"),
                s.labels);
        }

        // The whole decomposition (seed ch. 2 and §3.2.2) on the file just
        // written: topology, statistics, the dual graph of §2.2.1,
        // protrusion, salient representatives, parts and their salience.
        const mesh::MeshFile back = mesh::read_mesh(mesh_path);
        const mesh::Topology topology = mesh::build_topology(back.mesh);
        const mesh::MeshStatistics stats =
            mesh::compute_statistics(back.mesh, topology);
        const mesh::DualGraph dual =
            mesh::build_dual_graph(back.mesh, topology);
        const decompose::Decomposition parts =
            decompose::decompose_mesh(back.mesh, topology, dual);
        const salience::ProtrusionResult& protrusion = parts.protrusion;
        std::string protrusion_bytes;
        protrusion_bytes.reserve(protrusion.protrusion.size() * 24);
        for (const double p : protrusion.protrusion)
        {
            protrusion_bytes += std::to_string(p);
            protrusion_bytes += '\n';
        }
        write_file_atomically(
            root / "shapes" / (std::string(d.file) + ".protrusion.txt"),
            protrusion_bytes);
        mesh::write_seg(root / "shapes" / (std::string(d.file) + ".parts.seg"),
                        parts.labels);
        {
            mesh::MeshAttributes coloured;
            coloured.face_labels = parts.labels;
            for (const std::int32_t l : parts.labels)
            {
                coloured.face_colors.push_back(label_colour(l));
            }
            mesh::write_mesh(
                root / "shapes" / (std::string(d.file) + ".parts.ply"),
                back.mesh, coloured);
        }
        const double rand_error =
            decompose::compare_segmentations(back.mesh, parts.labels, s.labels)
                .rand_index_error;
        nlohmann::json rep_json = nlohmann::json::array();
        std::size_t rep_count = 0;
        for (const decompose::RepresentativeTrace& t : parts.traces)
        {
            const salience::Representative& r = t.representative;
            rep_count +=
                t.status == decompose::RepresentativeStatus::Kept ? 1 : 0;
            rep_json.push_back(
                {{"face", r.face.value()},
                 {"protrusion", r.protrusion},
                 {"prominence", r.prominence},
                 {"position", {r.position.x(), r.position.y(), r.position.z()}},
                 {"status", std::string(decompose::to_string(t.status))},
                 {"part", t.part},
                 {"ground_truth_label",
                  s.labels.empty() ? 0 : s.labels[r.face.value()]}});
        }
        nlohmann::json part_json = nlohmann::json::array();
        for (const decompose::PartSalience& p : parts.salience.parts)
        {
            part_json.push_back({{"label", p.label},
                                 {"faces", p.face_count},
                                 {"protrusion", p.protrusion},
                                 {"boundary_strength", p.boundary_strength},
                                 {"relative_size", p.relative_size}});
        }
        const double seconds = seconds_since(t0);

        const auto& c = stats.components.front();
        const long long genus = c.genus ? *c.genus : -1;
        std::printf("%-14s %8zu %8zu %6lld %6lld %6zu %5zu %6zu %7.4f %10.3f\n",
                    d.file, stats.vertices, stats.faces, genus,
                    static_cast<long long>(c.euler_characteristic),
                    s.label_names.size(), rep_count, parts.parts.size(),
                    rand_error, seconds);
        summary.push_back(
            {{"shape", d.file},
             {"mesh", mesh_path.string()},
             {"vertices", stats.vertices},
             {"faces", stats.faces},
             {"components", stats.components.size()},
             {"genus", genus},
             {"expected_genus", s.genus},
             {"ground_truth_parts", s.label_names.size()},
             {"label_names", s.label_names},
             {"surface_area", stats.surface_area},
             {"mesh_resolution", stats.mesh_resolution},
             {"dual_graph_arcs", dual.arc_count()},
             {"protrusion_max", *std::max_element(protrusion.protrusion.begin(),
                                                  protrusion.protrusion.end())},
             {"representatives", rep_json},
             {"parts", part_json},
             {"rand_index_error_vs_truth", rand_error},
             {"seconds", seconds}});
    }
    write_file_atomically(root / "summary.json", summary.dump(2) + "\n");
    std::printf("results written to %s\n", root.string().c_str());
    return kExitOk;
}

}  // namespace

Runner add_demo_command(CLI::App& root)
{
    auto args = std::make_shared<DemoArgs>();
    CLI::App* cmd = root.add_subcommand(
        "demo",
        "Generate the built-in test shapes, run the analyses on them and "
        "write the results into a folder");
    cmd->add_option("-o,--output", args->output,
                    "Results folder (created if missing)")
        ->capture_default_str();
    cmd->add_option("--faces", args->faces, "Approximate faces per shape")
        ->check(CLI::Range(std::size_t{shapes::kMinTargetFaces},
                           std::size_t{2'000'000}));
    return [args] { return run_demo(*args); };
}

}  // namespace salient::cli
