// SPDX-License-Identifier: GPL-3.0-or-later
// Leave-one-out retrieval statistics (evaluation.h): the Princeton Shape
// Benchmark's definitions of NN, FT, ST, E and DCG, and interpolated
// precision-recall (§3.3.3).
#include "salient/retrieval/evaluation.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <unordered_set>

#include "salient/core/error.h"
#include "salient/core/xml.h"

namespace salient::retrieval {
namespace {

void add_into(RetrievalScores& sum, const RetrievalScores& s)
{
    sum.queries += s.queries;
    sum.nearest_neighbor += s.nearest_neighbor;
    sum.first_tier += s.first_tier;
    sum.second_tier += s.second_tier;
    sum.e_measure += s.e_measure;
    sum.dcg += s.dcg;
    for (std::size_t i = 0; i < kRecallLevels; ++i)
        sum.precision[i] += s.precision[i];
}

// Divides every score by n (the number of terms summed).
RetrievalScores mean_of(RetrievalScores sum, std::size_t n, std::size_t queries)
{
    if (n == 0)
        return RetrievalScores{};
    const double d = static_cast<double>(n);
    sum.nearest_neighbor /= d;
    sum.first_tier /= d;
    sum.second_tier /= d;
    sum.e_measure /= d;
    sum.dcg /= d;
    for (double& p : sum.precision)
        p /= d;
    sum.queries = queries;
    return sum;
}

// Scores one query whose relevant set has r members.
RetrievalScores score_query(std::span<const std::uint32_t> ranking,
                            std::span<const std::string> labels,
                            const std::string& label, std::size_t r)
{
    RetrievalScores s;
    s.queries = 1;
    const auto is_rel = [&](std::uint32_t m) { return labels[m] == label; };
    s.nearest_neighbor = !ranking.empty() && is_rel(ranking[0]) ? 1.0 : 0.0;

    std::size_t hits = 0;
    std::size_t hits_tier1 = 0;
    std::size_t hits_tier2 = 0;
    std::size_t hits_e = 0;
    double dcg = 0.0;
    // precision at each recall step k/r, reached at the rank of the k-th hit
    std::vector<double> precision_at_hit;
    precision_at_hit.reserve(r);
    for (std::size_t i = 0; i < ranking.size(); ++i)
    {
        if (!is_rel(ranking[i]))
            continue;
        ++hits;
        const std::size_t rank = i + 1;
        if (rank <= r)
            ++hits_tier1;
        if (rank <= 2 * r)
            ++hits_tier2;
        if (rank <= kEMeasureDepth)
            ++hits_e;
        dcg += rank == 1 ? 1.0 : 1.0 / std::log2(static_cast<double>(rank));
        precision_at_hit.push_back(static_cast<double>(hits) /
                                   static_cast<double>(rank));
    }
    const double rd = static_cast<double>(r);
    s.first_tier = static_cast<double>(hits_tier1) / rd;
    s.second_tier = static_cast<double>(hits_tier2) / rd;
    if (hits_e > 0)
    {
        const double p =
            static_cast<double>(hits_e) / static_cast<double>(kEMeasureDepth);
        const double rc = static_cast<double>(hits_e) / rd;
        s.e_measure = 2.0 * p * rc / (p + rc);
    }
    double ideal = 1.0;
    for (std::size_t k = 2; k <= r; ++k)
        ideal += 1.0 / std::log2(static_cast<double>(k));
    s.dcg = dcg / ideal;

    // interpolated precision: max precision at recall >= level
    std::vector<double> best_from(precision_at_hit.size() + 1, 0.0);
    for (std::size_t k = precision_at_hit.size(); k-- > 0;)
        best_from[k] = std::max(best_from[k + 1], precision_at_hit[k]);
    for (std::size_t l = 0; l < kRecallLevels; ++l)
    {
        // smallest hit count k (1-based) with k / r >= level
        const double level = static_cast<double>(l) / 10.0;
        auto k = static_cast<std::size_t>(std::ceil(level * rd - 1e-9));
        k = std::max<std::size_t>(k, 1);
        s.precision[l] = k <= precision_at_hit.size() ? best_from[k - 1] : 0.0;
    }
    return s;
}

std::string fixed(double v, int digits)
{
    std::array<char, 64> buf{};
    const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v,
                                   std::chars_format::fixed, digits);
    return {buf.data(), res.ptr};
}

// Splits one CSV line into fields (RFC 4180 quoting within the line).
std::vector<std::string> split_csv_line(const std::string& line,
                                        const std::filesystem::path& path,
                                        std::uint64_t line_no)
{
    std::vector<std::string> fields(1);
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i)
    {
        const char c = line[i];
        if (c == '\0')
            throw InputError(path,
                             {.line = line_no, .byte_offset = std::nullopt},
                             "NUL byte");
        if (quoted)
        {
            if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
            {
                fields.back() += '"';
                ++i;
            }
            else if (c == '"')
                quoted = false;
            else
                fields.back() += c;
        }
        else if (c == '"' && fields.back().empty())
            quoted = true;
        else if (c == ',')
            fields.emplace_back();
        else
            fields.back() += c;
    }
    if (quoted)
        throw InputError(path, {.line = line_no, .byte_offset = std::nullopt},
                         "unterminated quote");
    return fields;
}

}  // namespace

