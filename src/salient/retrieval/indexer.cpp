// SPDX-License-Identifier: GPL-3.0-or-later
// Indexing pipeline (indexer.h): decomposition, sphere map, descriptors,
// D2, store.
#include "salient/retrieval/indexer.h"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <charconv>
#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <system_error>
#include <utility>

#include "salient/core/clock.h"
#include "salient/core/error.h"
#include "salient/decompose/part_salience.h"
#include "salient/mesh/dual_graph.h"
#include "salient/mesh/io.h"
#include "salient/mesh/statistics.h"
#include "salient/mesh/topology.h"

namespace salient::retrieval {
namespace {

std::string number(double v)
{
    std::array<char, 32> buf{};
    const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
    return {buf.data(), r.ptr};
}

// One file between the pipeline's stages.
struct WorkItem
{
    std::filesystem::path path{};
    std::string key{};  // absolute, lexically normal
    std::optional<std::string> label{};
    FileHash hash{};
    // the file's bytes, read once: the ones hashed are the ones described
    std::string bytes{};
    bool is_unchanged = false;
    std::optional<ModelRecord> record{};
    std::string failure{};
    double seconds = 0.0;
};

std::string one_line(std::string s)
{
    std::replace(s.begin(), s.end(), '\n', ' ');
    return s;
}

}  // namespace

std::string descriptor_array_name(Channel channel)
{
    return "descriptor." + std::string(to_string(channel));
}

void DescribeOptions::validate() const
{
    decomposition.validate();
    sphere.validate();
    spread.validate();
    d2.validate();
    mu.validate();
    ratio.validate();
    spectrum.validate();
}

std::string settings_fingerprint(const DescribeOptions& o)
{
    // The decomposition is identified by the two parameter sets salient
    // documents (defaults or faithful); other custom settings are not
    // distinguished, which `--force` covers.
    const bool is_faithful =
        o.decomposition.protrusion.normalization ==
        decompose::DecompositionOptions::faithful().protrusion.normalization;
    std::string s = "description=" + std::to_string(kDescriptionVersion);
    s += ";decomposition=" + std::string(is_faithful ? "faithful" : "default");
    s += ";frequency=" + std::to_string(o.spread.frequency);
    s += ";radius=" + number(o.spread.radius_rad);
    s += ";overlap=" +
         std::string(o.spread.overlap == Overlap::Max ? "max" : "sum");
    s += ";anchor=" + std::string(o.anchor == PartAnchor::Representative
                                      ? "representative"
                                      : "centroid");
    s += ";body=" + std::string(o.include_body ? "yes" : "no");
    s += ";sphere=" + std::to_string(o.sphere.max_sweeps) + "," +
         number(o.sphere.level_growth) + "," +
         std::to_string(static_cast<int>(o.sphere.non_genus0));
    s += ";d2=" + std::to_string(o.d2.pairs) + "," + std::to_string(o.d2.bins) +
         "," + number(o.d2.range) + "," + std::to_string(o.d2.seed) + "," +
         std::to_string(static_cast<int>(o.d2.normalization));
    s += ";mu=" + std::to_string(o.mu.bins) + "," + number(o.mu.range);
    s += ";ratio=" + std::to_string(o.ratio.bins) + "," + number(o.ratio.range);
    s += ";spectrum=" + std::to_string(o.spectrum.eigenvalues);
    return s;
}

void write_settings(ShapeStore& store, const DescribeOptions& o)
{
    store.set_metadata("settings", settings_fingerprint(o));
    store.set_metadata("spread.frequency", std::to_string(o.spread.frequency));
    store.set_metadata("spread.radius_rad", number(o.spread.radius_rad));
    store.set_metadata("spread.overlap",
                       o.spread.overlap == Overlap::Max ? "max" : "sum");
    store.set_metadata("anchor", o.anchor == PartAnchor::Representative
                                     ? "representative"
                                     : "centroid");
    store.set_metadata("include_body", o.include_body ? "1" : "0");
    const bool is_faithful =
        o.decomposition.protrusion.normalization ==
        decompose::DecompositionOptions::faithful().protrusion.normalization;
    store.set_metadata("decomposition", is_faithful ? "faithful" : "default");
    store.set_metadata("d2.pairs", std::to_string(o.d2.pairs));
}

DescribeOptions read_settings(const ShapeStore& store)
{
    DescribeOptions o;
    const auto bad = [&](const std::string& key, const std::string& value) {
        return StoreError(store.path().string() + ": metadata '" + key +
                          "' has a malformed value '" + value + "'");
    };
    const auto get_number = [&](const std::string& key, auto& out) {
        const std::optional<std::string> v = store.metadata(key);
        if (!v)
            return;
        const auto r = std::from_chars(v->data(), v->data() + v->size(), out);
        if (r.ec != std::errc{} || r.ptr != v->data() + v->size())
            throw bad(key, *v);
    };
    get_number("spread.frequency", o.spread.frequency);
    get_number("spread.radius_rad", o.spread.radius_rad);
    get_number("d2.pairs", o.d2.pairs);
    if (const auto v = store.metadata("spread.overlap"))
    {
        if (*v != "max" && *v != "sum")
            throw bad("spread.overlap", *v);
        o.spread.overlap = *v == "max" ? Overlap::Max : Overlap::Sum;
    }
    if (const auto v = store.metadata("anchor"))
    {
        if (*v != "representative" && *v != "centroid")
            throw bad("anchor", *v);
        o.anchor = *v == "representative" ? PartAnchor::Representative
                                          : PartAnchor::Centroid;
    }
    if (const auto v = store.metadata("include_body"))
    {
        if (*v != "0" && *v != "1")
            throw bad("include_body", *v);
        o.include_body = *v == "1";
    }
    if (const auto v = store.metadata("decomposition"))
    {
        if (*v != "faithful" && *v != "default")
            throw bad("decomposition", *v);
        if (*v == "faithful")
            o.decomposition = decompose::DecompositionOptions::faithful();
    }
    try
    {
        o.validate();
    }
    catch (const InvalidOptions& e)
    {
        throw StoreError(store.path().string() +
                         ": stored settings are invalid: " + e.what());
    }
    return o;
}

namespace {

ShapeDescription describe_isolated(const mesh::TriangleMesh& mesh,
                                   const DescribeOptions& options)
{
    options.validate();
    if (mesh.face_count() == 0)
        throw InputError("the mesh has no faces");
    ShapeDescription out;
    ModelRecord& rec = out.record;

    // Beyond the seed: the Laplace–Beltrami spectrum of the whole mesh needs
    // nothing of the other stages, so it may run beside them
    // (DescribeOptions::spectrum_beside). Its exception reaches wait(); if
    // another stage throws first, the group's destructor waits for it
    // (declared after `out`, which it writes, so it ends first).
    const auto spectrum = [&] {
        const auto t_spectrum = Clock::now();
        out.spectrum = compute_laplace_spectrum(mesh, options.spectrum);
        out.spectrum_seconds = seconds_since(t_spectrum);
    };
    tbb::task_group spectrum_task;
    if (options.spectrum_beside)
        spectrum_task.run(spectrum);

    // statistics
    const mesh::Topology topology = mesh::build_topology(mesh);
    const mesh::MeshStatistics stats = mesh::compute_statistics(mesh, topology);
    rec.vertex_count = stats.vertices;
    rec.face_count = stats.faces;
    rec.component_count = static_cast<std::uint32_t>(stats.components.size());
    if (stats.components.size() == 1 && stats.components[0].is_closed &&
        stats.components[0].genus)
        rec.genus = static_cast<std::int32_t>(*stats.components[0].genus);
    rec.area = stats.surface_area;
    if (stats.bounding_box)
        rec.diagonal =
            (stats.bounding_box->max - stats.bounding_box->min).norm();

    // ch. 2: salient parts and their salience (§3.2.2)
    const mesh::DualGraph dual = mesh::build_dual_graph(mesh, topology);
    decompose::DecompositionOptions dopt = options.decomposition;
    dopt.compute_salience = true;
    const decompose::Decomposition dec =
        decompose::decompose_mesh(mesh, topology, dual, dopt);
    out.decomposition_timings = dec.timings;

    // §3.2.3: the sphere, and each part's place on it
    const auto t_sphere = Clock::now();
    const SphereMap map = map_to_sphere(mesh, topology, options.sphere);
    const std::vector<SphereRegion> regions =
        part_regions(map, dec.labels, dec.parts.size());
    out.sphere = map.stats;
    out.sphere_seconds = seconds_since(t_sphere);
    rec.sphere_path = std::string(to_string(map.path));

    for (std::size_t i = 0; i < dec.parts.size(); ++i)
    {
        const decompose::DecomposedPart& dp = dec.parts[i];
        PartRecord p;
        p.is_body = dp.is_body;
        p.face_count = static_cast<std::uint32_t>(dp.face_count);
        p.area_fraction =
            stats.surface_area > 0.0 ? dp.area / stats.surface_area : 0.0;
        if (i < dec.salience.parts.size())
        {
            const decompose::PartSalience& s = dec.salience.parts[i];
            p.protrusion = s.protrusion;
            p.boundary_strength = s.boundary_strength;
            p.relative_size = s.relative_size;
        }
        p.representative_on_sphere =
            face_centre_on_sphere(map, dp.representative);
        p.centroid_on_sphere = regions[i].face_count > 0
                                   ? regions[i].centre
                                   : p.representative_on_sphere;
        rec.parts.push_back(p);
    }
    out.parts = sphere_parts(rec, options.include_body);

    // eq. (3.1): the seed's descriptors, one array per channel
    const DescriptorBuilder builder(options.spread);
    const std::array<Descriptor, kChannelCount> descriptors =
        builder.build_all(out.parts, Spread::Graph, options.anchor);
    for (const Descriptor& d : descriptors)
        rec.arrays.push_back({descriptor_array_name(d.channel), d.values});

    // the D2 baseline (§3.3.3)
    const auto t_d2 = Clock::now();
    out.d2 = compute_d2(mesh, options.d2);
    out.d2_seconds = seconds_since(t_d2);
    const auto add_array = [&](std::string_view name,
                               const std::vector<double>& pdf) {
        NamedArray a{std::string(name), {}};
        a.values.reserve(pdf.size());
        for (const double v : pdf)
            a.values.push_back(static_cast<float>(v));
        rec.arrays.push_back(std::move(a));
    };
    add_array(kD2ArrayName, out.d2.pdf);

    // beyond the seed: the distributions of the decomposition's mu and of
    // the geodesic / Euclidean ratios from its base faces
    const auto t_distributions = Clock::now();
    out.mu =
        compute_mu_distribution(dec.protrusion.mu, dual.areas(), options.mu);
    out.ratio =
        compute_ratio_distribution(dual, dec.protrusion.base_faces,
                                   dec.protrusion.patch_areas, options.ratio);
    out.distribution_seconds = seconds_since(t_distributions);
    add_array(kMuArrayName, out.mu.pdf);
    add_array(kRatioArrayName, out.ratio.pdf);

    if (options.spectrum_beside)
        spectrum_task.wait();
    else
        spectrum();
    add_array(kSpectrumArrayName, out.spectrum.eigenvalues);
    std::sort(rec.arrays.begin(), rec.arrays.end(),
              [](const NamedArray& a, const NamedArray& b) {
                  return a.name < b.name;
              });
    return out;
}

}  // namespace

ShapeDescription describe_mesh(const mesh::TriangleMesh& mesh,
                               const DescribeOptions& options)
{
    // Choice: isolated, so that a thread waiting for this mesh's parallel
    // work (the spectrum beside the decomposition, their parallel loops)
    // takes no task of another mesh described at the same time, which
    // would hold this one up until that task ended (measured with two
    // workers: docs/performance.md).
    return tbb::this_task_arena::isolate(
        [&] { return describe_isolated(mesh, options); });
}

std::vector<SpherePart> sphere_parts(const ModelRecord& model,
                                     bool include_body)
{
    std::vector<SpherePart> parts;
    for (const PartRecord& p : model.parts)
    {
        if (p.is_body && !include_body)
            continue;
        SpherePart s;
        s.representative = p.representative_on_sphere;
        s.centroid = p.centroid_on_sphere;
        s.protrusion = p.protrusion;
        s.boundary_strength = p.boundary_strength;
        s.relative_size = p.relative_size;
        parts.push_back(s);
    }
    return parts;
}

void IndexOptions::validate() const
{
    describe.validate();
}

IndexReport index_files(ShapeStore& store,
                        std::span<const std::filesystem::path> files,
                        const IndexOptions& options)
{
    options.validate();
    const auto t0 = Clock::now();
    const std::string settings = settings_fingerprint(options.describe);
    const std::optional<std::string> stored_settings =
        store.metadata("settings");
    const bool is_same_settings = stored_settings == settings;
    if (!is_same_settings)
        write_settings(store, options.describe);

    IndexReport report;
    // The two serial stages may run at once on different threads; the
    // SQLite connection must only be used by one at a time.
    std::mutex store_mutex;
    std::size_t next = 0;
    std::size_t done = 0;
    const std::size_t jobs =
        options.jobs > 0
            ? options.jobs
            : static_cast<std::size_t>(tbb::info::default_concurrency());
    DescribeOptions describe = options.describe;
    if (jobs > 1 && files.size() > 1)
        describe.spectrum_beside = false;

    // Choice: a TBB pipeline, serial in order at both ends, so files are
    // hashed and stored in input order (row ids and progress do not depend
    // on timing) while up to `jobs` descriptions run at once.
    tbb::parallel_pipeline(
        jobs,
        tbb::make_filter<void, std::shared_ptr<WorkItem>>(
            tbb::filter_mode::serial_in_order,
            [&](tbb::flow_control& fc) -> std::shared_ptr<WorkItem> {
                if (next == files.size())
                {
                    fc.stop();
                    return nullptr;
                }
                auto item = std::make_shared<WorkItem>();
                item->path = files[next++];
                item->key = std::filesystem::absolute(item->path)
                                .lexically_normal()
                                .string();
                const std::string name = item->path.filename().string();
                if (auto it = options.labels.find(name);
                    it != options.labels.end())
                    item->label = it->second;
                else if (auto jt = options.labels.find(item->path.string());
                         jt != options.labels.end())
                    item->label = jt->second;
                try
                {
                    item->bytes = mesh::read_file_bytes(
                        item->path, mesh::ReadOptions{}.max_bytes);
                    item->hash = hash_bytes(item->bytes);
                    const std::lock_guard lock(store_mutex);
                    const std::optional<ModelSummary> old =
                        store.find(item->key);
                    item->is_unchanged = !options.force && is_same_settings &&
                                         old &&
                                         old->content_hash == item->hash.hex;
                    if (item->is_unchanged)
                        item->bytes = std::string();
                }
                catch (const Error& e)
                {
                    item->failure = one_line(e.what());
                }
                return item;
            }) &
            tbb::make_filter<std::shared_ptr<WorkItem>,
                             std::shared_ptr<WorkItem>>(
                tbb::filter_mode::parallel,
                [&](std::shared_ptr<WorkItem> item) {
                    if (item->is_unchanged || !item->failure.empty())
                        return item;
                    const auto t = Clock::now();
                    try
                    {
                        const mesh::MeshFile file = mesh::read_mesh_from_bytes(
                            item->bytes, mesh::format_from_path(item->path),
                            item->path);
                        item->bytes = std::string();
                        ShapeDescription d = describe_mesh(file.mesh, describe);
                        item->record = std::move(d.record);
                    }
                    catch (const Error& e)
                    {
                        item->failure = one_line(e.what());
                    }
                    catch (const std::bad_alloc&)
                    {
                        item->failure = "out of memory";
                    }
                    item->seconds = seconds_since(t);
                    return item;
                }) &
            tbb::make_filter<std::shared_ptr<WorkItem>, void>(
                tbb::filter_mode::serial_in_order,
                [&](const std::shared_ptr<WorkItem>& item) {
                    const std::lock_guard lock(store_mutex);
                    IndexEvent ev;
                    ev.total = files.size();
                    ev.path = item->key;
                    ev.seconds = item->seconds;
                    if (item->is_unchanged)
                    {
                        ev.outcome = IndexOutcome::Unchanged;
                        ++report.unchanged;
                        const std::optional<ModelSummary> old =
                            store.find(item->key);
                        if (item->label && old && old->label != item->label)
                            store.set_label(item->key, item->label);
                    }
                    else if (item->record)
                    {
                        ModelRecord& rec = *item->record;
                        rec.path = item->key;
                        rec.content_hash = item->hash.hex;
                        rec.file_size = item->hash.size;
                        rec.label = item->label;
                        rec.index_seconds = item->seconds;
                        store.put(rec);
                        ev.outcome = IndexOutcome::Indexed;
                        ++report.indexed;
                    }
                    else
                    {
                        ModelRecord rec;
                        rec.path = item->key;
                        rec.content_hash = item->hash.hex.empty()
                                               ? std::string("unreadable")
                                               : item->hash.hex;
                        rec.file_size = item->hash.size;
                        rec.label = item->label;
                        rec.status = ModelStatus::Failed;
                        rec.failure = item->failure;
                        rec.index_seconds = item->seconds;
                        store.put(rec);
                        ev.outcome = IndexOutcome::Failed;
                        ev.failure = item->failure;
                        ++report.failed;
                        report.failures.push_back(ev);
                    }
                    ev.done = ++done;
                    if (options.on_progress)
                        options.on_progress(ev);
                }));
    report.seconds = seconds_since(t0);
    return report;
}

std::vector<std::filesystem::path> collect_mesh_files(
    std::span<const std::filesystem::path> paths)
{
    const auto is_mesh = [](const std::filesystem::path& p) {
        try
        {
            (void)mesh::format_from_path(p);
            return true;
        }
        catch (const InputError&)
        {
            return false;
        }
    };
    std::set<std::filesystem::path> found;
    for (const std::filesystem::path& p : paths)
    {
        std::error_code ec;
        const auto st = std::filesystem::status(p, ec);
        if (ec || !std::filesystem::exists(st))
            throw IoError(p.string() + ": no such file or directory");
        if (std::filesystem::is_directory(st))
        {
            for (const auto& e :
                 std::filesystem::recursive_directory_iterator(p))
                if (e.is_regular_file() && is_mesh(e.path()))
                    found.insert(e.path());
        }
        else
            found.insert(p);
    }
    return {found.begin(), found.end()};
}

}  // namespace salient::retrieval
