// SPDX-License-Identifier: GPL-3.0-or-later
// Shape similarity on the normalised sphere (§3.2.4, eqs. 3.2-3.4):
// Dist(A, B, R, k) = sum over facets of min(Phi_A, R Phi_B) and
// Similarity(A, B, k) = max over rotations R. Two searches: the seed's
// correspondence tables after Hebert et al. (eq. 3.4: 3 rotations per
// facet correspondence, tables precomputed once per tessellation), and an
// accurate search whose rotations are not quantised (hypotheses from
// aligning part positions, refined continuously, R Phi_B re-spread
// exactly). Both may include mirror images. Also rotation-invariant
// signatures with admissible upper bounds of Similarity, for pre-filtering
// a large database without losing the exact top k.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "salient/retrieval/descriptors.h"
#include "salient/retrieval/icosphere.h"

namespace salient::retrieval {

/// Whether a search also tries mirror images of B (improper rotations).
enum class Mirroring : std::uint8_t
{
    Exclude,  ///< rotations only (the seed's eq. 3.3)
    Include,  ///< rotations and rotations composed with a reflection
};

/// The outcome of a rotation search, eq. (3.3).
struct SimilarityResult
{
    /// Similarity(A, B, k) = max_R Dist(A, B, R, k), in the units of Phi
    /// (a sum over facets); 0 <= score <= min(mass_a, mass of R Phi_B).
    double score = 0.0;
    /// The best transform R, applied to B (to its part positions in the
    /// accurate search; on facets, (R Phi_B)(f) = Phi_B(facet of R^T c_f)).
    /// Orthogonal; determinant -1 when is_mirrored.
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    /// True if the best transform includes the reflection.
    bool is_mirrored = false;
    /// sum Phi_A and sum Phi_B (unrotated).
    double mass_a = 0.0;
    double mass_b = 0.0;
    /// sum of R Phi_B at the returned transform: mass_b for the tables
    /// (permutations); for the accurate search the mass of B re-spread
    /// after the transform, which differs from mass_b by the facet sampling
    /// (up to a few per cent at n = 8).
    double mass_b_rotated = 0.0;
    /// Number of Dist evaluations (eq. 3.2 or 3.4) the search made; for
    /// the table search, the rotations it ruled on (every table, and its
    /// mirror image if asked), whether summed in full or dropped early.
    std::size_t evaluations = 0;
    /// Of `evaluations`, the table rotations dropped before their sum was
    /// complete because a bound showed they could not beat the best (or
    /// reach TableSearchOptions::score_floor).
    std::size_t pruned_evaluations = 0;
    /// True if a table search with a TableSearchOptions::score_floor found
    /// no rotation reaching it; `score` (0) and `rotation` (identity) then
    /// say nothing, except that Similarity < score_floor.
    bool is_below_floor = false;

