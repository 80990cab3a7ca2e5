// SPDX-License-Identifier: GPL-3.0-or-later
// Single-part overlap bounds of the table search (overlap_bound.h).
#include "salient/retrieval/overlap_bound.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>
#include <utility>

#include "salient/core/error.h"
#include "salient/retrieval/detail/table_checks.h"

namespace salient::retrieval {
namespace {

constexpr std::size_t kNoRow = std::numeric_limits<std::size_t>::max();
// u of single precision.
constexpr double kFloatUnit = 0x1p-24;
// A row entry is a float sum of the neighbourhood's terms (within
// 2 K u of the exact sum, K terms); it is stored enlarged by that and by
// this much more, for the rounding of v falloff to float and of
// Overlap::Sum's sums in the descriptor (a few u each), then rounded up.
constexpr double kRowExtraSlack = 1e-6;

// The grouping key of a table's slot: pass, spin, the facets of the
// coarser icospheres its reference facet lies in, the reference facet.
using SlotKey = std::tuple<std::uint32_t, std::uint32_t, std::uint32_t,
                           std::uint32_t, std::uint32_t>;

thread_local std::vector<float> t_coarse_sums;

// Choice: these two loops make most of the bound's cost; on x86-64 they
// are also compiled for AVX2 and picked at load time by the CPU (twice the
// lanes of the baseline SSE2), with the same arithmetic.
#if defined(__x86_64__) && defined(__GNUC__)
#define SALIENT_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define SALIENT_VECTOR_CLONES
#endif

// out[j] += min(f, in[j]) for j < width.
SALIENT_VECTOR_CLONES void add_term(float f, const float* __restrict in,
                                    float* __restrict out, std::size_t width)
{
    for (std::size_t j = 0; j < width; ++j)
        out[j] += std::min(f, in[j]);
}

// The same for four (f, in) terms at once.
using Term = std::pair<float, const float*>;
SALIENT_VECTOR_CLONES void add_four_terms(Term t0, Term t1, Term t2, Term t3,
                                          float* __restrict out,
                                          std::size_t width)
{
    const float* __restrict in0 = t0.second;
    const float* __restrict in1 = t1.second;
    const float* __restrict in2 = t2.second;
    const float* __restrict in3 = t3.second;
    for (std::size_t j = 0; j < width; ++j)
        out[j] += (std::min(t0.first, in0[j]) + std::min(t1.first, in1[j])) +
                  (std::min(t2.first, in2[j]) + std::min(t3.first, in3[j]));
}

// search() sums the reaching tables one by one while they are at most
// 1 / kRestrictedShare of all (a sum over A's support each, against the
// staged search's cost of about a few hundred such sums).
constexpr std::size_t kRestrictedShare = 8;

// Slots per tile of the bound's construction (see assign()).
constexpr std::size_t kTileSlots = 128;

}  // namespace

TableOverlapBound::TableOverlapBound(const CorrespondenceTables& tables,
                                     const DescriptorBuilder& builder,
                                     Mirroring mirroring, int value_levels)
    : tables_(&tables),
      builder_(&builder),
      mirroring_(mirroring),
      levels_(value_levels)
{
    if (mirroring != Mirroring::Exclude && mirroring != Mirroring::Include)
        throw InvalidOptions("TableOverlapBound: mirroring = " +
                             std::to_string(static_cast<int>(mirroring)) +
                             " is not a Mirroring value");
    if (value_levels < 1 || value_levels > kMaxOverlapLevels)
        throw InvalidOptions("TableOverlapBound: value_levels must be in [1, " +
                             std::to_string(kMaxOverlapLevels) + "], got " +
                             std::to_string(value_levels));
    if (builder.facet_count() != tables.facet_count() ||
        builder.options().frequency != tables.frequency())
        throw InputError(
            "TableOverlapBound: the DescriptorBuilder's tessellation is not "
            "the tables' (frequency " +
            std::to_string(builder.options().frequency) + " vs " +
            std::to_string(tables.frequency()) + ")");
    facet_count_ = tables.facet_count();
    const std::size_t n = facet_count_;
    const std::size_t rotations = tables.rotation_count();
    const std::size_t passes = mirroring == Mirroring::Include ? 2 : 1;
    key_count_ = rotations * passes;

    // Slots: keys sorted by (pass, spin, coarse facet, mid facet,
    // reference facet), so that a block holds tables that move every
    // direction by a similar amount and a block maximum stays close to
    // each of its tables' bounds. Choice: the icospheres of a quarter and
    // half the frequency (at n = 8, blocks of 16 and 4 tables).
    const int frequency = tables.frequency();
    const Icosphere coarse(std::max(1, frequency / 4));
    const Icosphere mid(std::max(1, frequency / 2));
    const std::span<const Eigen::Vector3d> centres = builder.sphere().centres();
    const auto spins = static_cast<std::size_t>(tables.spins());
    std::vector<std::uint32_t> coarse_of(n);
    std::vector<std::uint32_t> mid_of(n);
    for (std::size_t f = 0; f < n; ++f)
    {
        coarse_of[f] = coarse.locate(centres[f]);
        mid_of[f] = mid.locate(centres[f]);
    }
    const auto slot_key = [&](std::uint32_t key) {
        const auto pass = static_cast<std::uint32_t>(key / rotations);
        const std::size_t r = key % rotations;
        const auto j = static_cast<std::uint32_t>(r / spins);
        return SlotKey{pass, static_cast<std::uint32_t>(r % spins),
                       coarse_of[j], mid_of[j], j};
    };
    slot_key_.resize(key_count_);
    std::iota(slot_key_.begin(), slot_key_.end(), std::uint32_t{0});
    std::sort(slot_key_.begin(), slot_key_.end(),
              [&](std::uint32_t x, std::uint32_t y) {
                  return slot_key(x) < slot_key(y);
              });
    for (std::uint32_t slot = 0; slot < key_count_; ++slot)
    {
        const SlotKey k = slot_key(slot_key_[slot]);
        const SlotKey p = slot == 0 ? SlotKey{} : slot_key(slot_key_[slot - 1]);
        const bool new_coarse = slot == 0 || std::get<0>(p) != std::get<0>(k) ||
                                std::get<1>(p) != std::get<1>(k) ||
                                std::get<2>(p) != std::get<2>(k);
        if (new_coarse)
            coarse_offsets_.push_back(
                static_cast<std::uint32_t>(fine_offsets_.size()));
        if (new_coarse || std::get<3>(p) != std::get<3>(k))
            fine_offsets_.push_back(slot);
    }
    fine_offsets_.push_back(static_cast<std::uint32_t>(key_count_));
    coarse_offsets_.push_back(
        static_cast<std::uint32_t>(fine_offsets_.size() - 1));
    // tiles of whole coarse blocks, about kTileSlots slots each
    tile_offsets_.push_back(0);
    std::size_t tile_slots = 0;
    const std::size_t coarse_count = coarse_offsets_.size() - 1;
    for (std::size_t b = 0; b < coarse_count; ++b)
    {
        tile_slots += fine_offsets_[coarse_offsets_[b + 1]] -
                      fine_offsets_[coarse_offsets_[b]];
        if (tile_slots >= kTileSlots || b + 1 == coarse_count)
        {
            tile_offsets_.push_back(static_cast<std::uint32_t>(b + 1));
            tile_slots = 0;
        }
    }

    // The A facet that meets each facet s of B under the table of each
    // slot, P_R^-1 s (for the mirror image, P_R^-1 M^-1 s, since Dist then
    // sums min(Phi_A(t), Phi_B(M P_R t)) over t), in slot order.
    std::vector<std::uint16_t> mirror_inverse(n);
    const std::span<const std::uint16_t> mirror = tables.mirror();
    for (std::size_t f = 0; f < n; ++f)
        mirror_inverse[mirror[f]] = static_cast<std::uint16_t>(f);
    met_facet_.resize(n * key_count_);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t s) {
        const std::span<const std::uint16_t> plain = tables.inverse_column(s);
        const std::span<const std::uint16_t> mirrored =
            tables.inverse_column(mirror_inverse[s]);
        std::uint16_t* out = met_facet_.data() + s * key_count_;
        for (std::size_t slot = 0; slot < key_count_; ++slot)
        {
            const std::uint32_t key = slot_key_[slot];
            out[slot] =
                key < rotations ? plain[key] : mirrored[key - rotations];
        }
    });
}

