// SPDX-License-Identifier: GPL-3.0-or-later
// Coarse-to-fine query-by-example with bound-ordered exact scoring
// (search.h).
#include "salient/retrieval/search.h"

#include <tbb/collaborative_call_once.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>
#include <utility>

#include "salient/core/error.h"
#include "salient/retrieval/indexer.h"
#include "salient/retrieval/laplace_spectrum.h"
#include "salient/retrieval/mu_distribution.h"
#include "salient/retrieval/overlap_bound.h"

namespace salient::retrieval {
namespace {

// Every strategy's command-line name and description, in declaration
// order (the table is indexed by the enum's value).
struct StrategyInfo
{
    Strategy strategy;
    std::string_view name;
    std::string_view description;
};
constexpr std::array<StrategyInfo, 16> kStrategyInfo = {{
    {Strategy::Relation, "relation", "relation (coarse, §3.3.1)"},
    {Strategy::Protrusion, "protrusion", "protrusion (fine)"},
    {Strategy::BoundaryStrength, "boundary", "boundary strength (fine)"},
    {Strategy::RelativeSize, "size", "relative size (fine)"},
    {Strategy::Combined, "combined", "combined (all four)"},
    {Strategy::D2, "d2", "D2 shape distribution"},
    {Strategy::CombinedD2, "combined-d2", "combined + D2"},
    {Strategy::Mu, "mu", "mu distribution"},
    {Strategy::D2Mu, "d2-mu", "D2 + mu"},
    {Strategy::CombinedD2Mu, "combined-d2-mu", "combined + D2 + mu"},
    {Strategy::Ratio, "ratio", "geodesic / Euclidean ratios"},
    {Strategy::D2MuRatio, "d2-mu-ratio", "D2 + mu + ratios"},
    {Strategy::CombinedD2MuRatio, "combined-d2-mu-ratio",
     "combined + D2 + mu + ratios"},
    {Strategy::Spectrum, "spectrum", "Laplace–Beltrami spectrum"},
    {Strategy::D2MuRatioSpectrum, "d2-mu-ratio-spectrum",
     "D2 + mu + ratios + spectrum"},
    {Strategy::CombinedD2MuRatioSpectrum, "combined-d2-mu-ratio-spectrum",
     "combined + D2 + mu + ratios + spectrum"},
}};
static_assert([] {
    for (std::size_t i = 0; i < kStrategyInfo.size(); ++i)
        if (static_cast<std::size_t>(kStrategyInfo[i].strategy) != i)
            return false;
    return true;
}());

constexpr std::array<Strategy, kStrategyInfo.size()> kStrategies = [] {
    std::array<Strategy, kStrategyInfo.size()> out{};
    for (std::size_t i = 0; i < out.size(); ++i)
        out[i] = kStrategyInfo[i].strategy;
    return out;
}();

// The strategy's row of kStrategyInfo, or null for a value outside the enum.
const StrategyInfo* info_of(Strategy s)
{
    const auto i = static_cast<std::size_t>(s);
    return i < kStrategyInfo.size() ? &kStrategyInfo[i] : nullptr;
}

// Exact evaluations are run in batches of this many candidates (in bound
// order) between two checks of the stopping rule: enough to keep both
// cores busy, few enough that little work is wasted past the stop.
constexpr std::size_t kBatch = 16;

// Seed of the pairs that estimate the fused strategies' means.
constexpr std::uint64_t kPairSeed = 0xf05e'0000'0000'0001ULL;

// Every pair i < j of n entries if there are at most `most`, else `most`
// pairs of distinct entries drawn with `seed`.
std::vector<std::pair<std::size_t, std::size_t>> sample_pairs(
    std::size_t n, std::size_t most, std::uint64_t seed)
{
    std::vector<std::pair<std::size_t, std::size_t>> out;
    if (n < 2)
        return out;
    if (n * (n - 1) / 2 <= most)
    {
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = i + 1; j < n; ++j)
                out.emplace_back(i, j);
        return out;
    }
    SplitMix64 rng(seed);
    out.reserve(most);
    while (out.size() < most)
    {
        const std::size_t i = rng.next() % n;
        std::size_t j = rng.next() % (n - 1);
        if (j >= i)
            ++j;
        out.emplace_back(i, j);
    }
    return out;
}

// A mean dissimilarity, 1 when there is nothing to average or it is 0
// (every pair identical), so that it can divide.
double mean_or_one(double sum, std::size_t count)
{
    const double m = count > 0 ? sum / static_cast<double>(count) : 0.0;
    return m > 0.0 ? m : 1.0;
}

std::size_t channel_index(Channel c)
{
    return static_cast<std::size_t>(c);
}

}  // namespace

std::string_view to_string(Strategy s)
{
    const StrategyInfo* info = info_of(s);
    return info != nullptr ? info->name : "unknown";
}

std::string_view describe(Strategy s)
{
    const StrategyInfo* info = info_of(s);
    return info != nullptr ? info->description : "unknown";
}

bool uses_rotation_search(Strategy s)
{
    return s != Strategy::D2 && s != Strategy::Mu && s != Strategy::D2Mu &&
           s != Strategy::Ratio && s != Strategy::D2MuRatio &&
           s != Strategy::Spectrum && s != Strategy::D2MuRatioSpectrum;
}

namespace {

// True for the strategies that score all four channels (Combined alone or
// fused with the global descriptors).
bool uses_all_channels(Strategy s)
{
    return s == Strategy::Combined || s == Strategy::CombinedD2 ||
           s == Strategy::CombinedD2Mu || s == Strategy::CombinedD2MuRatio ||
           s == Strategy::CombinedD2MuRatioSpectrum;
}

}  // namespace