    /// score / max(mass_a, mass_b_rotated), in [0, 1]: 1 when R Phi_B
    /// equals Phi_A (two copies of one shape in the accurate search), lower
    /// when either shape has parts the other lacks (a Tanimoto-like
    /// normalisation of the intersection). 0 when both masses are 0.
    [[nodiscard]] double normalized() const;
};

// ---------------------------------------------------------------------------
// The seed's search: correspondence tables (Hebert et al., eq. 3.4)
// ---------------------------------------------------------------------------

/// Largest table set accepted, bytes of one layout (the tables take 2 spins
/// #facets^2 bytes: n <= 21 with the seed's three spins).
inline constexpr std::size_t kMaxTableBytes = std::size_t{1} << 29;
/// The seed's number of rotations per facet correspondence: one per
/// neighbour of the facet (Fig. 3.9a).
inline constexpr int kSeedTableSpins = 3;

/// The correspondence tables {(P_i, P_ij)} of eq. (3.4) for one icosphere.
///
/// Following Hebert et al. (as §3.2.4 describes), a rotation is fixed by an
/// initial correspondence between a facet f_i of Phi(A) and a facet f_j of
/// Phi(B) together with one of the three neighbours of f_j, and every
/// rotation worth trying maps a fixed reference facet i0 (facet 0) of A to
/// some facet j of B: 3 #facets rotations. On a perfectly regular
/// tessellation the table of each one would follow from a traversal of the
/// facets; the geodesic icosahedron is not regular (its facets differ in
/// shape and 12 vertices have five neighbours), so each table is built
/// geometrically instead:
///  1. R_(j,o) is the rotation taking the centre c_j onto c_i0 and the
///     tangent direction from c_j towards its neighbour o onto the tangent
///     direction from c_i0 towards its neighbour 0 (counter-clockwise
///     neighbour order on both, so the traversal sense is kept);
///  2. every facet t of A takes the facet of B that contains R^T c_t
///     (Icosphere::locate());
///  3. where two facets t claim the same facet of B, the one nearer to it
///     keeps it and each other one is given a facet by the shortest chain
///     of moves to nearby facets (t takes a facet sharing a vertex with
///     where it landed, whose owner moves on likewise, until a chain ends
///     on an unclaimed facet: an augmenting path), so that every table is
///     a permutation and every facet still lands next to where the
///     rotation puts it (within 0.25 rad at n = 8, 2.6 facet
///     circumradii; about 20 % of the entries move). Phi_B and R Phi_B then
///     hold the same values, which makes the sorted-values bound of
///     similarity_upper_bound() admissible and the mass of B the same under
///     every table.
/// Table 0 (j = i0, o = 0) is the identity. Entries are 16-bit facet
/// indices, kept rotation-major for table() and facet-major, with their
/// inverses, for column(), inverse_column() and the staged search, so the
/// tables take 18 #facets^2 bytes (29.5 MB at n = 8); they are built once per
/// tessellation, in parallel, with about 2 s of CPU at n = 8
/// (bench/descriptor_bench.cpp).
///
/// Beyond the seed, `spins` other than 3 replaces the three neighbour
/// directions of step 1 by `spins` directions evenly turned from the first
/// one, a finer spin sampling at proportional cost (docs/retrieval.md
/// measures the gain).
class CorrespondenceTables
{
public:
    /// Builds the spins #facets tables of `sphere` (in parallel).
    /// \param spins [in] rotations per facet correspondence, [1, 64];
    ///              kSeedTableSpins uses the neighbour directions
    /// \throw InvalidOptions if `spins` is out of range, the tables would
    ///        exceed kMaxTableBytes or the sphere has more than 65 536
    ///        facets.
    explicit CorrespondenceTables(const Icosphere& sphere,
                                  int spins = kSeedTableSpins);

    /// Frequency of the icosphere the tables belong to.
    [[nodiscard]] int frequency() const { return frequency_; }
    /// Rotations per facet correspondence.
    [[nodiscard]] int spins() const { return spins_; }
    /// Number of facets.
    [[nodiscard]] std::size_t facet_count() const { return facet_count_; }
    /// Number of rotations (tables), spins() #facets; table spins() j + o
    /// belongs to facet j and spin o.
    [[nodiscard]] std::size_t rotation_count() const
    {
        return rotations_.size();
    }
    /// The reference facet i0 of A.
    [[nodiscard]] std::uint32_t reference_facet() const { return 0; }
    /// Table `r`: entry t is the facet of B whose value lands on facet t of
    /// A under rotation(r), i.e. (R Phi_B)(t) = Phi_B(table(r)[t]); a
    /// permutation of the facets. \pre r < rotation_count()
    [[nodiscard]] std::span<const std::uint16_t> table(std::size_t r) const
    {
        return std::span<const std::uint16_t>(tables_).subspan(r * facet_count_,
                                                               facet_count_);
    }
    /// The same entries facet-major: entry r of column `t` is table(r)[t]
    /// (the staged search of table_similarity() reads these in order).
    /// \pre t < facet_count()
    [[nodiscard]] std::span<const std::uint16_t> column(std::size_t t) const
    {
        return std::span<const std::uint16_t>(columns_).subspan(
            t * rotations_.size(), rotations_.size());
    }
    /// The inverse tables facet-major: entry r of inverse column `s` is the
    /// facet t of A with table(r)[t] = s. \pre s < facet_count()
    [[nodiscard]] std::span<const std::uint16_t> inverse_column(
        std::size_t s) const
    {
        return std::span<const std::uint16_t>(inverse_columns_)
            .subspan(s * rotations_.size(), rotations_.size());
    }
    /// The rotation of table `r` (maps B onto A). \pre r < rotation_count()
    [[nodiscard]] const Eigen::Matrix3d& rotation(std::size_t r) const
    {
        return rotations_[r];
    }
    /// The facet permutation of the reflection z -> -z (a symmetry of the
    /// tessellation): (M Phi_B)(t) = Phi_B(mirror()[t]).
    [[nodiscard]] std::span<const std::uint16_t> mirror() const
    {
        return mirror_;
    }
    /// The reflection used for mirror images, diag(1, 1, -1).
    [[nodiscard]] static Eigen::Matrix3d mirror_matrix();