std::vector<ClassLabel> read_class_labels(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw IoError(path.string() + ": cannot open for reading");
    std::vector<ClassLabel> rows;
    std::unordered_set<std::string> seen;
    std::string line;
    std::uint64_t line_no = 0;
    bool has_header = false;
    while (std::getline(in, line))
    {
        ++line_no;
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0)
            line.erase(0, 3);  // UTF-8 byte order mark
        if (line.find_first_not_of(" \t") == std::string::npos)
            continue;
        const std::vector<std::string> f = split_csv_line(line, path, line_no);
        if (f.size() != 2)
            throw InputError(path,
                             {.line = line_no, .byte_offset = std::nullopt},
                             "expected 2 fields (model,class), found " +
                                 std::to_string(f.size()));
        if (!has_header)
        {
            has_header = true;
            continue;
        }
        if (f[0].empty() || f[1].empty())
            throw InputError(path,
                             {.line = line_no, .byte_offset = std::nullopt},
                             "empty field");
        if (!seen.insert(f[0]).second)
            throw InputError(path,
                             {.line = line_no, .byte_offset = std::nullopt},
                             "model '" + f[0] + "' listed twice");
        rows.push_back({f[0], f[1]});
    }
    if (in.bad())
        throw IoError(path.string() + ": read failed");
    if (!has_header)
        throw InputError(path, {}, "no header line (model,class)");
    return rows;
}

RetrievalEvaluation evaluate_retrieval(
    std::span<const std::vector<std::uint32_t>> rankings,
    std::span<const std::string> labels, std::span<const std::string> groups)
{
    const std::size_t n = labels.size();
    if (rankings.size() != n)
        throw InvalidOptions(
            "evaluate_retrieval: " + std::to_string(rankings.size()) +
            " rankings for " + std::to_string(n) + " labels");
    if (!groups.empty() && groups.size() != n)
        throw InvalidOptions(
            "evaluate_retrieval: " + std::to_string(groups.size()) +
            " groups for " + std::to_string(n) + " labels");
    // groups and their sizes, in name order (once per evaluation)
    std::map<std::string, std::pair<std::size_t, RetrievalScores>> group_sum;
    for (const std::string& g : groups)
        if (!g.empty())
            ++group_sum[g].first;
    // class sizes, in label order (std::map: once per evaluation, not hot)
    std::map<std::string, std::size_t> class_size;
    for (const std::string& l : labels)
        if (!l.empty())
            ++class_size[l];

    std::vector<std::uint8_t> seen(n, 0);
    std::map<std::string, RetrievalScores> class_sum;
    RetrievalScores total;
    std::size_t total_queries = 0;
    for (std::size_t q = 0; q < n; ++q)
    {
        // check the ranking: no query, no repeats, every labelled model
        std::fill(seen.begin(), seen.end(), std::uint8_t{0});
        for (const std::uint32_t m : rankings[q])
        {
            if (m >= n)
                throw InvalidOptions("evaluate_retrieval: ranking of model " +
                                     std::to_string(q) + " names model " +
                                     std::to_string(m) + " of " +
                                     std::to_string(n));
            if (m == q)
                throw InvalidOptions("evaluate_retrieval: ranking of model " +
                                     std::to_string(q) + " contains itself");
            if (seen[m] != 0)
                throw InvalidOptions("evaluate_retrieval: ranking of model " +
                                     std::to_string(q) + " repeats model " +
                                     std::to_string(m));
            seen[m] = 1;
        }
        for (std::size_t m = 0; m < n; ++m)
            if (m != q && seen[m] == 0 && !labels[m].empty())
                throw InvalidOptions("evaluate_retrieval: ranking of model " +
                                     std::to_string(q) + " omits model " +
                                     std::to_string(m));
        if (labels[q].empty())
            continue;
        const std::size_t r = class_size[labels[q]] - 1;
        if (r == 0)
            continue;
        const RetrievalScores s =
            score_query(rankings[q], labels, labels[q], r);
        add_into(class_sum[labels[q]], s);
        add_into(total, s);
        if (!groups.empty() && !groups[q].empty())
            add_into(group_sum[groups[q]].second, s);
        ++total_queries;
    }

    RetrievalEvaluation out;
    out.overall = mean_of(total, total_queries, total_queries);
    RetrievalScores macro;
    for (const auto& [label, sum] : class_sum)
    {
        ClassScores c;
        c.label = label;
        c.size = class_size[label];
        c.scores = mean_of(sum, sum.queries, sum.queries);
        add_into(macro, c.scores);
        out.classes.push_back(std::move(c));
    }
    out.class_mean = mean_of(macro, out.classes.size(), total_queries);
    for (const auto& [group, entry] : group_sum)
    {
        const RetrievalScores& sum = entry.second;
        out.groups.push_back(
            {group, entry.first, mean_of(sum, sum.queries, sum.queries)});
    }
    return out;
}

