// SPDX-License-Identifier: GPL-3.0-or-later
// Query-by-example over a set of described shapes (§3.2.4, §3.3): the
// seed's coarse-to-fine strategy (relation descriptor over everything, the
// best m re-ranked by one salience descriptor), a combined strategy over
// all four channels, the D2 baseline, and a combination with D2. The exact
// rotational search runs only where it can change the top k: candidates are
// visited in decreasing order of an admissible upper bound of their score
// (rotation-invariant signatures, similarity.h) and the visit stops as soon
// as no bound can beat the k-th exact score, so the result is the same as
// an exhaustive search.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "salient/retrieval/d2.h"
#include "salient/retrieval/descriptors.h"
#include "salient/retrieval/similarity.h"
#include "salient/retrieval/store.h"

namespace salient::retrieval {

/// m of §3.3.2: how many coarse results the fine search re-ranks.
inline constexpr std::size_t kDefaultFineCount = 8;
/// Results returned by default.
inline constexpr std::size_t kDefaultTopCount = 10;
/// Weight of the global distributions in Strategy::CombinedD2 (D2) and
/// Strategy::CombinedD2Mu (the mean of D2 and mu). Choice: equal weight to
/// the salience and the distribution terms, each in [0, 1]; measured in
/// docs/retrieval.md.
inline constexpr double kDefaultD2Weight = 0.5;

/// How a query ranks the database.
enum class Strategy : std::uint8_t
{
    /// Recognition by components (§3.3.1): the relation descriptor.
    Relation,
    /// Coarse relation, the best m re-ranked by protrusion (§3.3.2).
    Protrusion,
    /// Coarse relation, the best m re-ranked by boundary strength.
    BoundaryStrength,
    /// Coarse relation, the best m re-ranked by relative size.
    RelativeSize,
    /// Beyond the seed: the mean of the four channels' normalised
    /// similarities, over every model.
    Combined,
    /// The D2 shape distribution (Osada et al. 2002), L1 of the PDFs.
    D2,
    /// Beyond the seed: (1 - w) Combined + w (1 - L1 / 2) with w the D2
    /// weight.
    CombinedD2,
    /// Beyond the seed: the distribution of the geodesic integral mu
    /// (mu_distribution.h), 1 - L1 / 2 of the PDFs.
    Mu,
    /// Beyond the seed: D2 and mu fused with weights that make their
    /// dissimilarities commensurate (FusionWeights).
    D2Mu,
    /// Beyond the seed: Combined, D2 and mu fused likewise, the
    /// distributions together weighing w, the D2 weight.
    CombinedD2Mu,
    /// Beyond the seed: the distribution of geodesic / Euclidean distance
    /// ratios (ratio_distribution.h), 1 - L1 / 2 of the PDFs.
    Ratio,
    /// Beyond the seed: D2, mu and ratio fused (FusionWeights).
    D2MuRatio,
    /// Beyond the seed: Combined, D2, mu and ratio fused, the three
    /// distributions together weighing w, the D2 weight.
    CombinedD2MuRatio,
    /// Beyond the seed: the Laplace–Beltrami spectrum (laplace_spectrum.h),
    /// spectrum_similarity().
    Spectrum,
    /// Beyond the seed: D2, mu, ratio and the spectrum fused (FusionWeights).
    D2MuRatioSpectrum,
    /// Beyond the seed: Combined, D2, mu, ratio and the spectrum fused, the
    /// four global descriptors together weighing w, the D2 weight.
    CombinedD2MuRatioSpectrum,
};

/// The strategy's command-line name: relation, protrusion, boundary, size,
/// combined, d2, combined-d2, mu, d2-mu, combined-d2-mu, ratio, d2-mu-ratio,
/// combined-d2-mu-ratio, spectrum, d2-mu-ratio-spectrum,
/// combined-d2-mu-ratio-spectrum.
[[nodiscard]] std::string_view to_string(Strategy strategy);
/// A short description for a user interface, e.g. "relation (coarse,
/// §3.3.1)" or "combined + D2 + mu + ratios + spectrum".
[[nodiscard]] std::string_view describe(Strategy strategy);
/// The strategy with that command-line name, if any.
[[nodiscard]] std::optional<Strategy> strategy_from_string(
    std::string_view name);
/// Every strategy, in declaration order.
[[nodiscard]] std::span<const Strategy> all_strategies();
/// Every strategy's command-line name, in declaration order, joined by
/// `separator` (for option defaults, help and error messages).
[[nodiscard]] std::string strategy_names(std::string_view separator);
/// True for the strategies that search rotations (every one but D2, Mu,
/// Ratio, Spectrum, D2Mu, D2MuRatio and D2MuRatioSpectrum, which compare
/// global descriptors only).
[[nodiscard]] bool uses_rotation_search(Strategy strategy);

/// Which rotation search evaluates Similarity (eq. 3.3).
enum class RotationSearch : std::uint8_t
{
    Table,     ///< the seed's correspondence tables (eq. 3.4), graph spread
    Accurate,  ///< unquantised rotations, exact spread (similarity.h)
};

/// The accurate search's budget in a ranking (SearchOptions::accurate).
inline constexpr AccurateSearchOptions kSearchAccurateBudget = [] {
    AccurateSearchOptions o;
    o.exact_hypotheses = 16;
    o.refine_count = 1;
    o.refine_evaluations = 24;
    return o;
}();

/// Table-mode queries of the seed strategies against at least this many
/// candidates build the query's TableOverlapBound of the relation channel
/// (SearchOptions::overlap_bound_candidates). Choice: about where building
/// it (about 40 ms and 71 MB at n = 8) starts to cost less than the
/// rotational searches it saves: measured in docs/retrieval.md.
inline constexpr std::size_t kOverlapBoundCandidates = 1000;

/// Table-mode queries of the fusions of combined with the global
/// descriptors against at least this many candidates also build the
/// query's overlap bounds of the three salience channels
/// (SearchOptions::salience_overlap_candidates). Choice: where building
/// them (three more of about 30 ms) starts to pay on synthetic databases:
/// measured in docs/retrieval.md.
inline constexpr std::size_t kSalienceOverlapCandidates = 50000;

/// Models the hybrid search ranks again with the accurate search
/// (SearchOptions::accurate_rerank, `--rotation hybrid`). Choice: measured
/// on psb-dev in docs/retrieval.md.
inline constexpr std::size_t kDefaultAccurateRerank = 16;

/// Options of SearchIndex::query().
struct SearchOptions
{
    Strategy strategy = Strategy::Combined;
    RotationSearch rotation = RotationSearch::Table;
    /// Also match mirror images. Choice: yes; a left-handed and a
    /// right-handed model of the same object are the same shape to a user
    /// browsing a collection (measured both ways in docs/retrieval.md).
    Mirroring mirroring = Mirroring::Include;
    std::size_t top = kDefaultTopCount;  ///< results, >= 1
    /// m of §3.3.2, >= 1: coarse results the fine strategies re-rank.
    std::size_t refine = kDefaultFineCount;
    /// Weight of D2 in CombinedD2, and of the global descriptors together
    /// in CombinedD2Mu, CombinedD2MuRatio and CombinedD2MuRatioSpectrum,
    /// [0, 1].
    double d2_weight = kDefaultD2Weight;
    /// Skip candidates whose upper bound cannot reach the top (exact
    /// either way); false scores every model (for measuring the bound).
    bool use_bounds = true;
    /// Approximate pre-filter, beyond the seed: when > 0 and there are more
    /// candidates, only the `prefilter` nearest to the query by
    /// harmonic_distance() of the relation signatures (rotation-invariant
    /// spherical-harmonic band energies; ties to the smaller index) are
    /// searched, for every strategy but D2. The top k may then differ from
    /// the exhaustive one (recall measured by bench/retrieval_scale_bench,
    /// docs/retrieval.md). 0, the default, keeps the search exact.
    std::size_t prefilter = 0;
    /// Table-mode queries of the seed strategies (relation and the fine
    /// ones, whose coarse stage searches every candidate) with at least
    /// this many candidates rule most of them out by the query's
    /// single-part overlap bound (overlap_bound.h) before any rotational
    /// search, and search the rest over the tables that may reach the
    /// floor only; the results are the same either way. The combinations
    /// with the global descriptors (CombinedD2 and the fused ones) use it
    /// for their relation channel, and rule out a candidate whose relation
    /// score cannot give the mean what it needs; Combined alone builds the
    /// overlap bounds of all four channels instead (the relation's alone
    /// was measured slower) and rules out a candidate whose four bounds
    /// cannot give the mean what it needs. 0 always, SIZE_MAX never.
    std::size_t overlap_bound_candidates = kOverlapBoundCandidates;
    /// Table-mode queries of the combinations with the global descriptors
    /// with at least this many candidates also build the overlap bounds of
    /// the salience channels (one value level each), as Combined does from
    /// overlap_bound_candidates; the results are the same either way. 0
    /// always, SIZE_MAX never.
    std::size_t salience_overlap_candidates = kSalienceOverlapCandidates;
    /// Beyond the seed: with RotationSearch::Table and M > 0, the table
    /// ranking's best M models are ranked again by the same strategy with
    /// the accurate search (`accurate`'s budget) and come first, in that
    /// order and with their accurate scores; the others follow in table
    /// order with their table scores (so scores may rise past the M-th).
    /// Most of the accurate search's ranking at a fraction of its cost
    /// (docs/retrieval.md). Ignored by D2 and by RotationSearch::Accurate;
    /// 0, the default, leaves the table ranking.
    std::size_t accurate_rerank = 0;
    /// The accurate rotation search's budget (RotationSearch::Accurate);
    /// its `mirroring` is ignored for `mirroring` above. Choice: a lighter
    /// budget than accurate_similarity()'s defaults (kSearchAccurateBudget:
    /// 16 hypotheses scored exactly and one refined with 24 evaluations, 40
    /// evaluations of eq. 3.2 instead of 144): on psb-dev it ranks as well
    /// (NN, FT and DCG of every strategy within 0.01 of the default
    /// budget's) at about a third of the time (docs/retrieval.md).
    AccurateSearchOptions accurate = kSearchAccurateBudget;