    /// Largest great-circle distance, over all tables and facets t, between
    /// R^T c_t and the centre of the facet assigned to t, radians (how far
    /// the permutation strays from the rotation).
    [[nodiscard]] double max_assignment_error_rad() const
    {
        return max_error_rad_;
    }
    /// Fraction of table entries that are not the facet containing R^T c_t
    /// (moved by step 3 above).
    [[nodiscard]] double reassigned_fraction() const
    {
        return reassigned_fraction_;
    }

    /// Bytes held by the tables.
    [[nodiscard]] std::size_t memory_bytes() const;

private:
    int frequency_ = 0;
    int spins_ = kSeedTableSpins;
    std::size_t facet_count_ = 0;
    std::vector<std::uint16_t> tables_;           // rotation-major
    std::vector<std::uint16_t> columns_;          // facet-major
    std::vector<std::uint16_t> inverse_columns_;  // of the inverses
    std::vector<Eigen::Matrix3d> rotations_;
    std::vector<std::uint16_t> mirror_;
    double max_error_rad_ = 0.0;
    double reassigned_fraction_ = 0.0;
};

/// Options of table_similarity().
struct TableSearchOptions
{
    /// Also try every table composed with the reflection.
    Mirroring mirroring = Mirroring::Exclude;
    /// Only scores >= this matter to the caller (eq. 3.4 units, a sum over
    /// facets; finite): rotations that provably stay below it are dropped
    /// early, and if every one does, the result says is_below_floor. At the
    /// default 0 the search is complete. A top-k search passes its k-th
    /// score here.
    double score_floor = 0.0;
    /// \throw InvalidOptions if an enum is out of range or score_floor is
    ///        not finite.
    void validate() const;
};

/// Similarity(A, B, k) by the seed's search: eq. (3.4) for each of the
/// rotation_count() tables (and their mirror images if asked), the best one
/// returned (the first in table order on a tie).
///
/// The search is staged but exact: the facets of the lighter shape (the
/// one with the least slack, Dist <= min(mass_a, mass_b)) where its Phi > 0
/// are taken in decreasing order of Phi (for B, through the inverse
/// tables); every rotation still in the running adds the next of them to
/// its partial sum, up to 8, 16, 24, 36, ... facets; after each stage the
/// four best partial sums are evaluated in full (raising the threshold
/// early), and a rotation is dropped once its partial sum (kept in single
/// precision, so the loop over the rotations vectorises, and enlarged by
/// the float rounding bound of its terms) plus the mass it has not yet
/// seen (min(a, b) <= a), times 1 + 1e-9 against rounding, is below the
/// best score found or options.score_floor. The survivors that
/// may still reach the best are summed again over A's facets in facet
/// order, so score, rotation and tie rule are those of evaluating every
/// table in full, bit for bit (tests/retrieval/similarity_test.cpp compares
/// the two). About 0.4 ms of CPU at n = 8 for two random shapes of six
/// parts (1.0 ms for every table in full; bench/descriptor_bench.cpp
/// --table-speed), the gain being largest for few parts and when the floor
/// is high.
/// \param tables [in] CorrespondenceTables of the descriptors' icosphere
/// \param a, b   [in] descriptors with Spread::Graph, the same
///               SpreadOptions and channel
/// \throw InputError if the descriptors do not fit the tables or each
///        other (the message names the mismatch).
/// \throw InvalidOptions if `options` is invalid.
[[nodiscard]] SimilarityResult table_similarity(
    const CorrespondenceTables& tables, const Descriptor& a,
    const Descriptor& b, const TableSearchOptions& options = {});

/// Dist(A, B, R, k) of eq. (3.4) for the rotation of table `r`, optionally
/// composed with the reflection.
/// \throw InputError as table_similarity(), or if r >= rotation_count().
[[nodiscard]] double table_dist(const CorrespondenceTables& tables,
                                const Descriptor& a, const Descriptor& b,
                                std::size_t r, bool is_mirrored = false);

// ---------------------------------------------------------------------------
// The accurate search
// ---------------------------------------------------------------------------

/// Default number of spins tried for each single-part alignment.
inline constexpr int kDefaultSpinSamples = 12;
/// Default number of hypotheses evaluated exactly after the quick ranking.
/// With kDefaultRefineCount and kDefaultRefineEvaluations: 0.9986 (8
/// parts) to 0.9998 (2 to 6 parts) of the exhaustive search's score on
/// average for random shapes, at worst 0.955, at an eighth to a sixteenth
/// of its cost (docs/retrieval.md, bench/descriptor_bench.cpp --search).
inline constexpr std::size_t kDefaultExactHypotheses = 64;
/// Default number of hypotheses refined.
inline constexpr std::size_t kDefaultRefineCount = 2;
/// Default Nelder-Mead budget per refinement, evaluations of eq. (3.2).
inline constexpr int kDefaultRefineEvaluations = 40;
/// Default parts (the heaviest) of each shape that seed hypotheses.
inline constexpr std::size_t kDefaultAnchorParts = 10;

/// Options of accurate_similarity().
struct AccurateSearchOptions
{
    /// Also search mirror images of B.
    Mirroring mirroring = Mirroring::Exclude;
    /// Spins per single-part alignment (b_u onto a_p, the spin about a_p
    /// sampled uniformly), [0, 360]; 0 leaves out single-part hypotheses.
    int spin_samples = kDefaultSpinSamples;
    /// Pair hypotheses (b_u onto a_p and the great circle b_u b_v onto
    /// a_p a_q) are kept when the two arcs differ by at most this, radians,
    /// [0, pi]; negative means the spread radius.
    double pair_angle_tolerance_rad = -1.0;
    /// Only the heaviest parts of each shape (by V^k, ties by index) seed
    /// hypotheses, [1, 1000]; every part counts in Dist.
    std::size_t anchor_parts = kDefaultAnchorParts;
    /// Hypotheses evaluated exactly (eq. 3.2), the best by a quick
    /// part-to-part score; 0 evaluates every hypothesis exactly.
    std::size_t exact_hypotheses = kDefaultExactHypotheses;
    /// Best distinct hypotheses refined, [0, 64].
    std::size_t refine_count = kDefaultRefineCount;
    /// Nelder-Mead evaluations per refinement, [0, 100000].
    int refine_evaluations = kDefaultRefineEvaluations;
    /// Initial simplex size of the refinement, radians of rotation,
    /// (0, 1].
    double refine_step_rad = 0.08;

