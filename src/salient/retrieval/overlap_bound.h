// SPDX-License-Identifier: GPL-3.0-or-later
// Per-query upper bounds of eq. (3.4) for every correspondence table at
// once, from the overlap of one part of B with Phi_A (beyond the seed): what
// lets a table search against a large database skip most candidates without
// a rotational search, and search the rest over a few tables only, with the
// same result as table_similarity().
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "salient/retrieval/descriptors.h"
#include "salient/retrieval/similarity.h"

namespace salient::retrieval {

/// Largest number of value levels of a TableOverlapBound.
inline constexpr int kMaxOverlapLevels = 16;

/// Upper bounds of Dist(A, B, R, k) of eq. (3.4) for every table R (and its
/// mirror image) against any B, from B's parts alone, for one query A.
///
/// B's seed descriptor is Phi_B = max_j phi_j (or sum_j phi_j), phi_j the
/// part j spread over the dual-graph neighbourhood of its facet g_j with
/// value V_j (eq. 3.1). Since min(a, max_j x_j) <= sum_j min(a, x_j),
///   Dist(A, B, R) <= sum_j K_R(g_j, V_j),
///   K_R(g, v) = sum over the neighbourhood s of g of
///               min(v falloff_g(s), Phi_A(P_R^-1 s)),
/// P_R the table's permutation: the overlap of one part placed at g with
/// A, under that very table. The bound is exact when B's neighbourhoods are
/// disjoint and loose by what they share where A has mass. Unlike a bound
/// through the rotation itself, it needs no allowance for the tables'
/// departure from the rotation (up to 0.25 rad at n = 8), and unlike the
/// rank bounds of similarity.h it knows where B's parts lie relative to
/// each other: against 100 000 random part sets it leaves 1 in 17 of the
/// candidates the rank bounds leave, and those only a few tables each
/// (docs/retrieval.md).
///
/// The query builds K for every facet g, table and value level (part values
/// round up to the next of `value_levels` levels; relation descriptors, all
/// V = 1, need one): 1280 x 7680 floats per level at n = 8 (39 MB), about
/// 26 to 34 ms with both cores (once the memory is there; assign() reuses
/// it).
/// Block maxima over groups of 16 and 4 tables whose reference facets are
/// near one another (same spin) let a candidate be ruled out, or its
/// reaching tables listed, in about 9 microseconds. Thread-safe for
/// concurrent const use.
class TableOverlapBound
{
public:
    /// A bound without a query yet (assign() gives it one): the block
    /// structure of the tables, which does not depend on the query.
    /// \param tables  [in] the correspondence tables (kept by reference)
    /// \param builder [in] the DescriptorBuilder of the descriptors (its
    ///                neighbourhoods and falloffs; kept by reference)
    /// \param mirroring [in] whether the mirrored tables are bounded too
    /// \param value_levels [in] [1, kMaxOverlapLevels]
    /// \throw InvalidOptions if an option is out of range.
    /// \throw InputError if the builder's tessellation is not the tables'.
    TableOverlapBound(const CorrespondenceTables& tables,
                      const DescriptorBuilder& builder, Mirroring mirroring,
                      int value_levels = 1);
    /// The same, then assign(a).
    TableOverlapBound(const CorrespondenceTables& tables,
                      const DescriptorBuilder& builder, const Descriptor& a,
                      Mirroring mirroring, int value_levels = 1);

    /// Makes `a` (Spread::Graph, the builder's options) the query, reusing
    /// the memory of the previous one.
    /// \throw InputError if `a` does not fit the tables or the builder.
    void assign(const Descriptor& a);
    /// True once a query was assigned.
    [[nodiscard]] bool has_query() const { return has_query_; }

    /// Number of bounded tables: rotation_count(), twice that with mirrors;
    /// key r < rotation_count() is table r, rotation_count() + r its mirror
    /// image (the keys of table_similarity()'s tie rule).
    [[nodiscard]] std::size_t key_count() const { return key_count_; }
    [[nodiscard]] Mirroring mirroring() const { return mirroring_; }
    [[nodiscard]] int value_levels() const { return levels_; }

    /// max over keys of the bound for a B with parts on `facets` with
    /// values `values` (a Descriptor's facets and weights): >= the table
    /// search's Similarity of A and any such B. With a finite `cap`, the
    /// search for the maximum stops once it is known to reach the cap and
    /// returns a value >= cap that the maximum reaches (for a caller that
    /// has a bound of its own of `cap`); below the cap, the maximum itself.
    /// A branch and bound over the block maxima: a few microseconds.
    /// \pre facets.size() == values.size(), facets < facet_count
    [[nodiscard]] double upper_bound(
        std::span<const std::uint32_t> facets, std::span<const double> values,
        double cap = std::numeric_limits<double>::infinity()) const;