std::optional<Strategy> strategy_from_string(std::string_view name)
{
    for (const Strategy s : kStrategies)
        if (to_string(s) == name)
            return s;
    return std::nullopt;
}

std::span<const Strategy> all_strategies()
{
    return kStrategies;
}

std::string strategy_names(std::string_view separator)
{
    std::string out;
    for (const Strategy s : kStrategies)
    {
        if (!out.empty())
            out += separator;
        out += to_string(s);
    }
    return out;
}

void SearchOptions::validate() const
{
    if (top < 1)
        throw InvalidOptions("SearchOptions::top must be >= 1, got 0");
    if (refine < 1)
        throw InvalidOptions("SearchOptions::refine must be >= 1, got 0");
    if (!(d2_weight >= 0.0 && d2_weight <= 1.0))
        throw InvalidOptions(
            "SearchOptions::d2_weight must be in [0, 1], got " +
            std::to_string(d2_weight));
    accurate.validate();
}

// Signatures of one entry, both spreads. Choice: the descriptors
// themselves (8 x 20 n^2 floats, 40 KB at n = 8) are not kept but rebuilt
// from the parts when an exact search needs them (a few microseconds
// against a rotational search of a millisecond or a tenth of one), so that
// a database of 100 000 shapes fits in memory; the rebuilt descriptors are
// the same bit for bit (DescriptorBuilder::build is deterministic).
struct SearchIndex::Prepared
{
    std::array<Signature, kChannelCount> graph_signature{};
    std::array<Signature, kChannelCount> exact_signature{};
    // the graph descriptors' part facets and per-channel values, for the
    // overlap bounds (a candidate they rule out is never described)
    std::vector<std::uint32_t> part_facets{};
    std::array<std::vector<double>, kChannelCount> part_values{};
    // the logarithms of the spectrum's eigenvalues (empty if it has none,
    // or one that is not positive and finite)
    std::vector<double> log_spectrum{};
};

namespace {

// The descriptors of one shape, built on first use per channel and spread.
class LazyDescriptors
{
public:
    LazyDescriptors(const DescriptorBuilder& builder,
                    std::span<const SpherePart> parts, PartAnchor anchor)
        : builder_(&builder), parts_(parts), anchor_(anchor)
    {}

    [[nodiscard]] const Descriptor& get(Channel ch, Spread mode)
    {
        const std::size_t c = static_cast<std::size_t>(ch);
        auto& slot = mode == Spread::Graph ? graph_[c] : exact_[c];
        if (!slot)
            slot = builder_->build(parts_, ch, mode, anchor_);
        return *slot;
    }

private:
    const DescriptorBuilder* builder_;
    std::span<const SpherePart> parts_;
    PartAnchor anchor_;
    std::array<std::optional<Descriptor>, kChannelCount> graph_{};
    std::array<std::optional<Descriptor>, kChannelCount> exact_{};
};

// Relative margin taken off a normalised floor before it is passed to the
// table search as a raw one, against the rounding of the normalisation.
constexpr double kFloorMargin = 1e-9;
// Overlap bounds an index keeps for its next queries (one per channel: a
// combined query's four).
constexpr std::size_t kPooledOverlapBounds = 4;
// What normalized_similarity() returns for a candidate its overlap bound
// rules out (below any floor, like -1 for one a search found below it).
constexpr double kRuledOut = -2.0;

}  // namespace

struct SearchIndex::Impl
{
    SpreadOptions spread;
    PartAnchor anchor;
    DescriptorBuilder builder;
    SignatureBuilder signatures;
    // Built on the first Table-mode comparison: they dominate the set-up
    // time (about 85 % of loading a 95-model database), and D2 and
    // Accurate queries never need them.
    mutable std::once_flag tables_once;
    mutable std::unique_ptr<CorrespondenceTables> tables_storage;
    std::vector<SearchEntry> entries;
    std::vector<Prepared> prepared;
    mutable tbb::enumerable_thread_specific<SimilarityWorkspace> workspaces;
    // Overlap bounds kept from one query to the next: filling 50 MB of
    // fresh pages per query costs more than computing the bound.
    mutable std::mutex overlap_mutex;
    mutable std::vector<std::unique_ptr<TableOverlapBound>> overlap_pool;
    // The fused strategies' mean dissimilarities (FusionWeights), computed
    // on first use and reset by add(): the distributions', and Combined's
    // per rotation search and mirroring. collaborative_call_once lets the
    // waiting threads help with the parallel work instead of blocking
    // inside a TBB task.
    struct Means
    {
        tbb::collaborative_once_flag distributions_once;
        double d2 = 1.0;
        double mu = 1.0;
        double ratio = 1.0;
        double spectrum = 1.0;
        std::array<tbb::collaborative_once_flag, 4> combined_once;
        std::array<double, 4> combined{1.0, 1.0, 1.0, 1.0};
    };
    mutable std::unique_ptr<Means> means = std::make_unique<Means>();

    Impl(const SpreadOptions& s, PartAnchor a)
        : spread(s), anchor(a), builder(s), signatures(builder)
    {}

    [[nodiscard]] const CorrespondenceTables& tables() const
    {
        std::call_once(tables_once, [&] {
            tables_storage =
                std::make_unique<CorrespondenceTables>(builder.sphere());
        });
        return *tables_storage;
    }