    /// \throw InvalidOptions naming the field and its value.
    void validate() const;
};

/// Reusable state of accurate searches (spread buffer, hypothesis lists).
/// One per thread; the search allocates nothing once it has grown to the
/// largest shapes seen. The members are scratch space of the search, with
/// no meaning between calls.
struct SimilarityWorkspace
{
    SpreadBuffer buffer{};
    std::vector<Eigen::Matrix3d> rotations{};  ///< hypotheses
    std::vector<std::uint8_t> mirrored{};      ///< per hypothesis
    std::vector<double> scores{};              ///< per hypothesis
    std::vector<std::uint32_t> order{};        ///< hypothesis ranking
    std::vector<Eigen::Vector3d> positions{};  ///< B's anchors, mirrored
};

/// Similarity(A, B, k) by the accurate search.
///
/// Steps: (1) hypotheses R: the identity; for every two parts (p, q) of A
/// and (u, v) of B whose arcs agree within the tolerance, the rotation
/// taking b_u onto a_p and the great circle b_u b_v onto a_p a_q; for every
/// part p of A and u of B, b_u onto a_p at spin_samples spins (the same
/// with B mirrored if asked); (2) a quick score ranks them (sum over B's
/// parts of the best overlap kernel with an A part); (3) the best
/// exact_hypotheses are scored by eq. (3.2) with R Phi_B spread exactly
/// from the rotated part positions; (4) the best refine_count (at least
/// refine_step_rad apart) are refined by Nelder-Mead on the rotation vector
/// w of R = exp([w]x) R0. The score is continuous in R (exact spread), so
/// refinement does not chase facet boundaries. About 1 ms of CPU for two
/// shapes of six parts at n = 8, 4 ms for ten (bench/descriptor_bench.cpp).
///
/// Similarity(A, R A) = Similarity(A, A) = mass_a for every rotation R (the
/// pair hypotheses recover R^T exactly), up to rounding.
///
/// \param builder [in] the DescriptorBuilder both descriptors came from
/// \param a, b    [in] descriptors with Spread::Exact, the builder's
///                SpreadOptions and one channel
/// \throw InputError if the descriptors do not fit the builder or each
///        other.
/// \throw InvalidOptions if `options` is invalid.
[[nodiscard]] SimilarityResult accurate_similarity(
    const DescriptorBuilder& builder, const Descriptor& a, const Descriptor& b,
    const AccurateSearchOptions& options = {});
/// The same with a reusable workspace.
[[nodiscard]] SimilarityResult accurate_similarity(
    const DescriptorBuilder& builder, const Descriptor& a, const Descriptor& b,
    const AccurateSearchOptions& options, SimilarityWorkspace& workspace);

/// Dist(A, B, R, k) of eq. (3.2) with R Phi_B spread exactly from B's
/// rotated part positions: sum_f min(Phi_A(f), Phi_(R B)(f)).
/// \param transform [in] orthogonal (a rotation, or a rotation times the
///                  reflection)
/// \throw InputError as accurate_similarity(), or if `transform` is not
///        orthogonal within 1e-6.
[[nodiscard]] double exact_dist(const DescriptorBuilder& builder,
                                const Descriptor& a, const Descriptor& b,
                                const Eigen::Matrix3d& transform);

// ---------------------------------------------------------------------------
// Rotation-invariant signatures and upper bounds
// ---------------------------------------------------------------------------

/// Value levels of a RankProfile: thresholds l / kProfileLevels.
inline constexpr std::size_t kProfileLevels = 32;
/// Spherical-harmonic bands of a Signature (degrees 0 .. 7).
inline constexpr std::size_t kHarmonicBands = 8;

/// A quantised profile of a function Phi on the (weighted) facets:
/// level_mass[l] = sum of the weights w_f of the facets with Phi(f) >
/// l / kProfileLevels (with unit weights, the number of such facets), and
/// top >= max Phi. It bounds the measure of every super-level set
/// {Phi > x} by level_mass[l] for x >= l / kProfileLevels, and by 0 for
/// x >= top. Stored as floats rounded up, so the bounds stay admissible.
struct RankProfile
{
    std::array<float, kProfileLevels> level_mass{};
    float top = 0.0F;
};

/// The RankProfile of `values` with facet weights `weights` (one each).
/// \pre weights.size() == values.size()
[[nodiscard]] RankProfile rank_profile(std::span<const float> values,
                                       std::span<const double> weights);

/// An upper bound of sum_f w_f min(a_f, b_f) for any two functions whose
/// profiles are `a` and `b` (on the same weighted facets): by the layer-cake
/// formula, sum_f w_f min(a_f, b_f) = int_0^inf mu({a > x} and {b > x}) dx
/// <= int_0^inf min(mu{a > x}, mu{b > x}) dx, and each level's measures
/// are bounded by the profiles. With unit weights this is the
/// rearrangement bound: sum_f min(a_f, b_pi(f)) is largest for the
/// permutation pi that sorts both alike (min is supermodular), so it bounds
/// eq. (3.4) for every table. O(kProfileLevels).
[[nodiscard]] double rank_upper_bound(const RankProfile& a,
                                      const RankProfile& b);

/// What a shape's descriptor tells about every rotation of it.
struct Signature
{
    SpreadOptions spread{};
    Spread mode = Spread::Exact;
    Channel channel = Channel::Relation;
    /// sum_f w_f Phi(f) (unrotated; Descriptor::mass).
    double mass = 0.0;
    /// >= sum_f w_f (R Phi)(f) for every rotation R, mirrors included: the
    /// mass itself for Spread::Graph (tables are permutations, unit
    /// weights); for Spread::Exact, min(W max V, sum_i V_i M1), W the total
    /// facet weight and M1 the largest weighted mass one part of V = 1 can
    /// have anywhere (SignatureBuilder::part_mass_bound()).
    double mass_envelope = 0.0;
    /// <= sum_f w_f (R Phi)(f) for every rotation R: the mass itself for
    /// Spread::Graph; for Spread::Exact, M0 max_i V_i (Overlap::Max) or M0
    /// sum_i V_i (Overlap::Sum), M0 the smallest weighted mass one part of
    /// V = 1 can have anywhere. Bounds SimilarityResult::mass_b_rotated from
    /// below, for normalized_upper_bound().
    double mass_floor = 0.0;
    /// The RankProfile of Phi.
    RankProfile profile{};
    /// A RankProfile that bounds R Phi for every rotation R: the profile
    /// itself for Spread::Graph; for Spread::Exact with Overlap::Max, level
    /// l holds at most sum_i N(r (1 - x_l / V_i)) (a union bound over parts:
    /// R Phi > x needs some part i within r (1 - x / V_i), and N(rho) bounds
    /// the facet weight any cap of radius rho holds); with Overlap::Sum only
    /// the support is bounded (sum_i N(r) at every level, top sum_i V_i).
    RankProfile envelope{};
    /// Spherical-harmonic band energies of Phi (quadrature on the facets),
    /// rotation invariant up to the sampling; for approximate nearest
    /// neighbours, not for bounds.
    std::array<double, kHarmonicBands> harmonics{};
};

/// Computes signatures on one DescriptorBuilder's tessellation (holds the
/// cap-count table, the per-part mass bound and the harmonic basis).
class SignatureBuilder
{
public:
    /// Tabulates N(rho) at 256 radii, M1 and the harmonic basis: one pass
    /// over every facet's exact-spread candidates.
    explicit SignatureBuilder(const DescriptorBuilder& builder);