    /// \throw InvalidOptions naming the field and value out of range
    void validate() const;
};

/// Pairs of entries whose mean dissimilarity scales a descriptor in
/// FusionWeights: every pair up to this many, else this many drawn with a
/// fixed seed. D2 and mu cost little per pair.
inline constexpr std::size_t kFusionDistributionPairs = 8192;
/// The same for the Combined term, whose pairs are rotational searches.
/// Choice: 256 pairs estimate a mean near 0.6 to about 0.01 on psb-dev, at
/// about 0.1 s of CPU once per index and rotation search (docs/retrieval.md).
inline constexpr std::size_t kFusionCombinedPairs = 256;

/// The weights of the fused strategies (D2Mu, CombinedD2Mu, D2MuRatio,
/// CombinedD2MuRatio, D2MuRatioSpectrum, CombinedD2MuRatioSpectrum), beyond
/// the seed: their score is combined s_C + d2 s_D2 + mu s_mu + ratio
/// s_ratio + spectrum s_spectrum, with s the
/// terms' scores in [0, 1] and the weights summing to 1, so it is in
/// [0, 1] too. Each term's dissimilarity 1 - s is divided by its mean m
/// over pairs of the index's entries (kFusionDistributionPairs,
/// kFusionCombinedPairs), so that a term whose values spread over a wide
/// range does not drown one whose differences are small but telling:
/// the weights are proportional to t / m, with t = 1 - w for Combined and
/// w / n for each of the n global descriptors (w = SearchOptions::d2_weight;
/// 1 / n each without Combined). The means need no labels; they change as
/// entries are added.
struct FusionWeights
{
    double combined = 0.0;
    double d2 = 0.0;
    double mu = 0.0;
    double ratio = 0.0;
    double spectrum = 0.0;
    /// The means m the weights came from (1 where no pair was available).
    double combined_mean = 1.0;
    double d2_mean = 1.0;
    double mu_mean = 1.0;
    double ratio_mean = 1.0;
    double spectrum_mean = 1.0;
};

/// One model the index can rank.
struct SearchEntry
{
    std::int64_t id = 0;  ///< store row id (or any caller's id)
    std::string path{};
    std::optional<std::string> label{};
    /// The sphere-map path it took (SphereMapPath's name; empty if unknown).
    std::string sphere_path{};
    std::vector<SpherePart> parts{};  ///< descriptor input
    std::vector<double> d2{};         ///< D2 PDF, empty if unknown
    std::vector<double> mu{};         ///< mu PDF, empty if unknown
    std::vector<double> ratio{};      ///< ratio PDF, empty if unknown
    /// Laplace–Beltrami spectrum (LaplaceSpectrum::eigenvalues), empty if
    /// unknown.
    std::vector<double> spectrum{};
};

/// One ranked result.
struct SearchMatch
{
    std::size_t index = 0;  ///< into SearchIndex::entries()
    std::int64_t id = 0;
    /// The strategy's score, higher is better: a normalised similarity in
    /// [0, 1] (SimilarityResult::normalized()), 1 - L1/2 for D2 and mu,
    /// spectrum_similarity() for the spectrum, the weighted sum for the
    /// fused strategies.
    double score = 0.0;
    /// The relation (coarse) score that admitted it to the fine stage;
    /// equal to `score` for single-stage strategies.
    double coarse_score = 0.0;
    /// True if the fine stage re-ranked it (among the best m).
    bool is_refined = false;
};

/// What a query returns.
struct SearchResult
{
    std::vector<SearchMatch> matches{};  ///< best first, at most `top`
    /// Candidates scored (rotational searches started, or ruled out by
    /// an overlap bound).
    std::size_t exact_evaluations = 0;
    /// Of exact_evaluations, the candidates the query's overlap bound
    /// ruled out before any rotational search (SearchOptions::
    /// overlap_bound_candidates).
    std::size_t overlap_rejections = 0;
    std::size_t candidates = 0;  ///< models that could be ranked
};

/// An in-memory index of described shapes.
///
/// Holds, per entry, its parts and the signatures of the four descriptors
/// of both spreads (4 KiB per entry in all, measured); the descriptors are
/// rebuilt from the parts when an exact search needs them (the same values bit
/// for bit), so that 100 000 entries fit in a few hundred MB. Table-mode
/// queries use the graph spread, Accurate-mode queries the exact one.
/// Candidates are scored in decreasing order of their signature bound, and
/// once the best k are known, each Table-mode search gets the k-th score as
/// its floor (TableSearchOptions::score_floor; for Combined, what the mean
/// still needs of each channel), so hopeless candidates stop early; the
/// top k stay those of scoring every model. Against many candidates
/// (SearchOptions::overlap_bound_candidates), a seed-strategy query first
/// builds its single-part overlap bound (overlap_bound.h), which rules
/// most candidates out without a rotational search and leaves the others
/// only the tables that may reach the floor; the index keeps the memory of
/// the last two of those bounds (about 71 MB each at n = 8) for its next
/// queries. Queries are const and thread-safe.
class SearchIndex
{
public:
    /// \param spread [in] descriptor settings; must match the ones the
    ///               entries' parts were placed for (the database's)
    explicit SearchIndex(const SpreadOptions& spread = {},
                         PartAnchor anchor = PartAnchor::Representative);
    ~SearchIndex();
    SearchIndex(SearchIndex&&) noexcept;
    SearchIndex& operator=(SearchIndex&&) noexcept;