    // The query's overlap bound of channel `c`, from the pool if it has
    // one of that kind.
    [[nodiscard]] std::unique_ptr<TableOverlapBound> take_overlap(
        const Descriptor& a, Mirroring mirroring, int levels) const
    {
        std::unique_ptr<TableOverlapBound> bound;
        {
            const std::lock_guard lock(overlap_mutex);
            const auto it = std::find_if(
                overlap_pool.begin(), overlap_pool.end(), [&](const auto& b) {
                    return b->mirroring() == mirroring &&
                           b->value_levels() == levels;
                });
            if (it != overlap_pool.end())
            {
                bound = std::move(*it);
                overlap_pool.erase(it);
            }
        }
        if (!bound)
            bound = std::make_unique<TableOverlapBound>(tables(), builder,
                                                        mirroring, levels);
        bound->assign(a);
        return bound;
    }

    // Back to the pool, which keeps the last few.
    void give_back(std::unique_ptr<TableOverlapBound> bound) const
    {
        if (!bound)
            return;
        const std::lock_guard lock(overlap_mutex);
        overlap_pool.push_back(std::move(bound));
        if (overlap_pool.size() > kPooledOverlapBounds)
            overlap_pool.erase(overlap_pool.begin());
    }

    [[nodiscard]] LazyDescriptors descriptors(const SearchEntry& e) const
    {
        return {builder, e.parts, anchor};
    }

    [[nodiscard]] Prepared prepare(const SearchEntry& e) const
    {
        Prepared p;
        for (std::size_t c = 0; c < kChannelCount; ++c)
        {
            Descriptor graph =
                builder.build(e.parts, kChannels[c], Spread::Graph, anchor);
            p.graph_signature[c] = signatures.compute(graph);
            if (c == 0)
                p.part_facets = std::move(graph.facets);
            p.part_values[c] = std::move(graph.weights);
            p.exact_signature[c] = signatures.compute(
                builder.build(e.parts, kChannels[c], Spread::Exact, anchor));
        }
        for (const double v : e.spectrum)
        {
            if (!(v > 0.0) || !std::isfinite(v))
            {
                p.log_spectrum.clear();
                break;
            }
            p.log_spectrum.push_back(std::log(v));
        }
        return p;
    }

    // normalized() Similarity of the query (descriptors `q`) and entry `i`;
    // with a floor, any value below `floor` when the score provably is
    // (the table search stops early then, or the query's overlap bound of
    // the channel, if given, rules the entry out without a search).
    [[nodiscard]] double normalized_similarity(
        LazyDescriptors& q, std::size_t i, Channel ch, RotationSearch rotation,
        Mirroring mirroring, const AccurateSearchOptions& accurate,
        double floor = -std::numeric_limits<double>::infinity(),
        const TableOverlapBound* overlap = nullptr) const
    {
        if (rotation == RotationSearch::Table)
        {
            const Descriptor& a = q.get(ch, Spread::Graph);
            const std::size_t c = channel_index(ch);
            // normalized() = score / max(mass_a, mass_b) for the tables
            // (the signature holds the descriptor's mass)
            const double m =
                std::max(a.mass, prepared[i].graph_signature[c].mass);
            const bool has_floor =
                std::isfinite(floor) && floor > 0.0 && m > 0.0;
            const double raw_floor =
                has_floor ? floor * m * (1.0 - kFloorMargin) : 0.0;
            // the keys whose overlap bound reaches the floor, found once:
            // none rules the candidate out, and the search sums only them
            thread_local std::vector<std::uint32_t> reaching;
            const bool is_bounded = has_floor && overlap != nullptr;
            if (is_bounded)
            {
                overlap->reaching_keys(prepared[i].part_facets,
                                       prepared[i].part_values[c], raw_floor,
                                       reaching);
                if (reaching.empty())
                    return kRuledOut;
            }
            LazyDescriptors d = descriptors(entries[i]);
            const Descriptor& b = d.get(ch, Spread::Graph);
            const SimilarityResult r =
                is_bounded ? overlap->search(b, raw_floor, reaching)
                           : table_similarity(tables(), a, b,
                                              {.mirroring = mirroring,
                                               .score_floor = raw_floor});
            if (r.is_below_floor)
                return -1.0;
            return r.normalized();
        }
        LazyDescriptors d = descriptors(entries[i]);
        return similarity(q.get(ch, Spread::Exact), d.get(ch, Spread::Exact),
                          rotation, mirroring, accurate)
            .normalized();
    }

    [[nodiscard]] SimilarityResult similarity(
        const Descriptor& a, const Descriptor& b, RotationSearch rotation,
        Mirroring mirroring, const AccurateSearchOptions& accurate = {}) const
    {
        if (rotation == RotationSearch::Table)
            return table_similarity(tables(), a, b, {.mirroring = mirroring});
        AccurateSearchOptions opt = accurate;
        opt.mirroring = mirroring;
        return accurate_similarity(builder, a, b, opt, workspaces.local());
    }

    // Upper bound of normalized() similarity (admissible: the raw bound is,
    // and both are divided by the same max of the unrotated masses).
    [[nodiscard]] static double normalized_bound(const Prepared& a,
                                                 const Prepared& b, Channel ch,
                                                 RotationSearch rotation)
    {
        const std::size_t c = channel_index(ch);
        const Signature& sa = rotation == RotationSearch::Table
                                  ? a.graph_signature[c]
                                  : a.exact_signature[c];
        const Signature& sb = rotation == RotationSearch::Table
                                  ? b.graph_signature[c]
                                  : b.exact_signature[c];
        const double m = std::max(sa.mass, sb.mass);
        if (m <= 0.0)
            return 0.0;
        return std::min(1.0, similarity_upper_bound(sa, sb) / m);
    }
};