std::vector<std::uint32_t> rank_by_score(std::span<const double> scores,
                                         bool higher_is_better,
                                         std::uint32_t exclude)
{
    std::vector<std::uint32_t> order;
    order.reserve(scores.size());
    for (std::uint32_t i = 0; i < scores.size(); ++i)
        if (i != exclude)
            order.push_back(i);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) {
                         const double x = scores[a];
                         const double y = scores[b];
                         if (std::isnan(x) || std::isnan(y))
                             return !std::isnan(x) && std::isnan(y);
                         return higher_is_better ? x > y : x < y;
                     });
    return order;
}

std::string precision_recall_svg(std::span<const PrecisionRecallCurve> curves,
                                 const std::string& title)
{
    // Plot area in SVG units; a legend to the right.
    constexpr double kLeft = 60.0;
    constexpr double kTop = 40.0;
    constexpr double kSize = 360.0;
    constexpr double kWidth = 640.0;
    constexpr double kHeight = 460.0;
    static constexpr std::array<const char*, 10> kColours = {
        "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
        "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
    // past ten curves the colours come round again, dashed
    static constexpr std::array<const char*, 3> kDashes = {"", "7 3", "2 2"};
    const auto px = [&](double r) { return fixed(kLeft + r * kSize, 1); };
    const auto py = [&](double p) {
        return fixed(kTop + (1.0 - p) * kSize, 1);
    };

    std::string s;
    s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" +
         fixed(kWidth, 0) + "\" height=\"" + fixed(kHeight, 0) +
         "\" font-family=\"sans-serif\" font-size=\"12\">\n";
    s += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    s += "<text x=\"" + fixed(kLeft + kSize / 2, 1) +
         "\" y=\"24\" text-anchor=\"middle\" font-size=\"14\">" +
         xml_escape(title) + "</text>\n";
    // grid and ticks
    for (int i = 0; i <= 10; ++i)
    {
        const double t = i / 10.0;
        s += "<line x1=\"" + px(t) + "\" y1=\"" + py(0) + "\" x2=\"" + px(t) +
             "\" y2=\"" + py(1) + "\" stroke=\"#e0e0e0\"/>\n";
        s += "<line x1=\"" + px(0) + "\" y1=\"" + py(t) + "\" x2=\"" + px(1) +
             "\" y2=\"" + py(t) + "\" stroke=\"#e0e0e0\"/>\n";
        if (i % 2 == 0)
        {
            s += "<text x=\"" + px(t) + "\" y=\"" +
                 fixed(kTop + kSize + 16, 1) + "\" text-anchor=\"middle\">" +
                 fixed(t, 1) + "</text>\n";
            s += "<text x=\"" + fixed(kLeft - 6, 1) + "\" y=\"" + py(t) +
                 "\" text-anchor=\"end\" dominant-baseline=\"middle\">" +
                 fixed(t, 1) + "</text>\n";
        }
    }
    s += "<rect x=\"" + px(0) + "\" y=\"" + py(1) + "\" width=\"" +
         fixed(kSize, 1) + "\" height=\"" + fixed(kSize, 1) +
         "\" fill=\"none\" stroke=\"black\"/>\n";
    s += "<text x=\"" + fixed(kLeft + kSize / 2, 1) + "\" y=\"" +
         fixed(kTop + kSize + 34, 1) +
         "\" text-anchor=\"middle\">recall</text>\n";
    s += "<text x=\"16\" y=\"" + fixed(kTop + kSize / 2, 1) +
         "\" text-anchor=\"middle\" transform=\"rotate(-90 16 " +
         fixed(kTop + kSize / 2, 1) + ")\">precision</text>\n";
    for (std::size_t c = 0; c < curves.size(); ++c)
    {
        const std::string colour = kColours[c % kColours.size()];
        const std::string dash =
            c < kColours.size()
                ? std::string()
                : std::string(" stroke-dasharray=\"") +
                      kDashes[(c / kColours.size()) % kDashes.size()] + "\"";
        std::string points;
        for (std::size_t l = 0; l < kRecallLevels; ++l)
        {
            if (l > 0)
                points += ' ';
            points += px(static_cast<double>(l) / 10.0) + "," +
                      py(curves[c].precision[l]);
        }
        s += "<polyline fill=\"none\" stroke=\"";
        s += colour;
        s += "\" stroke-width=\"2\"";
        s += dash;
        s += " points=\"";
        s += points;
        s += "\"/>\n";
        const double ly = kTop + 10.0 + 20.0 * static_cast<double>(c);
        s += "<line x1=\"" + fixed(kLeft + kSize + 20, 1) + "\" y1=\"" +
             fixed(ly, 1) + "\" x2=\"" + fixed(kLeft + kSize + 44, 1) +
             "\" y2=\"" + fixed(ly, 1) + "\" stroke=\"" + colour +
             "\" stroke-width=\"2\"";
        s += dash;
        s += "/>\n";
        s += "<text x=\"" + fixed(kLeft + kSize + 50, 1) + "\" y=\"" +
             fixed(ly, 1) + "\" dominant-baseline=\"middle\">" +
             xml_escape(curves[c].name) + "</text>\n";
    }
    s += "</svg>\n";
    return s;
}

}  // namespace salient::retrieval