TableOverlapBound::TableOverlapBound(const CorrespondenceTables& tables,
                                     const DescriptorBuilder& builder,
                                     const Descriptor& a, Mirroring mirroring,
                                     int value_levels)
    : TableOverlapBound(tables, builder, mirroring, value_levels)
{
    assign(a);
}

void TableOverlapBound::assign(const Descriptor& a)
{
    detail::check_tables(*tables_, a, a, "TableOverlapBound");
    if (!(a.spread == builder_->options()))
        throw InputError(
            "TableOverlapBound: the descriptor was not made by this "
            "DescriptorBuilder (different SpreadOptions)");
    has_query_ = false;
    a_ = a;
    a_support_.clear();
    for (std::size_t t = 0; t < a.values.size(); ++t)
        if (a.values[t] > 0.0F)
            a_support_.push_back(static_cast<std::uint16_t>(t));
    const DescriptorBuilder& builder = *builder_;
    const std::size_t n = facet_count_;
    const std::size_t slots = key_count_;
    const std::size_t fine_count = fine_offsets_.size() - 1;
    const std::size_t coarse_count = coarse_offsets_.size() - 1;
    const auto levels = static_cast<std::size_t>(levels_);
    k_.resize(levels * n * slots);
    fine_max_.resize(levels * n * fine_count);
    coarse_max_.resize(levels * n * coarse_count);

    // One task per tile of slots (whole coarse blocks): first
    // Phi_A(P_R^-1 s) for every facet s of B and slot of the tile, then
    // K_R(g, v) for every level and facet g, and the block maxima. Choice:
    // tiles, so that the values a row of K sums (about 50 facets' worth) come
    // from a tile of #facets x 256 floats that stays in the core's cache
    // instead of the whole 40 MB table.
    const std::size_t tile_count = tile_offsets_.size() - 1;
    tbb::parallel_for(std::size_t{0}, tile_count, [&](std::size_t tile) {
        const std::uint32_t first_coarse = tile_offsets_[tile];
        const std::uint32_t last_coarse = tile_offsets_[tile + 1];
        const std::uint32_t first_fine = coarse_offsets_[first_coarse];
        const std::uint32_t last_fine = coarse_offsets_[last_coarse];
        const std::uint32_t first = fine_offsets_[first_fine];
        const std::size_t width = fine_offsets_[last_fine] - first;
        thread_local std::vector<float> met;
        met.resize(n * width);
        for (std::size_t s = 0; s < n; ++s)
        {
            const std::uint16_t* in = met_facet_.data() + s * slots + first;
            float* out = met.data() + s * width;
            for (std::size_t i = 0; i < width; ++i)
                out[i] = a_.values[in[i]];
        }
        for (std::size_t row = 0; row < levels * n; ++row)
        {
            const std::size_t level = row / n;
            const auto g = static_cast<std::uint32_t>(row % n);
            const double v =
                static_cast<double>(level + 1) / static_cast<double>(levels);
            const std::span<const std::uint32_t> nbr = builder.neighborhood(g);
            const std::span<const double> fall = builder.falloff(g);
            float* out = k_.data() + row * slots + first;
            std::fill(out, out + width, 0.0F);
            // four neighbours per pass over the row: a quarter of the
            // stores (the loop is bound by them)
            const auto term = [&](std::size_t i) {
                return std::pair{static_cast<float>(fall[i] * v),
                                 met.data() + std::size_t{nbr[i]} * width};
            };
            std::size_t i = 0;
            for (; i + 4 <= nbr.size(); i += 4)
                add_four_terms(term(i), term(i + 1), term(i + 2), term(i + 3),
                               out, width);
            for (; i < nbr.size(); ++i)
            {
                const auto [fv, in] = term(i);
                add_term(fv, in, out, width);
            }
            const double slack =
                1.0 + 2.0 * static_cast<double>(nbr.size() + 1) * kFloatUnit +
                kRowExtraSlack;
            // out * slack, rounded up: a float factor of at least
            // slack (1 + 2^-22) makes up for the product's rounding
            // (at most 2^-24 relative), and vectorises where a nextafter
            // per entry did not
            const float factor =
                std::nextafter(static_cast<float>(slack * (1.0 + 0x1p-22)),
                               std::numeric_limits<float>::infinity());
            for (std::size_t j = 0; j < width; ++j)
                out[j] *= factor;
            const float* k_row = k_.data() + row * slots;
            float* fine = fine_max_.data() + row * fine_count;
            for (std::uint32_t b = first_fine; b < last_fine; ++b)
                fine[b] = *std::max_element(k_row + fine_offsets_[b],
                                            k_row + fine_offsets_[b + 1]);
            float* coarse_row = coarse_max_.data() + row * coarse_count;
            for (std::uint32_t b = first_coarse; b < last_coarse; ++b)
                coarse_row[b] = *std::max_element(
                    fine + coarse_offsets_[b], fine + coarse_offsets_[b + 1]);
        }
    });
    has_query_ = true;
}