SearchIndex::SearchIndex(const SpreadOptions& spread, PartAnchor anchor)
    : impl_(std::make_unique<Impl>(spread, anchor))
{}
SearchIndex::~SearchIndex() = default;
SearchIndex::SearchIndex(SearchIndex&&) noexcept = default;
SearchIndex& SearchIndex::operator=(SearchIndex&&) noexcept = default;

void SearchIndex::add(SearchEntry entry)
{
    impl_->prepared.push_back(impl_->prepare(entry));
    impl_->entries.push_back(std::move(entry));
    impl_->means = std::make_unique<Impl::Means>();
}

void SearchIndex::add(std::vector<SearchEntry> entries)
{
    const std::size_t base = impl_->entries.size();
    impl_->prepared.resize(base + entries.size());
    tbb::parallel_for(std::size_t{0}, entries.size(), [&](std::size_t i) {
        impl_->prepared[base + i] = impl_->prepare(entries[i]);
    });
    for (SearchEntry& e : entries)
        impl_->entries.push_back(std::move(e));
    impl_->means = std::make_unique<Impl::Means>();
}

FusionWeights SearchIndex::fusion_weights(const SearchOptions& options) const
{
    const Impl& s = *impl_;
    FusionWeights f;
    // the terms' shares t before the division by their means
    double tc = 0.0;
    double tg = 0.0;
    bool with_ratio = false;
    bool with_spectrum = false;
    switch (options.strategy)
    {
        case Strategy::D2Mu:
            tg = 1.0 / 2.0;
            break;
        case Strategy::D2MuRatio:
            tg = 1.0 / 3.0;
            with_ratio = true;
            break;
        case Strategy::D2MuRatioSpectrum:
            tg = 1.0 / 4.0;
            with_ratio = true;
            with_spectrum = true;
            break;
        case Strategy::CombinedD2Mu:
            tc = 1.0 - options.d2_weight;
            tg = options.d2_weight / 2.0;
            break;
        case Strategy::CombinedD2MuRatio:
            tc = 1.0 - options.d2_weight;
            tg = options.d2_weight / 3.0;
            with_ratio = true;
            break;
        case Strategy::CombinedD2MuRatioSpectrum:
            tc = 1.0 - options.d2_weight;
            tg = options.d2_weight / 4.0;
            with_ratio = true;
            with_spectrum = true;
            break;
        default:
            return f;
    }
    Impl::Means& means = *s.means;
    tbb::collaborative_call_once(means.distributions_once, [&] {
        const auto pairs =
            sample_pairs(s.entries.size(), kFusionDistributionPairs, kPairSeed);
        const auto mean_of = [&](std::vector<double> SearchEntry::*pdf) {
            double sum = 0.0;
            std::size_t count = 0;
            for (const auto& [i, j] : pairs)
            {
                const std::vector<double>& a = s.entries[i].*pdf;
                const std::vector<double>& b = s.entries[j].*pdf;
                if (!a.empty() && a.size() == b.size())
                {
                    sum += 1.0 - pdf_similarity(a, b);
                    ++count;
                }
            }
            return mean_or_one(sum, count);
        };
        means.d2 = mean_of(&SearchEntry::d2);
        means.mu = mean_of(&SearchEntry::mu);
        means.ratio = mean_of(&SearchEntry::ratio);
        double sum = 0.0;
        std::size_t count = 0;
        for (const auto& [i, j] : pairs)
        {
            const std::vector<double>& a = s.prepared[i].log_spectrum;
            const std::vector<double>& b = s.prepared[j].log_spectrum;
            if (!a.empty() && !b.empty())
            {
                sum += 1.0 - log_spectrum_similarity(a, b);
                ++count;
            }
        }
        means.spectrum = mean_or_one(sum, count);
    });
    f.d2_mean = means.d2;
    f.mu_mean = means.mu;
    f.ratio_mean = means.ratio;
    f.spectrum_mean = means.spectrum;
    if (tc > 0.0)
    {
        const std::size_t key =
            2 * static_cast<std::size_t>(options.rotation) +
            (options.mirroring == Mirroring::Include ? 1 : 0);
        tbb::collaborative_call_once(means.combined_once.at(key), [&] {
            const auto pairs =
                sample_pairs(s.entries.size(), kFusionCombinedPairs, kPairSeed);
            SearchOptions o;
            o.strategy = Strategy::Combined;
            o.rotation = options.rotation;
            o.mirroring = options.mirroring;
            o.use_bounds = false;
            o.top = 1;
            o.overlap_bound_candidates = SIZE_MAX;
            std::vector<double> d(pairs.size());
            tbb::parallel_for(std::size_t{0}, pairs.size(), [&](std::size_t k) {
                const auto [i, j] = pairs[k];
                const SearchResult r =
                    rank_among(s.entries[i], s.prepared[i], o, {j});
                d[k] = 1.0 - r.matches.at(0).score;
            });
            double sum = 0.0;
            for (const double v : d)  // in pair order: deterministic
                sum += v;
            means.combined[key] = mean_or_one(sum, d.size());
        });
        f.combined_mean = means.combined[key];
    }
    const double wc = tc / f.combined_mean;
    const double wd = tg / f.d2_mean;
    const double wm = tg / f.mu_mean;
    const double wr = with_ratio ? tg / f.ratio_mean : 0.0;
    const double ws = with_spectrum ? tg / f.spectrum_mean : 0.0;
    const double total = wc + wd + wm + wr + ws;
    f.combined = wc / total;
    f.d2 = wd / total;
    f.mu = wm / total;
    f.ratio = wr / total;
    f.spectrum = ws / total;
    return f;
}

