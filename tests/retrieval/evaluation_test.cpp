// SPDX-License-Identifier: GPL-3.0-or-later
#include "salient/retrieval/evaluation.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "salient/core/error.h"
#include "support/temp_dir.h"

namespace salient::retrieval {
namespace {

TEST(EvaluateRetrieval, PerfectRankingsScoreOne)
{
    const std::vector<std::string> labels = {"a", "a", "a", "b", "b", "b"};
    std::vector<std::vector<std::uint32_t>> rankings = {
        {1, 2, 3, 4, 5}, {0, 2, 5, 4, 3}, {1, 0, 3, 4, 5},
        {4, 5, 0, 1, 2}, {3, 5, 2, 1, 0}, {4, 3, 1, 0, 2}};
    const RetrievalEvaluation e = evaluate_retrieval(rankings, labels);
    EXPECT_EQ(e.overall.queries, 6U);
    EXPECT_DOUBLE_EQ(e.overall.nearest_neighbor, 1.0);
    EXPECT_DOUBLE_EQ(e.overall.first_tier, 1.0);
    EXPECT_DOUBLE_EQ(e.overall.second_tier, 1.0);
    EXPECT_DOUBLE_EQ(e.overall.dcg, 1.0);
    for (const double p : e.overall.precision)
        EXPECT_DOUBLE_EQ(p, 1.0);
    // E over the first 32: P = 2/32, recall 1.
    const double p = 2.0 / 32.0;
    EXPECT_NEAR(e.overall.e_measure, 2 * p / (p + 1), 1e-12);
    ASSERT_EQ(e.classes.size(), 2U);
    EXPECT_EQ(e.classes[0].label, "a");
    EXPECT_EQ(e.classes[0].size, 3U);
}

TEST(EvaluateRetrieval, HandComputedQuery)
{
    // Model 0 of class a (one other member, model 1) ranks a b first.
    const std::vector<std::string> labels = {"a", "a", "b", "b", "b"};
    std::vector<std::vector<std::uint32_t>> rankings = {
        {2, 1, 3, 4}, {0, 2, 3, 4}, {3, 4, 0, 1}, {2, 4, 0, 1}, {3, 2, 1, 0}};
    const RetrievalEvaluation e = evaluate_retrieval(rankings, labels);
    const RetrievalScores& a = e.classes[0].scores;
    EXPECT_EQ(a.queries, 2U);
    // query 0: NN 0, FT 0, ST 1, DCG 1/log2(2) = 1, precision 1/2 everywhere
    // query 1: all 1
    EXPECT_DOUBLE_EQ(a.nearest_neighbor, 0.5);
    EXPECT_DOUBLE_EQ(a.first_tier, 0.5);
    EXPECT_DOUBLE_EQ(a.second_tier, 1.0);
    EXPECT_DOUBLE_EQ(a.dcg, 1.0);
    for (const double p : a.precision)
        EXPECT_DOUBLE_EQ(p, 0.75);
    const double p1 = 1.0 / 32.0;
    EXPECT_NEAR(a.e_measure, 2 * p1 / (p1 + 1), 1e-12);
    // class b is perfect: macro mean averages the two classes equally
    EXPECT_DOUBLE_EQ(e.class_mean.nearest_neighbor, 0.75);
    EXPECT_DOUBLE_EQ(e.overall.nearest_neighbor, 4.0 / 5.0);
}

TEST(EvaluateRetrieval, GroupsBreakTheQueriesDown)
{
    // The rankings of HandComputedQuery; queries 0 and 2 in group "cut",
    // 1, 3 and 4 in "genus0". Query 0 has NN 0, the others NN 1.
    const std::vector<std::string> labels = {"a", "a", "b", "b", "b"};
    const std::vector<std::vector<std::uint32_t>> rankings = {
        {2, 1, 3, 4}, {0, 2, 3, 4}, {3, 4, 0, 1}, {2, 4, 0, 1}, {3, 2, 1, 0}};
    const std::vector<std::string> groups = {"cut", "genus0", "cut", "genus0",
                                             "genus0"};
    const RetrievalEvaluation e = evaluate_retrieval(rankings, labels, groups);
    ASSERT_EQ(e.groups.size(), 2U);
    EXPECT_EQ(e.groups[0].group, "cut");
    EXPECT_EQ(e.groups[0].size, 2U);
    EXPECT_EQ(e.groups[0].scores.queries, 2U);
    EXPECT_DOUBLE_EQ(e.groups[0].scores.nearest_neighbor, 0.5);
    EXPECT_DOUBLE_EQ(e.groups[0].scores.first_tier, 0.5);
    EXPECT_EQ(e.groups[1].group, "genus0");
    EXPECT_EQ(e.groups[1].scores.queries, 3U);
    EXPECT_DOUBLE_EQ(e.groups[1].scores.nearest_neighbor, 1.0);
    // the overall scores do not depend on the groups
    EXPECT_DOUBLE_EQ(
        e.overall.nearest_neighbor,
        evaluate_retrieval(rankings, labels).overall.nearest_neighbor);
    EXPECT_TRUE(evaluate_retrieval(rankings, labels).groups.empty());
    const std::vector<std::string> short_groups = {"cut"};
    EXPECT_THROW((void)evaluate_retrieval(rankings, labels, short_groups),
                 InvalidOptions);
}

TEST(EvaluateRetrieval, InterpolatedPrecisionTakesTheBestLaterPrecision)
{
    // Class of 4: query 0's relevant models 1, 2, 3 at ranks 2, 3, 6.
    const std::vector<std::string> labels = {"a", "a", "a", "a", "", "", ""};
    std::vector<std::vector<std::uint32_t>> rankings(7);
    rankings[0] = {4, 1, 2, 5, 6, 3};
    rankings[1] = {0, 2, 3, 4, 5, 6};
    rankings[2] = {0, 1, 3, 4, 5, 6};
    rankings[3] = {0, 1, 2, 4, 5, 6};
    for (std::uint32_t q = 4; q < 7; ++q)
        for (std::uint32_t m = 0; m < 7; ++m)
            if (m != q)
                rankings[q].push_back(m);
    const RetrievalEvaluation e = evaluate_retrieval(rankings, labels);
    ASSERT_EQ(e.classes.size(), 1U);
    EXPECT_EQ(e.overall.queries, 4U) << "unlabelled models are not queries";
    // precision at hits: 1/2, 2/3, 3/6; interpolated: recall <= 2/3 -> 2/3,
    // recall > 2/3 -> 1/2. Other queries give 1.
    const double q0_low = 2.0 / 3.0;
    const double q0_high = 0.5;
    for (std::size_t l = 0; l < kRecallLevels; ++l)
    {
        const double level = static_cast<double>(l) / 10.0;
        const double q0 = level <= 2.0 / 3.0 ? q0_low : q0_high;
        EXPECT_NEAR(e.overall.precision[l], (q0 + 3.0) / 4.0, 1e-12)
            << "level " << level;
    }
    // DCG of query 0: (1/log2 2 + 1/log2 3 + 1/log2 6) / (1 + 1/log2 2 +
    // 1/log2 3)
    const double dcg0 = (1.0 + 1.0 / std::log2(3.0) + 1.0 / std::log2(6.0)) /
                        (2.0 + 1.0 / std::log2(3.0));
    EXPECT_NEAR(e.overall.dcg, (dcg0 + 3.0) / 4.0, 1e-12);
    // FT of query 0: 2 of 3 in the first 3; ST: all 3 in the first 6
    EXPECT_NEAR(e.overall.first_tier, (2.0 / 3.0 + 3.0) / 4.0, 1e-12);
    EXPECT_NEAR(e.overall.second_tier, 1.0, 1e-12);
}

TEST(EvaluateRetrieval, RejectsMalformedRankings)
{
    const std::vector<std::string> labels = {"a", "a", "b"};
    std::vector<std::vector<std::uint32_t>> rankings = {{1, 2}, {0, 2}, {0}};
    EXPECT_THROW((void)evaluate_retrieval(rankings, labels), InvalidOptions);
    rankings[2] = {0, 2};
    EXPECT_THROW((void)evaluate_retrieval(rankings, labels), InvalidOptions);
    rankings[2] = {0, 1, 1};
    EXPECT_THROW((void)evaluate_retrieval(rankings, labels), InvalidOptions);
    rankings[2] = {0, 7};
    EXPECT_THROW((void)evaluate_retrieval(rankings, labels), InvalidOptions);
    rankings.pop_back();
    EXPECT_THROW((void)evaluate_retrieval(rankings, labels), InvalidOptions);
}

TEST(RankByScore, OrdersBestFirstWithStableTiesAndNanLast)
{
    const std::vector<double> s = {0.5, NAN, 0.9, 0.5, 0.1};
    EXPECT_EQ(rank_by_score(s, true),
              (std::vector<std::uint32_t>{2, 0, 3, 4, 1}));
    EXPECT_EQ(rank_by_score(s, false, 4),
              (std::vector<std::uint32_t>{0, 3, 2, 1}));
}

TEST(PrecisionRecallSvg, DrawsOneLinePerCurveAndEscapesNames)
{
    PrecisionRecallCurve a{"D2", {}};
    PrecisionRecallCurve b{"relation <coarse> & fine", {}};
    a.precision.fill(0.5);
    b.precision.fill(1.0);
    const std::vector<PrecisionRecallCurve> curves = {a, b};
    const std::string svg = precision_recall_svg(curves, "psb-dev");
    EXPECT_EQ(svg.rfind("<svg", 0), 0U);
    std::size_t lines = 0;
    for (std::size_t at = svg.find("<polyline"); at != std::string::npos;
         at = svg.find("<polyline", at + 1))
        ++lines;
    EXPECT_EQ(lines, 2U);
    EXPECT_NE(svg.find("relation &lt;coarse&gt; &amp; fine"),
              std::string::npos);
    EXPECT_EQ(svg, precision_recall_svg(curves, "psb-dev")) << "deterministic";
    EXPECT_EQ(svg.find("stroke-dasharray"), std::string::npos);
}

TEST(PrecisionRecallSvg, CurvesPastTheTenColoursAreDashed)
{
    std::vector<PrecisionRecallCurve> curves(13);
    for (std::size_t c = 0; c < curves.size(); ++c)
    {
        curves[c].name = std::to_string(c);
        curves[c].precision.fill(0.05 * static_cast<double>(c));
    }
    const std::string svg = precision_recall_svg(curves, "many");
    std::vector<bool> dashed;
    for (std::size_t at = svg.find("<polyline"); at != std::string::npos;
         at = svg.find("<polyline", at + 1))
    {
        const std::string line = svg.substr(at, svg.find('>', at) - at);
        dashed.push_back(line.find("stroke-dasharray") != std::string::npos);
    }
    ASSERT_EQ(dashed.size(), 13U);
    for (std::size_t c = 0; c < dashed.size(); ++c)
        EXPECT_EQ(dashed[c], c >= 10) << "curve " << c;
}

}  // namespace
}  // namespace salient::retrieval