std::size_t TableOverlapBound::row(std::uint32_t facet, double value) const
{
    if (!(value > 0.0))
        return kNoRow;
    if (value > 1.0 || facet >= facet_count_)
        throw InputError("TableOverlapBound: part value " +
                         std::to_string(value) + " or facet " +
                         std::to_string(facet) + " out of range");
    const auto levels = static_cast<double>(levels_);
    const auto level =
        std::clamp(static_cast<std::size_t>(std::ceil(value * levels)) - 1,
                   std::size_t{0}, static_cast<std::size_t>(levels_ - 1));
    return level * facet_count_ + facet;
}

double TableOverlapBound::gather_rows(std::span<const std::uint32_t> facets,
                                      std::span<const double> values,
                                      std::vector<std::size_t>& rows) const
{
    if (!has_query_)
        throw InputError("TableOverlapBound: no query assigned");
    if (facets.size() != values.size())
        throw InputError("TableOverlapBound: " + std::to_string(facets.size()) +
                         " part facets and " + std::to_string(values.size()) +
                         " values");
    rows.clear();
    for (std::size_t i = 0; i < facets.size(); ++i)
    {
        const std::size_t r = row(facets[i], values[i]);
        if (r != kNoRow)
            rows.push_back(r);
    }
    // a float sum of the rows' entries is within 2 P u of the exact sum
    return 1.0 + 2.0 * static_cast<double>(rows.size() + 1) * kFloatUnit;
}