SearchIndex SearchIndex::from_store(const ShapeStore& store,
                                    const SpreadOptions& spread,
                                    PartAnchor anchor, bool include_body)
{
    SearchIndex index(spread, anchor);
    std::vector<SearchEntry> entries;
    for (const ModelRecord& m : store.load_all())
    {
        if (m.status != ModelStatus::Indexed)
            continue;
        SearchEntry e;
        e.id = m.id;
        e.path = m.path;
        e.label = m.label;
        e.sphere_path = m.sphere_path;
        e.parts = sphere_parts(m, include_body);
        for (const NamedArray& a : m.arrays)
        {
            if (a.name == kD2ArrayName)
                e.d2.assign(a.values.begin(), a.values.end());
            else if (a.name == kMuArrayName)
                e.mu.assign(a.values.begin(), a.values.end());
            else if (a.name == kRatioArrayName)
                e.ratio.assign(a.values.begin(), a.values.end());
            else if (a.name == kSpectrumArrayName)
                e.spectrum.assign(a.values.begin(), a.values.end());
        }
        entries.push_back(std::move(e));
    }
    index.add(std::move(entries));
    return index;
}

std::span<const SearchEntry> SearchIndex::entries() const
{
    return impl_->entries;
}
std::size_t SearchIndex::size() const
{
    return impl_->entries.size();
}

SimilarityResult SearchIndex::similarity(std::size_t a, std::size_t b,
                                         Channel channel,
                                         RotationSearch rotation,
                                         Mirroring mirroring) const
{
    const Spread mode =
        rotation == RotationSearch::Table ? Spread::Graph : Spread::Exact;
    LazyDescriptors da = impl_->descriptors(impl_->entries.at(a));
    LazyDescriptors db = impl_->descriptors(impl_->entries.at(b));
    return impl_->similarity(da.get(channel, mode), db.get(channel, mode),
                             rotation, mirroring);
}

namespace {

// Scores candidates in decreasing order of an admissible upper bound until
// none left can enter the best `k`; returns the best k (score desc, index
// asc) and counts the exact evaluations. `score(i, floor)` may return any
// value below `floor` when the score of i is below it (the k-th score so
// far, which only rises: such a candidate cannot enter the best k).
template <typename BoundF, typename ScoreF>
std::vector<SearchMatch> best_k(std::span<const std::size_t> candidates,
                                std::size_t k, bool use_bounds, BoundF bound,
                                ScoreF score, std::size_t& evaluations)
{
    const std::size_t n = candidates.size();
    std::vector<double> bounds(n, std::numeric_limits<double>::infinity());
    if (use_bounds)
        tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
            bounds[i] = bound(candidates[i]);
        });
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(
        order.begin(), order.end(),
        [&](std::size_t a, std::size_t b) { return bounds[a] > bounds[b]; });
    const auto better = [](const SearchMatch& a, const SearchMatch& b) {
        return a.score != b.score ? a.score > b.score : a.index < b.index;
    };
    std::vector<SearchMatch> best;  // sorted by `better`, at most k
    std::vector<SearchMatch> batch;
    for (std::size_t at = 0; at < n;)
    {
        // stop when no remaining bound can reach the k-th score
        if (best.size() == k && bounds[order[at]] < best.back().score)
            break;
        // until k are scored there is no floor: a first batch of just
        // those k (at least two, for both cores), then full batches
        const std::size_t size = best.size() < k
                                     ? std::max<std::size_t>(2, k - best.size())
                                     : kBatch;
        const std::size_t end = std::min(n, at + size);
        batch.assign(end - at, SearchMatch{});
        const double floor = use_bounds && best.size() == k
                                 ? best.back().score
                                 : -std::numeric_limits<double>::infinity();
        tbb::parallel_for(at, end, [&](std::size_t i) {
            SearchMatch& m = batch[i - at];
            m.index = candidates[order[i]];
            m.score = score(m.index, floor);
            m.coarse_score = m.score;
        });
        evaluations += end - at;
        for (const SearchMatch& m : batch)
        {
            best.insert(std::upper_bound(best.begin(), best.end(), m, better),
                        m);
            if (best.size() > k)
                best.pop_back();
        }
        at = end;
    }
    return best;
}

}  // namespace

SearchResult SearchIndex::query(const SearchEntry& query,
                                const SearchOptions& options,
                                std::size_t exclude) const
{
    options.validate();
    const Prepared q = impl_->prepare(query);
    return rank(query, q, options, exclude);
}