namespace salient::retrieval {
namespace {

TEST(ReadClassLabels, ReadsRowsQuotesAndCrlf)
{
    test::TempDir dir;
    test::write_bytes(dir / "c.csv",
                      "\xEF\xBB\xBFmesh,class\r\n1.off,Human\r\n\r\n"
                      "\"2,b.off\",\"Four \"\"leg\"\"\"\n");
    const auto rows = read_class_labels(dir / "c.csv");
    ASSERT_EQ(rows.size(), 2U);
    EXPECT_EQ(rows[0].model, "1.off");
    EXPECT_EQ(rows[0].label, "Human");
    EXPECT_EQ(rows[1].model, "2,b.off");
    EXPECT_EQ(rows[1].label, "Four \"leg\"");
}

TEST(ReadClassLabels, RejectsMalformedFilesNamingTheLine)
{
    test::TempDir dir;
    const auto expect_error = [&](const std::string& text,
                                  const std::string& needle) {
        test::write_bytes(dir / "c.csv", text);
        try
        {
            (void)read_class_labels(dir / "c.csv");
            ADD_FAILURE() << "accepted: " << text;
        }
        catch (const InputError& e)
        {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
                << e.what();
        }
    };
    expect_error("", "no header");
    expect_error("mesh,class\n1.off,A,B\n", "c.csv:2: expected 2 fields");
    expect_error("mesh,class\n1.off,\n", "c.csv:2: empty field");
    expect_error("mesh,class\n1.off,A\n1.off,B\n", "c.csv:3: model '1.off'");
    expect_error("mesh,class\n\"1.off,A\n", "c.csv:2: unterminated quote");
    expect_error(std::string("mesh,class\n1.off,A\0B\n", 22), "NUL");
    EXPECT_THROW((void)read_class_labels(dir / "missing.csv"), IoError);
}

}  // namespace
}  // namespace salient::retrieval