const std::vector<float>& TableOverlapBound::coarse_sums(
    std::span<const std::size_t> rows) const
{
    const std::size_t coarse_count = coarse_offsets_.size() - 1;
    std::vector<float>& sums = t_coarse_sums;
    sums.assign(coarse_count, 0.0F);
    for (const std::size_t r : rows)
    {
        const float* __restrict in = coarse_max_.data() + r * coarse_count;
        float* __restrict out = sums.data();
        for (std::size_t b = 0; b < coarse_count; ++b)
            out[b] += in[b];
    }
    return sums;
}

float TableOverlapBound::fine_block_sum(std::span<const std::size_t> rows,
                                        std::uint32_t block) const
{
    const std::size_t fine_count = fine_offsets_.size() - 1;
    float sum = 0.0F;
    for (const std::size_t r : rows)
        sum += fine_max_[r * fine_count + block];
    return sum;
}

float TableOverlapBound::slot_sum(std::span<const std::size_t> rows,
                                  std::uint32_t slot) const
{
    float sum = 0.0F;
    for (const std::size_t r : rows)
        sum += k_[r * key_count_ + slot];
    return sum;
}

template <typename Visit>
void TableOverlapBound::visit_reaching(std::span<const std::size_t> rows,
                                       double slack, double floor,
                                       Visit visit) const
{
    if (rows.empty())
    {
        // every bound is 0
        if (floor <= 0.0)
            for (std::uint32_t slot = 0; slot < key_count_; ++slot)
                if (!visit(slot))
                    return;
        return;
    }
    const std::size_t coarse_count = coarse_offsets_.size() - 1;
    const std::vector<float>& sums = coarse_sums(rows);
    const auto reaches = [&](float sum) {
        return static_cast<double>(sum) * slack >= floor;
    };
    for (std::size_t cb = 0; cb < coarse_count; ++cb)
    {
        if (!reaches(sums[cb]))
            continue;
        for (std::uint32_t fb = coarse_offsets_[cb];
             fb < coarse_offsets_[cb + 1]; ++fb)
        {
            const float fine_sum = fine_block_sum(rows, fb);
            if (!reaches(fine_sum))
                continue;
            for (std::uint32_t slot = fine_offsets_[fb];
                 slot < fine_offsets_[fb + 1]; ++slot)
            {
                const float sum = slot_sum(rows, slot);
                if (reaches(sum) && !visit(slot))
                    return;
            }
        }
    }
}