SearchResult SearchIndex::rank(const SearchEntry& query, const Prepared& q,
                               const SearchOptions& options,
                               std::size_t exclude) const
{
    const Impl& s = *impl_;
    std::vector<std::size_t> candidates;
    candidates.reserve(s.entries.size());
    for (std::size_t i = 0; i < s.entries.size(); ++i)
        if (i != exclude)
            candidates.push_back(i);

    const RotationSearch rot = options.rotation;
    if (options.prefilter > 0 && candidates.size() > options.prefilter &&
        uses_rotation_search(options.strategy))
    {
        // the nearest by harmonic band energies, in index order
        const std::size_t c = channel_index(Channel::Relation);
        const auto signature = [&](const Prepared& p) -> const Signature& {
            return rot == RotationSearch::Table ? p.graph_signature[c]
                                                : p.exact_signature[c];
        };
        std::vector<std::pair<double, std::size_t>> near(candidates.size());
        tbb::parallel_for(
            std::size_t{0}, candidates.size(), [&](std::size_t i) {
                near[i] = {
                    harmonic_distance(signature(q),
                                      signature(s.prepared[candidates[i]])),
                    candidates[i]};
            });
        const auto kept =
            near.begin() + static_cast<std::ptrdiff_t>(options.prefilter);
        std::nth_element(near.begin(), kept - 1, near.end());
        candidates.clear();
        for (auto it = near.begin(); it != kept; ++it)
            candidates.push_back(it->second);
        std::sort(candidates.begin(), candidates.end());
    }

    if (rot == RotationSearch::Table && options.accurate_rerank > 0 &&
        uses_rotation_search(options.strategy))
    {
        // the table ranking's best M, ranked again by the accurate search
        SearchOptions table = options;
        table.accurate_rerank = 0;
        table.top = std::max(options.top, options.accurate_rerank);
        SearchResult out = rank_among(query, q, table, std::move(candidates));
        const std::size_t m =
            std::min(options.accurate_rerank, out.matches.size());
        std::vector<std::size_t> best(m);
        for (std::size_t i = 0; i < m; ++i)
            best[i] = out.matches[i].index;
        std::sort(best.begin(), best.end());
        SearchOptions accurate = options;
        accurate.rotation = RotationSearch::Accurate;
        accurate.accurate_rerank = 0;
        accurate.prefilter = 0;
        accurate.top = m;
        const SearchResult again =
            rank_among(query, q, accurate, std::move(best));
        std::copy(again.matches.begin(), again.matches.end(),
                  out.matches.begin());
        out.matches.resize(std::min(options.top, out.matches.size()));
        out.exact_evaluations += again.exact_evaluations;
        return out;
    }
    return rank_among(query, q, options, std::move(candidates));
}