    /// True if the bound of some key reaches `floor` (false proves that the
    /// table search's Similarity is below it).
    [[nodiscard]] bool may_reach(std::span<const std::uint32_t> facets,
                                 std::span<const double> values,
                                 double floor) const;

    /// The keys whose bound reaches `floor`, ascending.
    void reaching_keys(std::span<const std::uint32_t> facets,
                       std::span<const double> values, double floor,
                       std::vector<std::uint32_t>& keys) const;

    /// table_similarity(tables, a, b, {mirroring, score_floor}) for the A
    /// this bound was built for: the same score, rotation, mirror flag and
    /// is_below_floor, by evaluating only the reaching keys (every other
    /// key scores below the floor), or by table_similarity() itself when
    /// more than an eighth of the keys reach. `evaluations` counts every
    /// key ruled on, `pruned_evaluations` those ruled out.
    /// \param b [in] Spread::Graph, the same options and channel as A
    /// \param score_floor [in] finite, as TableSearchOptions::score_floor
    /// \throw InputError if `b` does not fit.
    /// \throw InvalidOptions if score_floor is not finite.
    [[nodiscard]] SimilarityResult search(const Descriptor& b,
                                          double score_floor) const;
    /// search() with the reaching keys already found: `reaching` must be
    /// what reaching_keys(b.facets, b.weights, score_floor) gives, so that
    /// a caller that has ruled on the candidate walks the bound once.
    [[nodiscard]] SimilarityResult search(
        const Descriptor& b, double score_floor,
        std::span<const std::uint32_t> reaching) const;

    /// Bytes held.
    [[nodiscard]] std::size_t memory_bytes() const;

private:
    // the argument checks of search()
    void check_search(const Descriptor& b, double score_floor) const;
    // offset of the (level, facet) row of a part with value `value`, or
    // SIZE_MAX if the part adds nothing (value <= 0)
    [[nodiscard]] std::size_t row(std::uint32_t facet, double value) const;
    // the rows of B's parts, and the slack factor of their float sums
    [[nodiscard]] double gather_rows(std::span<const std::uint32_t> facets,
                                     std::span<const double> values,
                                     std::vector<std::size_t>& rows) const;
    // the sums over `rows` of each coarse block's maxima (a thread-local
    // vector, valid until this thread's next call)
    [[nodiscard]] const std::vector<float>& coarse_sums(
        std::span<const std::size_t> rows) const;
    // the sums over `rows` of a fine block's maxima and of one slot's
    // bounds (in row order: the same float sums wherever they are taken)
    [[nodiscard]] float fine_block_sum(std::span<const std::size_t> rows,
                                       std::uint32_t block) const;
    [[nodiscard]] float slot_sum(std::span<const std::size_t> rows,
                                 std::uint32_t slot) const;
    // calls visit(slot) for every slot whose bound reaches `floor`, in slot
    // order, until visit returns false
    template <typename Visit>
    void visit_reaching(std::span<const std::size_t> rows, double slack,
                        double floor, Visit visit) const;

    const CorrespondenceTables* tables_;
    const DescriptorBuilder* builder_;
    // P_R^-1 s for every facet s (rows) and slot
    std::vector<std::uint16_t> met_facet_;
    bool has_query_ = false;
    Descriptor a_{};                        // the query
    std::vector<std::uint16_t> a_support_;  // facets with Phi_A > 0
    Mirroring mirroring_ = Mirroring::Exclude;
    int levels_ = 1;
    std::size_t facet_count_ = 0;
    std::size_t key_count_ = 0;
    // The keys in slot order, grouped so that each block is a run of
    // slots: fine blocks (about 4 tables whose reference facets lie in one
    // facet of the icosphere of half the frequency, one spin, one pass)
    // within coarse blocks (about 16: a quarter of the frequency).
    std::vector<std::uint32_t> slot_key_;
    std::vector<std::uint32_t> fine_offsets_;    // fine block -> slots
    std::vector<std::uint32_t> coarse_offsets_;  // coarse -> fine blocks
    std::vector<std::uint32_t> tile_offsets_;    // tile -> coarse blocks
    // per (level, facet) row: K over the slots, and its maxima over the
    // fine and the coarse blocks
    std::vector<float> k_;
    std::vector<float> fine_max_;
    std::vector<float> coarse_max_;
};

}  // namespace salient::retrieval