double TableOverlapBound::upper_bound(std::span<const std::uint32_t> facets,
                                      std::span<const double> values,
                                      double cap) const
{
    thread_local std::vector<std::size_t> rows;
    const double slack = gather_rows(facets, values, rows);
    if (rows.empty())
        return 0.0;
    // Branch and bound over the blocks: the coarse block of the largest
    // sum of maxima first, for a good lower bound of the maximum, then
    // every block whose sum of maxima exceeds the best so far, until the
    // best reaches the cap. The slots' sums are those of a scan of every
    // slot (the same float sums in the same order), so the maximum is too.
    const std::size_t coarse_count = coarse_offsets_.size() - 1;
    const std::vector<float>& sums = coarse_sums(rows);
    float best = 0.0F;
    const auto reached = [&] {
        return static_cast<double>(best) * slack >= cap;
    };
    const auto descend = [&](std::size_t cb) {
        for (std::uint32_t fb = coarse_offsets_[cb];
             fb < coarse_offsets_[cb + 1]; ++fb)
        {
            const float fine_sum = fine_block_sum(rows, fb);
            if (!(fine_sum > best))
                continue;
            for (std::uint32_t slot = fine_offsets_[fb];
                 slot < fine_offsets_[fb + 1]; ++slot)
            {
                const float sum = slot_sum(rows, slot);
                best = std::max(best, sum);
            }
        }
    };
    const auto first = static_cast<std::size_t>(
        std::max_element(sums.begin(), sums.end()) - sums.begin());
    descend(first);
    for (std::size_t cb = 0; cb < coarse_count && !reached(); ++cb)
        if (cb != first && sums[cb] > best)
            descend(cb);
    return static_cast<double>(best) * slack;
}

bool TableOverlapBound::may_reach(std::span<const std::uint32_t> facets,
                                  std::span<const double> values,
                                  double floor) const
{
    thread_local std::vector<std::size_t> rows;
    const double slack = gather_rows(facets, values, rows);
    bool found = false;
    visit_reaching(rows, slack, floor, [&](std::uint32_t) {
        found = true;
        return false;
    });
    return found;
}

void TableOverlapBound::reaching_keys(std::span<const std::uint32_t> facets,
                                      std::span<const double> values,
                                      double floor,
                                      std::vector<std::uint32_t>& keys) const
{
    thread_local std::vector<std::size_t> rows;
    const double slack = gather_rows(facets, values, rows);
    keys.clear();
    visit_reaching(rows, slack, floor, [&](std::uint32_t slot) {
        keys.push_back(slot_key_[slot]);
        return true;
    });
    std::sort(keys.begin(), keys.end());
}