    /// The signature of `descriptor`.
    /// \throw InputError if the descriptor does not fit the builder.
    [[nodiscard]] Signature compute(const Descriptor& descriptor) const;

    /// N(rho): an upper bound of the total weight of the facets whose
    /// centres lie strictly within great-circle distance `rho` of any
    /// direction: max over facets f of the weight of {t : d(c_f, c_t) <
    /// rho' + circumradius(f)}, rho' the next tabulated radius >= rho (a
    /// direction in f's cone is within circumradius(f) of c_f). Exact-spread
    /// weights (SpreadOptions::weights). \pre 0 <= rho <= radius
    [[nodiscard]] double cap_weight_bound(double rho) const;
    /// M1 >= sum_f w_f (1 - d(p, c_f) / r)_+ for every direction p (the
    /// weighted mass of one exactly spread part with V = 1).
    [[nodiscard]] double part_mass_bound() const { return part_mass_bound_; }
    /// M0 <= sum_f w_f (1 - d(p, c_f) / r)_+ for every direction p: min over
    /// facets f of sum_t w_t (1 - (d(c_f, c_t) + circumradius(f)) / r)_+.
    [[nodiscard]] double part_mass_floor() const { return part_mass_floor_; }

private:
    SpreadOptions spread_;
    std::size_t facet_count_ = 0;
    std::vector<double> graph_weights_;  // 1 per facet
    std::vector<double> exact_weights_;  // SpreadOptions::weights
    double total_weight_ = 0.0;          // of exact_weights_
    std::vector<double> cap_weights_;    // N at rho = g r / (size - 1)
    double part_mass_bound_ = 0.0;
    double part_mass_floor_ = 0.0;
    // kHarmonicBands^2 rows of #facets: Y_lm(c_f) * solid_angle(f)
    std::vector<double> harmonic_basis_;
};

/// An upper bound of Similarity(A, B, k) in the search the descriptors are
/// made for (Spread::Graph: the table search; Spread::Exact: the accurate
/// search, any rotation or mirror image of B), from signatures alone:
/// min(mass_a, mass_envelope_b, rank_upper_bound(profile_a,
/// envelope_b)), times (1 + 1e-9) against the rounding of sums taken in
/// different orders. Admissible: never
/// below the exact score (similarity_test.cpp checks it on random pairs
/// and rotations). About 50 ns.
/// \throw InputError if the signatures come from different options,
///        modes or channels.
[[nodiscard]] double similarity_upper_bound(const Signature& a,
                                            const Signature& b);

/// An upper bound of SimilarityResult::normalized() for A against B:
/// similarity_upper_bound(a, b) / max(mass_a, mass_floor_b), the
/// normalisation being by the larger of A's mass and B's mass as compared.
/// \throw InputError as similarity_upper_bound().
[[nodiscard]] double normalized_upper_bound(const Signature& a,
                                            const Signature& b);

/// Euclidean distance between the harmonic band energies of two
/// signatures: a rotation-invariant lower bound of the L2 distance between
/// Phi_A and R Phi_B in the continuous limit, cheap enough for an
/// approximate nearest-neighbour index. Not admissible for Similarity.
[[nodiscard]] double harmonic_distance(const Signature& a, const Signature& b);

}  // namespace salient::retrieval
