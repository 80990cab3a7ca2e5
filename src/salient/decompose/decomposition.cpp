// SPDX-License-Identifier: GPL-3.0-or-later
#include "salient/decompose/decomposition.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "salient/core/clock.h"
#include "salient/core/error.h"
#include "salient/salience/boundary_strength.h"

namespace salient::decompose {

namespace {

void check_fraction(const char* field, double value, bool open_low,
                    bool open_high)
{
    const bool low_ok = open_low ? value > 0.0 : value >= 0.0;
    const bool high_ok = open_high ? value < 1.0 : value <= 1.0;
    if (!(low_ok && high_ok))
    {
        throw InvalidOptions(std::string("DecompositionOptions::") + field +
                             " = " + std::to_string(value) + " is outside " +
                             (open_low ? "(0" : "[0") + ", " +
                             (open_high ? "1)" : "1]"));
    }
}

/// Union-find over representative indices; the root of a set is its most
/// protrusive member (the smallest index, traces being sorted).
struct DisjointSets
{
    std::vector<std::size_t> parent;

    explicit DisjointSets(std::size_t n) : parent(n)
    {
        std::iota(parent.begin(), parent.end(), std::size_t{0});
    }
    std::size_t find(std::size_t x)
    {
        while (parent[x] != x)
        {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        return x;
    }
    void unite(std::size_t a, std::size_t b)
    {
        a = find(a);
        b = find(b);
        if (a != b)
        {
            parent[std::max(a, b)] = std::min(a, b);
        }
    }
};

/// What stages 3-6 leave for the assembly: the part's faces (sorted) with
/// their eq. (2.6) distance D from the representative.
struct Claim
{
    std::vector<std::uint32_t> faces;
    std::vector<double> distance;
};

/// Stages 3-6 for one representative.
void run_representative(const mesh::DualGraph& dual,
                        const CandidateLocaleSolver& solver,
                        const CutCapacities& capacities,
                        const DecompositionOptions& options,
                        std::span<const double> component_area,
                        mesh::DijkstraWorkspace& ws, MinCutWorkspace& cut_ws,
                        RepresentativeTrace& trace, Claim& claim)
{
    CandidateLocales loc =
        solver.locales_from(trace.representative.face, ws);  // stage 3
    trace.constrained_case = loc.constrained_case;
    trace.last_locale = loc.last_locale;
    if (!loc.has_boundary())
    {
        trace.status = RepresentativeStatus::NoBoundary;
        if (options.keep_stages)
        {
            trace.locales = std::move(loc);
        }
        return;
    }
    salience::BorderAreaProfile profile = salience::compute_boundary_strength(
        dual, loc.locale, loc.last_locale, loc.locale_count);  // stage 4
    trace.haar =
        find_boundary_locale(profile.f, loc.last_locale, options.haar);  // 5
    trace.border_area = std::move(profile.f);
    trace.region = {trace.haar.first_locale, trace.haar.last_locale};
    BoundaryCut cut =
        cut_boundary(dual, capacities, loc, trace.region, cut_ws);  // stage 6
    if (cut.part_faces.size() <= 1 &&
        options.haar.measure == StrengthMeasure::RelativeChange)
    {
        // On log f the fast growth of the first rings round a tip can beat
        // the neck; when that leaves nothing to cut, the search is redone
        // on f itself (eq. 2.11 as printed).
        HaarSearchOptions absolute = options.haar;
        absolute.measure = StrengthMeasure::AbsoluteChange;
        trace.haar =
            find_boundary_locale(trace.border_area, loc.last_locale, absolute);
        trace.region = {trace.haar.first_locale, trace.haar.last_locale};
        trace.used_absolute_fallback = true;
        cut = cut_boundary(dual, capacities, loc, trace.region, cut_ws);
    }
    trace.flow = cut.flow;
    trace.cut_face_count = cut.part_faces.size();
    const auto areas = dual.areas();
    double area = 0.0;
    claim.faces.reserve(cut.part_faces.size());
    for (const FaceId f : cut.part_faces)
    {
        claim.faces.push_back(f.value());
        area += areas[f.value()];
    }
    trace.cut_area = area;
    std::sort(claim.faces.begin(), claim.faces.end());
    claim.distance.reserve(claim.faces.size());
    for (const std::uint32_t f : claim.faces)
    {
        claim.distance.push_back(loc.distance[f]);
    }
    const double limit = options.max_part_fraction *
                         component_area[trace.representative.component];
    if (claim.faces.size() <= 1)
    {
        trace.status = RepresentativeStatus::EmptyPart;
    }
    else if (area > limit)
    {
        trace.status = RepresentativeStatus::TooLarge;
    }
    if (trace.status != RepresentativeStatus::Kept)
    {
        claim = {};
    }
    if (options.keep_stages)
    {
        trace.locales = std::move(loc);
        trace.cut = std::move(cut);
    }
}

/// The face of `faces` nearest to their area-weighted centroid.
FaceId central_face(const mesh::DualGraph& dual,
                    std::span<const std::uint32_t> faces)
{
    const auto centroids = dual.centroids();
    const auto areas = dual.areas();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double total = 0.0;
    for (const std::uint32_t f : faces)
    {
        sum += areas[f] * centroids[f];
        total += areas[f];
    }
    const Eigen::Vector3d centre =
        total > 0.0 ? Eigen::Vector3d(sum / total) : centroids[faces.front()];
    std::uint32_t best = faces.front();
    double best_d = std::numeric_limits<double>::infinity();
    for (const std::uint32_t f : faces)
    {
        const double d = (centroids[f] - centre).squaredNorm();
        if (d < best_d)
        {
            best_d = d;
            best = f;
        }
    }
    return FaceId(best);
}

/// Stage 7: overlaps, merging, connectivity, body and leftover pieces.
/// Writes result.labels, result.parts and each trace's part and status.
void assemble_parts(const mesh::DualGraph& dual,
                    const DecompositionOptions& options,
                    std::vector<Claim>& claims, Decomposition& result)
{
    const std::size_t n = dual.node_count();
    const auto areas = dual.areas();
    const salience::DualComponents& comps = result.protrusion.components;
    std::vector<RepresentativeTrace>& traces = result.traces;
    const std::size_t reps = traces.size();

    // Claimants of every face, in CSR (faces in increasing order per claim).
    std::vector<std::uint32_t> claim_offsets(n + 1, 0);
    for (std::size_t i = 0; i < reps; ++i)
    {
        for (const std::uint32_t f : claims[i].faces)
        {
            ++claim_offsets[f + 1];
        }
    }
    std::partial_sum(claim_offsets.begin(), claim_offsets.end(),
                     claim_offsets.begin());
    std::vector<std::uint32_t> claim_rep(claim_offsets[n]);
    std::vector<double> claim_distance(claim_offsets[n]);
    {
        std::vector<std::uint32_t> cursor(claim_offsets.begin(),
                                          claim_offsets.end() - 1);
        for (std::size_t i = 0; i < reps; ++i)
        {
            for (std::size_t k = 0; k < claims[i].faces.size(); ++k)
            {
                const std::uint32_t slot = cursor[claims[i].faces[k]]++;
                claim_rep[slot] = static_cast<std::uint32_t>(i);
                claim_distance[slot] = claims[i].distance[k];
            }
        }
    }
    std::vector<double> claim_area(reps, 0.0);
    for (std::size_t i = 0; i < reps; ++i)
    {
        for (const std::uint32_t f : claims[i].faces)
        {
            claim_area[i] += areas[f];
        }
        claims[i] = {};
    }

    // Footnote 4, merging: shared area per pair of kept representatives.
    // Representatives of different components never share a face, so the
    // pairs are few; they are collected sparsely and reduced by sorting.
    DisjointSets sets(reps);
    {
        std::vector<std::pair<std::uint64_t, double>> shared;
        for (std::size_t f = 0; f < n; ++f)
        {
            const std::uint32_t b = claim_offsets[f];
            const std::uint32_t e = claim_offsets[f + 1];
            for (std::uint32_t x = b; x + 1 < e; ++x)
            {
                for (std::uint32_t y = x + 1; y < e; ++y)
                {
                    const std::uint64_t key =
                        (std::uint64_t{claim_rep[x]} << 32U) | claim_rep[y];
                    shared.emplace_back(key, areas[f]);
                }
            }
            if (shared.size() > (1U << 20U))
            {
                // Reduce as we go, so that memory stays bounded.
                std::sort(shared.begin(), shared.end());
                std::size_t w = 0;
                for (std::size_t r = 0; r < shared.size(); ++r)
                {
                    if (w > 0 && shared[w - 1].first == shared[r].first)
                    {
                        shared[w - 1].second += shared[r].second;
                    }
                    else
                    {
                        shared[w++] = shared[r];
                    }
                }
                shared.resize(w);
            }
        }
        std::sort(shared.begin(), shared.end());
        for (std::size_t r = 0; r < shared.size();)
        {
            const std::uint64_t key = shared[r].first;
            double area = 0.0;
            for (; r < shared.size() && shared[r].first == key; ++r)
            {
                area += shared[r].second;
            }
            const auto a = static_cast<std::size_t>(key >> 32U);
            const auto b = static_cast<std::size_t>(key & 0xFFFFFFFFU);
            const double smaller = std::min(claim_area[a], claim_area[b]);
            if (options.merge_overlap < 1.0 &&
                area > options.merge_overlap * smaller)
            {
                sets.unite(a, b);
            }
        }
    }

    // Footnote 4, separation: a face claimed by several (merged) parts goes
    // to the one whose representative is nearest in D (eq. 2.6).
    std::vector<std::int32_t> group(n, -1);  // root representative index
    for (std::size_t f = 0; f < n; ++f)
    {
        double best = std::numeric_limits<double>::infinity();
        for (std::uint32_t x = claim_offsets[f]; x < claim_offsets[f + 1]; ++x)
        {
            const std::size_t root = sets.find(claim_rep[x]);
            const bool better = claim_distance[x] < best ||
                                (claim_distance[x] == best && group[f] >= 0 &&
                                 root < static_cast<std::size_t>(group[f]));
            if (group[f] < 0 || better)
            {
                best = claim_distance[x];
                group[f] = static_cast<std::int32_t>(root);
            }
        }
    }
    claim_offsets = {};
    claim_rep = {};
    claim_distance = {};

    // Connectivity: each part keeps the piece holding its representative
    // (or, if that face went to another part, its largest piece); the other
    // pieces return to the unclaimed surface.
    {
        std::size_t piece_count = 0;
        const std::vector<std::uint32_t> piece =
            label_pieces(dual, group, &piece_count);
        std::vector<double> piece_area(piece_count, 0.0);
        for (std::size_t f = 0; f < n; ++f)
        {
            if (piece[f] != kNoPiece)
            {
                piece_area[piece[f]] += areas[f];
            }
        }
        std::vector<std::uint32_t> keep(reps, kNoPiece);
        for (std::size_t f = 0; f < n; ++f)
        {
            if (group[f] < 0)
            {
                continue;
            }
            const auto g = static_cast<std::size_t>(group[f]);
            const FaceId own = traces[g].representative.face;
            if (group[own.value()] == group[f])
            {
                keep[g] = piece[own.value()];
            }
            else if (keep[g] == kNoPiece ||
                     piece_area[piece[f]] > piece_area[keep[g]])
            {
                keep[g] = piece[f];
            }
        }
        for (std::size_t f = 0; f < n; ++f)
        {
            if (group[f] >= 0 &&
                piece[f] != keep[static_cast<std::size_t>(group[f])])
            {
                group[f] = -1;
            }
        }
    }

    // The unclaimed surface: its largest piece per component is the body;
    // small pieces join the neighbour they share the most dual edges with;
    // the others stand alone.
    std::vector<std::int32_t> unclaimed(n);
    for (std::size_t f = 0; f < n; ++f)
    {
        unclaimed[f] = group[f] < 0 ? 0 : -1;
    }
    std::size_t piece_count = 0;
    const std::vector<std::uint32_t> piece =
        label_pieces(dual, unclaimed, &piece_count);
    std::vector<double> piece_area(piece_count, 0.0);
    std::vector<std::uint32_t> piece_component(piece_count, 0);
    for (std::size_t f = 0; f < n; ++f)
    {
        if (piece[f] != kNoPiece)
        {
            piece_area[piece[f]] += areas[f];
            piece_component[piece[f]] = comps.face_component[f];
        }
    }
    constexpr std::uint32_t kNone = 0xFFFFFFFFU;
    std::vector<std::uint32_t> body_piece(comps.count(), kNone);
    for (std::size_t p = 0; p < piece_count; ++p)
    {
        std::uint32_t& body = body_piece[piece_component[p]];
        if (body == kNone || piece_area[p] > piece_area[body])
        {
            body = static_cast<std::uint32_t>(p);
        }
    }
    // Tentative ids: representatives' groups keep 0 .. reps - 1, unclaimed
    // pieces get reps + piece.
    std::vector<std::int64_t> owner(n);
    for (std::size_t f = 0; f < n; ++f)
    {
        owner[f] = group[f] >= 0 ? group[f]
                                 : static_cast<std::int64_t>(reps + piece[f]);
    }
    std::vector<std::uint8_t> is_small(piece_count, 0);
    for (std::size_t p = 0; p < piece_count; ++p)
    {
        is_small[p] = body_piece[piece_component[p]] != p &&
                      piece_area[p] < options.min_piece_fraction *
                                          comps.areas[piece_component[p]];
    }
    {
        // Border counts from small pieces to settled owners, merged largest
        // border first (ties: smaller owner id).
        std::vector<std::vector<std::pair<std::int64_t, std::uint32_t>>> border(
            piece_count);
        const auto offsets = dual.offsets();
        const auto targets = dual.targets();
        for (std::size_t f = 0; f < n; ++f)
        {
            if (piece[f] == kNoPiece || !is_small[piece[f]])
            {
                continue;
            }
            for (std::uint32_t a = offsets[f]; a < offsets[f + 1]; ++a)
            {
                const std::uint32_t g = targets[a];
                if (owner[g] == owner[f])
                {
                    continue;
                }
                if (piece[g] != kNoPiece && is_small[piece[g]])
                {
                    continue;
                }
                auto& list = border[piece[f]];
                auto it = std::find_if(list.begin(), list.end(), [&](auto& e) {
                    return e.first == owner[g];
                });
                if (it == list.end())
                {
                    list.emplace_back(owner[g], 1U);
                }
                else
                {
                    ++it->second;
                }
            }
        }
        std::vector<std::int64_t> target(piece_count, -1);
        for (std::size_t p = 0; p < piece_count; ++p)
        {
            if (!is_small[p] || border[p].empty())
            {
                continue;
            }
            const auto best = std::min_element(
                border[p].begin(), border[p].end(), [](auto& a, auto& b) {
                    return a.second != b.second ? a.second > b.second
                                                : a.first < b.first;
                });
            target[p] = best->first;
        }
        for (std::size_t f = 0; f < n; ++f)
        {
            if (piece[f] != kNoPiece && target[piece[f]] >= 0)
            {
                owner[f] = target[piece[f]];
            }
        }
    }

    // Final labels: per component, body, representatives' parts, pieces.
    struct Slot
    {
        std::uint32_t component;
        int kind;  // 0 body, 1 representative part, 2 piece
        std::int64_t id;
    };
    std::vector<std::uint8_t> present(reps + piece_count, 0);
    for (std::size_t f = 0; f < n; ++f)
    {
        present[static_cast<std::size_t>(owner[f])] = 1;
    }
    std::vector<Slot> slots;
    for (std::size_t id = 0; id < present.size(); ++id)
    {
        if (!present[id])
        {
            continue;
        }
        if (id < reps)
        {
            slots.push_back({traces[id].representative.component, 1,
                             static_cast<std::int64_t>(id)});
        }
        else
        {
            const std::size_t p = id - reps;
            const std::uint32_t c = piece_component[p];
            slots.push_back(
                {c, body_piece[c] == p ? 0 : 2, static_cast<std::int64_t>(id)});
        }
    }
    std::sort(slots.begin(), slots.end(), [](const Slot& a, const Slot& b) {
        if (a.component != b.component)
            return a.component < b.component;
        if (a.kind != b.kind)
            return a.kind < b.kind;
        return a.id < b.id;
    });
    std::vector<std::int32_t> label_of(present.size(), -1);
    for (std::size_t s = 0; s < slots.size(); ++s)
    {
        label_of[static_cast<std::size_t>(slots[s].id)] =
            static_cast<std::int32_t>(s);
    }
    result.labels.assign(n, 0);
    for (std::size_t f = 0; f < n; ++f)
    {
        result.labels[f] = label_of[static_cast<std::size_t>(owner[f])];
    }

    // Part records.
    std::vector<std::vector<std::uint32_t>> part_faces(slots.size());
    for (std::size_t f = 0; f < n; ++f)
    {
        part_faces[static_cast<std::size_t>(result.labels[f])].push_back(
            static_cast<std::uint32_t>(f));
    }
    const auto centroids = dual.centroids();
    result.parts.resize(slots.size());
    for (std::size_t s = 0; s < slots.size(); ++s)
    {
        DecomposedPart& part = result.parts[s];
        part.label = static_cast<std::int32_t>(s);
        part.is_body = slots[s].kind == 0;
        part.component = slots[s].component;
        part.face_count = part_faces[s].size();
        for (const std::uint32_t f : part_faces[s])
        {
            part.area += areas[f];
        }
        if (slots[s].kind == 1)
        {
            const auto t = static_cast<std::size_t>(slots[s].id);
            part.trace = t;
            part.representative = traces[t].representative.face;
            part.position = traces[t].representative.position;
        }
        else
        {
            part.representative = central_face(dual, part_faces[s]);
            part.position = centroids[part.representative.value()];
        }
    }

    // Statuses of the representatives.
    for (std::size_t i = 0; i < reps; ++i)
    {
        RepresentativeTrace& t = traces[i];
        if (t.status != RepresentativeStatus::Kept)
        {
            continue;
        }
        const std::size_t root = sets.find(i);
        const std::int32_t label = label_of[root];
        if (label < 0)
        {
            t.status = RepresentativeStatus::Absorbed;
            continue;
        }
        t.part = label;
        if (root != i)
        {
            t.status = RepresentativeStatus::Merged;
        }
    }
}

}  // namespace

std::string_view to_string(RepresentativeStatus status)
{
    switch (status)
    {
        case RepresentativeStatus::Kept:
            return "kept";
        case RepresentativeStatus::NoBoundary:
            return "no-boundary";
        case RepresentativeStatus::EmptyPart:
            return "empty-part";
        case RepresentativeStatus::TooLarge:
            return "too-large";
        case RepresentativeStatus::Merged:
            return "merged";
        case RepresentativeStatus::Absorbed:
            return "absorbed";
    }
    return "unknown";
}

DecompositionOptions DecompositionOptions::faithful()
{
    DecompositionOptions o;
    o.protrusion = {};
    o.representatives = {};
    o.locales = {};
    o.haar = {};
    o.capacities = {};
    o.max_part_fraction = 1.0;
    return o;
}

void DecompositionOptions::validate() const
{
    protrusion.validate();
    representatives.validate();
    locales.validate();
    haar.validate();
    capacities.validate();
    parallel.validate();
    salience.validate();
    check_fraction("merge_overlap", merge_overlap, false, false);
    check_fraction("max_part_fraction", max_part_fraction, true, false);
    check_fraction("min_piece_fraction", min_piece_fraction, false, true);
    const std::size_t block = std::size_t{1} << haar.levels;
    if (locales.locale_count % block != 0 || locales.locale_count < 2 * block)
    {
        throw InvalidOptions("DecompositionOptions: locales.locale_count = " +
                             std::to_string(locales.locale_count) +
                             " must be a multiple of 2^haar.levels = " +
                             std::to_string(block) + " and at least twice it");
    }
}

std::vector<std::uint32_t> label_pieces(const mesh::DualGraph& dual,
                                        std::span<const std::int32_t> labels,
                                        std::size_t* piece_count)
{
    const std::size_t n = dual.node_count();
    if (labels.size() != n)
    {
        throw InputError("label_pieces: " + std::to_string(labels.size()) +
                         " labels for " + std::to_string(n) + " faces");
    }
    const auto offsets = dual.offsets();
    const auto targets = dual.targets();
    std::vector<std::uint32_t> piece(n, kNoPiece);
    std::vector<std::uint32_t> stack;
    std::uint32_t count = 0;
    for (std::size_t s = 0; s < n; ++s)
    {
        if (labels[s] < 0 || piece[s] != kNoPiece)
        {
            continue;
        }
        piece[s] = count;
        stack.push_back(static_cast<std::uint32_t>(s));
        while (!stack.empty())
        {
            const std::uint32_t f = stack.back();
            stack.pop_back();
            for (std::uint32_t a = offsets[f]; a < offsets[f + 1]; ++a)
            {
                const std::uint32_t g = targets[a];
                if (piece[g] == kNoPiece && labels[g] == labels[f])
                {
                    piece[g] = count;
                    stack.push_back(g);
                }
            }
        }
        ++count;
    }
    if (piece_count != nullptr)
    {
        *piece_count = count;
    }
    return piece;
}

Decomposition decompose_mesh(const mesh::TriangleMesh& mesh,
                             const mesh::Topology& topology,
                             const mesh::DualGraph& dual,
                             const DecompositionOptions& options)
{
    options.validate();
    const std::size_t n = dual.node_count();
    if (mesh.face_count() != n || topology.face_count() != n)
    {
        throw InputError(
            "decompose_mesh: the mesh, topology and dual graph "
            "disagree on the face count");
    }
    if (n == 0)
    {
        throw InputError("decompose_mesh: the mesh has no faces");
    }
    const auto start = Clock::now();
    Decomposition result;
    result.options = options;

    auto t = Clock::now();
    salience::ProtrusionOptions prot_options = options.protrusion;
    prot_options.parallel = options.parallel;
    result.protrusion = salience::compute_protrusion(dual, prot_options);
    result.timings.protrusion = seconds_since(t);

    t = Clock::now();
    // The maxima of eq. 2.4 are the same under both normalisations (they
    // differ by a factor per component), but the prominence floor is
    // measured on eq. 2.3's own scale, (mu - min mu) / max mu, so that it
    // means the same whichever normalisation the locales use.
    std::vector<double> printed_scale;
    std::span<const double> window_field = result.protrusion.protrusion;
    if (options.protrusion.normalization != salience::Normalization::Faithful)
    {
        const salience::ProtrusionResult& p = result.protrusion;
        printed_scale.resize(n);
        for (std::size_t f = 0; f < n; ++f)
        {
            const std::uint32_t c = p.components.face_component[f];
            printed_scale[f] =
                p.mu_max[c] > 0.0 ? (p.mu[f] - p.mu_min[c]) / p.mu_max[c] : 0.0;
        }
        window_field = printed_scale;
    }
    salience::RepresentativesResult reps = salience::choose_representatives(
        dual, window_field, options.representatives);
    result.traces.resize(reps.representatives.size());
    for (std::size_t i = 0; i < result.traces.size(); ++i)
    {
        result.traces[i].representative = reps.representatives[i];
    }
    reps.representatives.clear();
    result.representatives = std::move(reps);
    result.timings.representatives = seconds_since(t);

    t = Clock::now();
    const CandidateLocaleSolver solver(dual, result.protrusion.protrusion,
                                       options.locales);
    const CutCapacities capacities =
        compute_cut_capacities(mesh, topology, dual, options.capacities);
    result.termination_base.assign(solver.termination_base().begin(),
                                   solver.termination_base().end());
    result.timings.capacities = seconds_since(t);

    t = Clock::now();
    std::vector<Claim> claims(result.traces.size());
    {
        struct Workspaces
        {
            mesh::DijkstraWorkspace dijkstra;
            MinCutWorkspace cut;
        };
        tbb::enumerable_thread_specific<Workspaces> workspaces;
        const auto component_area =
            std::span<const double>(result.protrusion.components.areas);
        auto body = [&](const tbb::blocked_range<std::size_t>& range) {
            Workspaces& w = workspaces.local();
            for (std::size_t i = range.begin(); i != range.end(); ++i)
            {
                run_representative(dual, solver, capacities, options,
                                   component_area, w.dijkstra, w.cut,
                                   result.traces[i], claims[i]);
            }
        };
        const tbb::blocked_range<std::size_t> all(0, result.traces.size(), 1);
        if (result.traces.size() < options.parallel.min_parallel)
        {
            body(all);
        }
        else if (options.parallel.max_threads > 0)
        {
            tbb::task_arena arena(
                static_cast<int>(options.parallel.max_threads));
            arena.execute([&] { tbb::parallel_for(all, body); });
        }
        else
        {
            tbb::parallel_for(all, body);
        }
    }
    result.timings.parts = seconds_since(t);

    t = Clock::now();
    assemble_parts(dual, options, claims, result);
    result.timings.assembly = seconds_since(t);

    if (options.compute_salience)
    {
        t = Clock::now();
        result.salience = compute_part_salience(mesh, topology, result.labels,
                                                options.salience);
        result.timings.salience = seconds_since(t);
    }
    result.timings.total = seconds_since(start);
    return result;
}

Decomposition decompose_mesh(const mesh::TriangleMesh& mesh,
                             const DecompositionOptions& options)
{
    options.validate();
    const auto start = Clock::now();
    const mesh::Topology topology = mesh::build_topology(mesh);
    const mesh::DualGraph dual = mesh::build_dual_graph(mesh, topology);
    const double setup = seconds_since(start);
    Decomposition result = decompose_mesh(mesh, topology, dual, options);
    result.timings.setup = setup;
    result.timings.total += setup;
    return result;
}

}  // namespace salient::decompose