void TableOverlapBound::check_search(const Descriptor& b,
                                     double score_floor) const
{
    if (!std::isfinite(score_floor))
        throw InvalidOptions("TableOverlapBound::search: score_floor = " +
                             std::to_string(score_floor) + " is not finite");
    if (b.mode != Spread::Graph || b.values.size() != facet_count_ ||
        !(b.spread == a_.spread) || b.channel != a_.channel ||
        b.facets.size() != b.weights.size())
        throw InputError(
            "TableOverlapBound::search: descriptor B does not fit the query "
            "(it needs the graph spread, the query's SpreadOptions and "
            "channel)");
    if (!has_query_)
        throw InputError("TableOverlapBound::search: no query assigned");
}

SimilarityResult TableOverlapBound::search(const Descriptor& b,
                                           double score_floor) const
{
    check_search(b, score_floor);
    thread_local std::vector<std::uint32_t> reaching;
    reaching_keys(b.facets, b.weights, score_floor, reaching);
    return search(b, score_floor, reaching);
}

SimilarityResult TableOverlapBound::search(
    const Descriptor& b, double score_floor,
    std::span<const std::uint32_t> keys) const
{
    check_search(b, score_floor);
    if (keys.size() > key_count_ / kRestrictedShare)
    {
        // too many to sum one by one: the staged search is faster, and
        // gives the same result by definition
        return table_similarity(
            *tables_, a_, b,
            {.mirroring = mirroring_, .score_floor = score_floor});
    }
    SimilarityResult result;
    result.mass_a = a_.mass;
    result.mass_b = b.mass;
    result.mass_b_rotated = b.mass;
    result.evaluations = key_count_;
    if (a_support_.empty() || b.mass <= 0.0)
        return result;  // as table_similarity()
    result.pruned_evaluations = key_count_ - keys.size();
    const std::size_t rotations = tables_->rotation_count();
    const std::span<const std::uint16_t> mirror = tables_->mirror();
    // Dist summed as table_similarity() sums it: A's support in facet
    // order, in double
    const auto dist = [&](std::uint32_t key) {
        const bool mirrored = key >= rotations;
        const std::uint16_t* table =
            tables_->table(mirrored ? key - rotations : key).data();
        double sum = 0.0;
        for (const std::uint16_t t : a_support_)
        {
            const std::uint16_t s = mirrored ? mirror[table[t]] : table[t];
            sum += static_cast<double>(std::min(a_.values[t], b.values[s]));
        }
        return sum;
    };
    const std::uint32_t none = std::numeric_limits<std::uint32_t>::max();
    double best = score_floor;
    std::uint32_t best_key = none;
    for (const std::uint32_t key : keys)  // ascending: ties keep the first
    {
        const double score = dist(key);
        if (score > best || (score == best && best_key == none))
        {
            best = score;
            best_key = key;
        }
    }
    if (best_key == none)
    {
        result.is_below_floor = true;
        return result;
    }
    const bool mirrored = best_key >= rotations;
    result.score = best;
    result.is_mirrored = mirrored;
    result.rotation =
        tables_->rotation(mirrored ? best_key - rotations : best_key);
    if (mirrored)
        result.rotation =
            result.rotation * CorrespondenceTables::mirror_matrix();
    return result;
}

std::size_t TableOverlapBound::memory_bytes() const
{
    return (a_.values.capacity() + k_.capacity() + fine_max_.capacity() +
            coarse_max_.capacity()) *
               sizeof(float) +
           (a_support_.capacity() + met_facet_.capacity()) *
               sizeof(std::uint16_t) +
           (slot_key_.capacity() + fine_offsets_.capacity() +
            coarse_offsets_.capacity()) *
               sizeof(std::uint32_t);
}

}  // namespace salient::retrieval