SearchResult SearchIndex::rank_among(const SearchEntry& query,
                                     const Prepared& q,
                                     const SearchOptions& options,
                                     std::vector<std::size_t> candidates) const
{
    const Impl& s = *impl_;
    const RotationSearch rot = options.rotation;
    SearchResult out;
    out.candidates = candidates.size();
    const Mirroring mir = options.mirroring;
    // the query's descriptors, built before the parallel scoring reads them
    LazyDescriptors qd = s.descriptors(query);
    if (uses_rotation_search(options.strategy))
        for (const Channel c : kChannels)
            (void)qd.get(c, rot == RotationSearch::Table ? Spread::Graph
                                                         : Spread::Exact);
    // The query's overlap bounds, when there are enough candidates to
    // repay building them (about 30 ms each): the relation channel's for
    // every strategy with a rotation search but Combined, and for those
    // that score all four channels the salience channels' too (one value
    // level: a part's value rounds up to 1). A candidate of these is ruled
    // out when the channels' overlap bounds cannot give the mean what it
    // needs, and each channel's search gets the floor the tighter bounds
    // leave. Choice, measured on synthetic databases (docs/retrieval.md,
    // "Speed and scale"): Combined, whose floors are too low for the
    // relation channel's bound alone to pay, gains from the four at 3 000
    // candidates (1.03 s a query against 1.38 s; 2.1 s against 4.2 s at
    // 10 000) and loses a little at 1 000; the fusions with the global
    // descriptors, whose global term already bounds them well, gain from
    // about 50 000 (0.24 s against 0.32 s) and at 100 000 (0.67 s against
    // 1.10 s).
    struct OverlapLease
    {
        const Impl* impl = nullptr;
        std::unique_ptr<TableOverlapBound> bound{};
        OverlapLease() = default;
        OverlapLease(const OverlapLease&) = delete;
        OverlapLease& operator=(const OverlapLease&) = delete;
        ~OverlapLease()
        {
            if (impl != nullptr)
                impl->give_back(std::move(bound));
        }
    };
    std::array<OverlapLease, kChannelCount> overlaps{};
    const bool is_bounded = rot == RotationSearch::Table &&
                            options.use_bounds &&
                            uses_rotation_search(options.strategy);
    const std::size_t n = candidates.size();
    const bool with_salience = is_bounded &&
                               uses_all_channels(options.strategy) &&
                               n >= (options.strategy == Strategy::Combined
                                         ? options.overlap_bound_candidates
                                         : options.salience_overlap_candidates);
    const bool with_relation =
        is_bounded &&
        (with_salience || (options.strategy != Strategy::Combined &&
                           n >= options.overlap_bound_candidates));
    for (const Channel c : kChannels)
    {
        if (!(c == Channel::Relation ? with_relation : with_salience))
            continue;
        OverlapLease& lease = overlaps[channel_index(c)];
        lease.impl = &s;
        lease.bound = s.take_overlap(qd.get(c, Spread::Graph), mir, 1);
    }
    const auto overlap_of = [&](Channel ch) -> const TableOverlapBound* {
        return overlaps[channel_index(ch)].bound.get();
    };
    std::atomic<std::size_t> ruled_out{0};
    const auto channel_score = [&](Channel ch) {
        return [&, ch](std::size_t i, double floor) {
            const double v = s.normalized_similarity(
                qd, i, ch, rot, mir, options.accurate, floor, overlap_of(ch));
            if (v == kRuledOut)
                ruled_out.fetch_add(1, std::memory_order_relaxed);
            return v;
        };
    };
    const auto channel_bound = [&](Channel ch) {
        return [&, ch](std::size_t i) {
            return Impl::normalized_bound(q, s.prepared[i], ch, rot);
        };
    };
    // a distribution's score, or a clear error where one side lacks it
    const auto distribution_of = [&](std::vector<double> SearchEntry::*pdf,
                                     const char* what) {
        return [&, pdf, what](std::size_t i) {
            const std::vector<double>& a = query.*pdf;
            const std::vector<double>& b = s.entries[i].*pdf;
            if (a.empty() || b.empty())
                throw InputError("model '" + s.entries[i].path +
                                 "' or the query has no " + what);
            return pdf_similarity(a, b);
        };
    };
    const auto d2_of = distribution_of(&SearchEntry::d2, "D2 histogram");
    const auto mu_of = distribution_of(
        &SearchEntry::mu,
        "mu distribution (a database indexed before it existed: run salient "
        "index again)");
    const auto ratio_of = distribution_of(
        &SearchEntry::ratio,
        "ratio distribution (a database indexed before it existed: run "
        "salient index again)");
    const auto spectrum_of = [&](std::size_t i) {
        const std::vector<double>& a = q.log_spectrum;
        const std::vector<double>& b = s.prepared[i].log_spectrum;
        if (a.empty() || b.empty())
            throw InputError(
                "model '" + s.entries[i].path +
                "' or the query has no Laplace–Beltrami spectrum (a database "
                "indexed before it existed: run salient index again)");
        return log_spectrum_similarity(a, b);
    };
    const FusionWeights fused = fusion_weights(options);
    // the fused global descriptors' part of the score (terms of weight 0
    // are not read, so d2-mu needs no ratio distribution)
    const auto distributions = [&](std::size_t i) {
        double g = fused.d2 * d2_of(i) + fused.mu * mu_of(i);
        if (fused.ratio > 0.0)
            g += fused.ratio * ratio_of(i);
        if (fused.spectrum > 0.0)
            g += fused.spectrum * spectrum_of(i);
        return g;
    };
    // The mean of the four channels; with a floor, each channel's search
    // gets the floor that the mean still needs of it given the exact
    // scores before it and the bounds of the ones after (minus a margin of
    // 1e-9 against rounding), and a channel below its floor puts the mean
    // below `floor`.
    const auto combined = [&](std::size_t i, double floor) {
        const auto count = static_cast<double>(kChannelCount);
        const bool has_floor = std::isfinite(floor) && floor > 0.0;
        std::array<double, kChannelCount> bounds{};
        std::array<std::size_t, kChannelCount> order{};
        std::iota(order.begin(), order.end(), std::size_t{0});
        double rest = 0.0;
        if (has_floor)
        {
            for (std::size_t c = 0; c < kChannelCount; ++c)
            {
                bounds[c] =
                    Impl::normalized_bound(q, s.prepared[i], kChannels[c], rot);
                rest += bounds[c];
            }
            // With the query's overlap bound of the relation channel, a
            // candidate whose relation score cannot give the mean what it
            // needs of it, given the other channels' bounds, is ruled out
            // without a search (a walk of the bound's block maxima, which
            // stops at the first table that reaches).
            const std::size_t rc = channel_index(Channel::Relation);
            const auto mass_of = [&](std::size_t c) {
                return std::max(qd.get(kChannels[c], Spread::Graph).mass,
                                s.prepared[i].graph_signature[c].mass);
            };
            const TableOverlapBound* overlap = overlap_of(Channel::Relation);
            if (overlap != nullptr)
            {
                const double m = mass_of(rc);
                const double need = count * floor - (rest - bounds[rc]) - 1e-9;
                if (m > 0.0 && need > 0.0 &&
                    !overlap->may_reach(s.prepared[i].part_facets,
                                        s.prepared[i].part_values[rc],
                                        need * m * (1.0 - kFloorMargin)))
                {
                    ruled_out.fetch_add(1, std::memory_order_relaxed);
                    return -1.0;
                }
            }
            // Then each channel's overlap bound (the best over every table)
            // where it is below the rank bound, the loosest rank bound
            // first, until the mean is ruled out or every channel is
            // bounded.
            std::array<std::size_t, kChannelCount> loosest = order;
            std::stable_sort(loosest.begin(), loosest.end(),
                             [&](std::size_t x, std::size_t y) {
                                 return bounds[x] > bounds[y];
                             });
            for (const std::size_t c : loosest)
            {
                const TableOverlapBound* o = overlap_of(kChannels[c]);
                const double m = mass_of(c);
                if (o == nullptr || !(m > 0.0))
                    continue;
                // The search for the maximum stops once it reaches the
                // cap, which it then is no bound below.
                const double cap = bounds[c] * m;
                const double raw =
                    o->upper_bound(s.prepared[i].part_facets,
                                   s.prepared[i].part_values[c], cap);
                if (raw < cap)
                    bounds[c] =
                        std::min(bounds[c], raw / m * (1.0 + kFloorMargin));
                rest = 0.0;
                for (const double x : bounds)
                    rest += x;
                if (rest < count * floor - 1e-9)
                {
                    ruled_out.fetch_add(1, std::memory_order_relaxed);
                    return -1.0;
                }
            }
            // Choice: the loosest bound first. Each exact score replaces a
            // bound, and the largest bounds tend to overstate their score
            // the most, so the later channels get the highest floors
            // (measured: docs/retrieval.md, "Speed and scale").
            std::stable_sort(order.begin(), order.end(),
                             [&](std::size_t x, std::size_t y) {
                                 return bounds[x] > bounds[y];
                             });
        }
        std::array<double, kChannelCount> values{};
        double sum = 0.0;
        for (const std::size_t c : order)
        {
            double channel_floor = -std::numeric_limits<double>::infinity();
            if (has_floor)
            {
                rest -= bounds[c];
                channel_floor = count * floor - sum - rest - 1e-9;
            }
            values[c] = s.normalized_similarity(qd, i, kChannels[c], rot, mir,
                                                options.accurate, channel_floor,
                                                overlap_of(kChannels[c]));
            if (values[c] < channel_floor)
                return -1.0;
            sum += values[c];
        }
        // summed in channel order, so the mean does not depend on the
        // order of evaluation (bit for bit the score without bounds)
        double mean = 0.0;
        for (const double v : values)
            mean += v;
        return mean / count;
    };
    const auto combined_bound = [&](std::size_t i) {
        double sum = 0.0;
        for (const Channel c : kChannels)
            sum += Impl::normalized_bound(q, s.prepared[i], c, rot);
        return sum / static_cast<double>(kChannelCount);
    };
    const double w = options.d2_weight;
    const std::size_t top = std::min(options.top, candidates.size());

    switch (options.strategy)
    {
        case Strategy::Relation:
            out.matches =
                best_k(candidates, top, options.use_bounds,
                       channel_bound(Channel::Relation),
                       channel_score(Channel::Relation), out.exact_evaluations);
            break;
        case Strategy::Protrusion:
        case Strategy::BoundaryStrength:
        case Strategy::RelativeSize:
        {
            // §3.3: coarse relation search, then the best m re-ranked by
            // the salience channel; the rest keep their coarse order.
            const Channel fine =
                options.strategy == Strategy::Protrusion
                    ? Channel::Protrusion
                    : (options.strategy == Strategy::BoundaryStrength
                           ? Channel::BoundaryStrength
                           : Channel::RelativeSize);
            const std::size_t coarse_k = std::min(
                std::max(options.top, options.refine), candidates.size());
            std::vector<SearchMatch> coarse =
                best_k(candidates, coarse_k, options.use_bounds,
                       channel_bound(Channel::Relation),
                       channel_score(Channel::Relation), out.exact_evaluations);
            const std::size_t m = std::min(options.refine, coarse.size());
            const auto fine_score = channel_score(fine);
            tbb::parallel_for(std::size_t{0}, m, [&](std::size_t i) {
                coarse[i].coarse_score = coarse[i].score;
                coarse[i].score = fine_score(
                    coarse[i].index, -std::numeric_limits<double>::infinity());
                coarse[i].is_refined = true;
            });
            out.exact_evaluations += m;
            std::stable_sort(coarse.begin(),
                             coarse.begin() + static_cast<std::ptrdiff_t>(m),
                             [](const SearchMatch& a, const SearchMatch& b) {
                                 return a.score > b.score;
                             });
            coarse.resize(top);
            out.matches = std::move(coarse);
            break;
        }
        case Strategy::Combined:
            out.matches =
                best_k(candidates, top, options.use_bounds, combined_bound,
                       combined, out.exact_evaluations);
            break;
        case Strategy::D2:
        case Strategy::Mu:
        case Strategy::Ratio:
        case Strategy::Spectrum:
        case Strategy::D2Mu:
        case Strategy::D2MuRatio:
        case Strategy::D2MuRatioSpectrum:
        {
            // the distributions alone: scored directly, no bounds
            const auto global = [&](std::size_t i) {
                if (options.strategy == Strategy::D2)
                    return d2_of(i);
                if (options.strategy == Strategy::Mu)
                    return mu_of(i);
                if (options.strategy == Strategy::Ratio)
                    return ratio_of(i);
                if (options.strategy == Strategy::Spectrum)
                    return spectrum_of(i);
                return distributions(i);
            };
            std::size_t ignored = 0;
            out.matches = best_k(
                candidates, top, false, global,
                [&](std::size_t i, double) { return global(i); }, ignored);
            break;
        }
        case Strategy::CombinedD2:
        case Strategy::CombinedD2Mu:
        case Strategy::CombinedD2MuRatio:
        case Strategy::CombinedD2MuRatioSpectrum:
        {
            // score = wc Combined + g, g the weighted distributions
            const bool is_fused = options.strategy != Strategy::CombinedD2;
            const double wc = is_fused ? fused.combined : 1.0 - w;
            const auto global = [&](std::size_t i) {
                return is_fused ? distributions(i) : w * d2_of(i);
            };
            out.matches = best_k(
                candidates, top, options.use_bounds,
                [&](std::size_t i) {
                    return wc * combined_bound(i) + global(i);
                },
                [&](std::size_t i, double floor) {
                    const double g = global(i);
                    // the combined term needs at least (floor - g) / wc,
                    // less a margin against rounding
                    double need = -std::numeric_limits<double>::infinity();
                    if (std::isfinite(floor) && wc > 0.0)
                        need = (floor - g) / wc - 1e-9;
                    const double c = combined(i, need);
                    if (c < need)
                        return -1.0;
                    return wc * c + g;
                },
                out.exact_evaluations);
            break;
        }
    }
    for (SearchMatch& m : out.matches)
        m.id = s.entries[m.index].id;
    out.overlap_rejections = ruled_out.load();
    return out;
}

SearchResult SearchIndex::query_entry(std::size_t index,
                                      const SearchOptions& options) const
{
    options.validate();
    return rank(impl_->entries.at(index), impl_->prepared.at(index), options,
                index);
}

}  // namespace salient::retrieval
