// SPDX-License-Identifier: GPL-3.0-or-later
// Random bytes and random query strings against every endpoint: each answer
// is a well-formed JSON success or error (or a PNG or page where one is
// due), and the server keeps answering.
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "web/web_fixture.h"

namespace salient::test {
namespace {

using nlohmann::json;

// Checks one answer; returns false (after failing the test) if it is bad.
bool check_answer(const httplib::Result& r, const std::string& what)
{
    EXPECT_TRUE(r) << what << ": no answer";
    if (!r)
        return false;
    const std::string type = r->get_header_value("Content-Type");
    if (r->status == 200 && type == "image/png")
    {
        EXPECT_EQ(r->body.substr(1, 3), "PNG") << what;
        return true;
    }
    if (r->status == 200 && type.rfind("application/json", 0) != 0)
        return true;  // a page of the UI
    const json j = json::parse(r->body, nullptr, false);
    EXPECT_FALSE(j.is_discarded())
        << what << ": status " << r->status << " body " << r->body;
    if (j.is_discarded())
        return false;
    if (r->status == 200)
        return true;
    const bool is_known = r->status == 400 || r->status == 404 ||
                          r->status == 409 || r->status == 410 ||
                          r->status == 413 || r->status == 422;
    EXPECT_TRUE(is_known) << what << ": status " << r->status << " " << r->body;
    EXPECT_TRUE(j.is_object() && j.contains("error") && j["error"].is_string())
        << what << ": " << r->body;
    return is_known;
}

std::string random_text(std::mt19937& rng, std::size_t max_length)
{
    static const std::string kAlphabet =
        "abcdefghijklmnopqrstuvwxyz0123456789-_.~%/?&=+ #\\\"'<>;:,!*()";
    std::uniform_int_distribution<std::size_t> length(0, max_length);
    std::uniform_int_distribution<std::size_t> pick(0, kAlphabet.size() - 1);
    std::string s(length(rng), ' ');
    for (char& c : s)
        c = kAlphabet[pick(rng)];
    return s;
}

std::string random_bytes(std::mt19937& rng, std::size_t max_length)
{
    std::uniform_int_distribution<std::size_t> length(0, max_length);
    std::uniform_int_distribution<int> byte(0, 255);
    std::string s(length(rng), '\0');
    for (char& c : s)
        c = static_cast<char>(byte(rng));
    return s;
}

TEST(WebRobustness, RandomQueriesGetWellFormedAnswers)
{
    WebEnvironment& env = WebEnvironment::get();
    const auto c = env.client();
    std::mt19937 rng(20240611);
    const std::vector<std::string> keys = {
        "id",     "strategy",  "rotation", "top",   "refine",
        "mirror", "d2_weight", "size",     "width", "height",
        "format", "name",      "upload"};
    const std::vector<std::string> values = {"1",
                                             "2",
                                             "0",
                                             "-1",
                                             "99999999999999999999",
                                             "relation",
                                             "d2",
                                             "combined-d2",
                                             "combined-d2-mu",
                                             "combined-d2-mu-ratio",
                                             "d2-mu-ratio-spectrum",
                                             "combined-d2-mu-ratio-spectrum",
                                             "00000000000000000000000000000001",
                                             "accurate",
                                             "table",
                                             "1e3",
                                             "nan",
                                             "",
                                             "%00",
                                             "off",
                                             "ply",
                                             "../../x.off",
                                             "3",
                                             "16",
                                             "1024",
                                             "2000"};
    const std::vector<std::string> paths = {"/api/query",
                                            "/api/models",
                                            "/api/models/1",
                                            "/api/models/2/mesh",
                                            "/api/models/3/thumbnail.png",
                                            "/api/models/x",
                                            "/",
                                            "/app.js",
                                            "/api/models/1/thumbnail.png"};
    std::uniform_int_distribution<std::size_t> pick_key(0, keys.size() - 1);
    std::uniform_int_distribution<std::size_t> pick_value(0, values.size() - 1);
    std::uniform_int_distribution<std::size_t> pick_path(0, paths.size() - 1);
    std::uniform_int_distribution<int> count(0, 4);
    std::bernoulli_distribution is_random_value(0.3);
    for (int i = 0; i < 150; ++i)
    {
        httplib::Params params;
        const int n = count(rng);
        for (int k = 0; k < n; ++k)
            params.emplace(keys[pick_key(rng)], is_random_value(rng)
                                                    ? random_text(rng, 12)
                                                    : values[pick_value(rng)]);
        // table rotation needs seconds of table building under sanitizers
        params.emplace("rotation", "accurate");
        const std::string path = paths[pick_path(rng)];
        const std::string url = httplib::append_query_params(path, params);
        ASSERT_TRUE(check_answer(c->Get(url), "GET " + url));
    }
    // random paths
    for (int i = 0; i < 100; ++i)
    {
        std::string url = "/";
        url.append(random_text(rng, 40));
        ASSERT_TRUE(check_answer(c->Get(url), "GET " + url));
    }
    EXPECT_EQ(c->Get("/api/models")->status, 200);
}

TEST(WebRobustness, RandomUploadsGetWellFormedAnswers)
{
    WebEnvironment& env = WebEnvironment::get();
    const auto c = env.client();
    std::mt19937 rng(7);
    const std::vector<std::string> formats = {"off", "obj", "ply",
                                              "stl", "xyz", ""};
    std::uniform_int_distribution<std::size_t> pick(0, formats.size() - 1);
    const std::string star = star_off(3, 1000);
    std::uniform_int_distribution<std::size_t> cut(0, star.size());
    for (int i = 0; i < 120; ++i)
    {
        std::string body;
        // a mesh that survives the flips is described, which is slow
        // under sanitizers: only a few of those
        switch (i < 40 ? i % 4 : i % 3)
        {
            case 0:
                body = random_bytes(rng, 2000);
                break;
            case 1:  // a valid mesh cut short
                body = star.substr(0, cut(rng));
                break;
            case 2:  // a valid header followed by garbage
                body = "OFF\n10 4 0\n";
                body.append(random_bytes(rng, 300));
                break;
            default:  // random bytes flipped inside a valid mesh
            {
                body = star;
                std::uniform_int_distribution<std::size_t> at(0,
                                                              body.size() - 1);
                for (int k = 0; k < 5; ++k)
                    body[at(rng)] = static_cast<char>(rng() & 0xff);
            }
        }
        const std::string url =
            "/api/query?rotation=accurate&top=2&format=" + formats[pick(rng)];
        ASSERT_TRUE(check_answer(
            c->Post(url, body, "application/octet-stream"),
            "POST " + url + " (" + std::to_string(body.size()) + " bytes)"));
    }
    EXPECT_EQ(c->Get("/api/models")->status, 200);
}

}  // namespace
}  // namespace salient::test