    /// Adds one entry (descriptors and signatures computed here).
    void add(SearchEntry entry);
    /// Adds many entries in parallel, in order.
    void add(std::vector<SearchEntry> entries);

    /// Every indexed model of a store (failed models are skipped), with
    /// parts, distributions and spectrum from the store.
    /// \param include_body [in] as DescribeOptions::include_body
    /// \throw StoreError if reading fails
    [[nodiscard]] static SearchIndex from_store(const ShapeStore& store,
                                                const SpreadOptions& spread,
                                                PartAnchor anchor,
                                                bool include_body);

    [[nodiscard]] std::span<const SearchEntry> entries() const;
    [[nodiscard]] std::size_t size() const;

    /// Ranks every entry against `query` (not added to the index).
    /// \param exclude [in] an entry index to leave out (leave-one-out), or
    ///                SIZE_MAX
    /// \throw InvalidOptions for bad options, InputError if the strategy
    ///        needs D2 and an entry lacks it
    [[nodiscard]] SearchResult query(const SearchEntry& query,
                                     const SearchOptions& options,
                                     std::size_t exclude = SIZE_MAX) const;

    /// query() for the entry at `index`, leaving it out of the ranking.
    [[nodiscard]] SearchResult query_entry(std::size_t index,
                                           const SearchOptions& options) const;

    /// The weights a query with these options fuses its terms with (all 0
    /// for the strategies that fuse nothing). The first call for a rotation
    /// search and mirroring estimates the Combined term's mean by
    /// kFusionCombinedPairs searches (with kSearchAccurateBudget for the
    /// accurate search), kept until the next add().
    [[nodiscard]] FusionWeights fusion_weights(
        const SearchOptions& options) const;

    /// Similarity of two entries for one channel and rotation search.
    [[nodiscard]] SimilarityResult similarity(std::size_t a, std::size_t b,
                                              Channel channel,
                                              RotationSearch rotation,
                                              Mirroring mirroring) const;

private:
    struct Impl;
    struct Prepared;
    [[nodiscard]] SearchResult rank(const SearchEntry& query,
                                    const Prepared& prepared,
                                    const SearchOptions& options,
                                    std::size_t exclude) const;
    [[nodiscard]] SearchResult rank_among(
        const SearchEntry& query, const Prepared& prepared,
        const SearchOptions& options,
        std::vector<std::size_t> candidates) const;
    std::unique_ptr<Impl> impl_;
};

}  // namespace salient::retrieval
