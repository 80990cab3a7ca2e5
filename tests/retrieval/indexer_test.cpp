// SPDX-License-Identifier: GPL-3.0-or-later
#include "salient/retrieval/indexer.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "salient/core/error.h"
#include "salient/mesh/io.h"
#include "salient/shapes/shapes.h"
#include "support/temp_dir.h"

namespace salient::retrieval {
namespace {

constexpr shapes::Resolution kRes{.target_faces = 3'000};

shapes::Shape star_with(int limbs)
{
    shapes::StarOptions o;
    o.limb_count = limbs;
    o.resolution = kRes;
    return shapes::star(o);
}

// Small D2 sample so the tests stay fast under sanitizers.
DescribeOptions fast_options()
{
    DescribeOptions o;
    o.d2.pairs = std::size_t{1} << 14;
    return o;
}

TEST(DescribeMesh, StarPartsLandOnTheSphereWithTheirSalience)
{
    const shapes::Shape star = star_with(3);
    const ShapeDescription d = describe_mesh(star.mesh, fast_options());
    const ModelRecord& r = d.record;
    EXPECT_EQ(r.face_count, star.mesh.face_count());
    EXPECT_EQ(r.genus, std::optional<std::int32_t>(0));
    EXPECT_EQ(r.sphere_path, "genus0");
    ASSERT_EQ(r.parts.size(), 4U) << "3 limbs + body";
    std::size_t bodies = 0;
    for (const PartRecord& p : r.parts)
    {
        bodies += p.is_body ? 1U : 0U;
        EXPECT_NEAR(p.representative_on_sphere.norm(), 1.0, 1e-9);
        EXPECT_NEAR(p.centroid_on_sphere.norm(), 1.0, 1e-9);
        if (!p.is_body)
        {
            EXPECT_GT(p.protrusion, 0.0);
            EXPECT_GT(p.relative_size, 0.0);
        }
    }
    EXPECT_EQ(bodies, 1U);
    EXPECT_EQ(d.parts.size(), 4U);
    // one descriptor per channel plus D2, mu, ratio and the spectrum,
    // sorted by name
    ASSERT_EQ(r.arrays.size(), kChannelCount + 4);
    for (std::size_t i = 1; i < r.arrays.size(); ++i)
        EXPECT_LT(r.arrays[i - 1].name, r.arrays[i].name);
    for (const NamedArray& a : r.arrays)
    {
        if (a.name == kD2ArrayName)
            EXPECT_EQ(a.values.size(), kDefaultD2Bins);
        else if (a.name == kMuArrayName)
        {
            // the decomposition's own mu, histogrammed
            ASSERT_EQ(a.values.size(), kDefaultMuBins);
            double sum = 0.0;
            for (const float v : a.values)
                sum += v;
            EXPECT_NEAR(sum, 1.0, 1e-5);
            EXPECT_EQ(d.mu.pdf.size(), kDefaultMuBins);
            EXPECT_GT(d.mu.mean, 0.0);
        }
        else if (a.name == kRatioArrayName)
        {
            ASSERT_EQ(a.values.size(), kDefaultRatioBins);
            double sum = 0.0;
            for (const float v : a.values)
                sum += v;
            EXPECT_NEAR(sum, 1.0, 1e-5);
        }
        else if (a.name == kSpectrumArrayName)
        {
            // the eigenvalues, ascending, as computed
            ASSERT_EQ(a.values.size(), kDefaultSpectrumEigenvalues);
            ASSERT_EQ(d.spectrum.eigenvalues.size(), a.values.size());
            for (std::size_t i = 0; i < a.values.size(); ++i)
            {
                EXPECT_FLOAT_EQ(a.values[i],
                                static_cast<float>(d.spectrum.eigenvalues[i]));
                if (i > 0)
                {
                    EXPECT_GE(a.values[i], a.values[i - 1]);
                }
            }
            EXPECT_GT(a.values[0], 0.0F);
        }
        else
            EXPECT_EQ(a.values.size(), 20U * 8U * 8U) << a.name;
    }
    // limbs sit apart on the sphere: the representatives differ
    for (std::size_t i = 0; i < r.parts.size(); ++i)
        for (std::size_t j = i + 1; j < r.parts.size(); ++j)
            EXPECT_GT((r.parts[i].representative_on_sphere -
                       r.parts[j].representative_on_sphere)
                          .norm(),
                      0.2);
}

TEST(DescribeMesh, TheSpectrumBesideTheOtherStagesIsTheSameAsAfterThem)
{
    DescribeOptions o = fast_options();
    const mesh::TriangleMesh m = star_with(3).mesh;
    o.spectrum_beside = true;
    const ShapeDescription beside = describe_mesh(m, o);
    o.spectrum_beside = false;
    const ShapeDescription after = describe_mesh(m, o);
    EXPECT_EQ(beside.spectrum.eigenvalues, after.spectrum.eigenvalues);
    EXPECT_EQ(beside.record.arrays, after.record.arrays);
    // an execution choice, not a setting
    EXPECT_EQ(settings_fingerprint(o), settings_fingerprint(fast_options()));
}

TEST(DescribeMesh, WithoutTheBodyOnlyLimbsAreDescribed)
{
    DescribeOptions o = fast_options();
    o.include_body = false;
    const ShapeDescription d = describe_mesh(star_with(2).mesh, o);
    EXPECT_EQ(d.parts.size(), 2U);
    EXPECT_EQ(d.record.parts.size(), 3U) << "the record keeps every part";
    EXPECT_EQ(sphere_parts(d.record, false).size(), 2U);
    EXPECT_EQ(sphere_parts(d.record, true).size(), 3U);
}

TEST(SettingsFingerprint, ChangesWithTheDescriptorSettings)
{
    DescribeOptions a;
    DescribeOptions b;
    EXPECT_EQ(settings_fingerprint(a), settings_fingerprint(b));
    b.spread.frequency = 4;
    EXPECT_NE(settings_fingerprint(a), settings_fingerprint(b));
    b = a;
    b.decomposition = decompose::DecompositionOptions::faithful();
    EXPECT_NE(settings_fingerprint(a), settings_fingerprint(b));
    b = a;
    b.spectrum.eigenvalues = 20;
    EXPECT_NE(settings_fingerprint(a), settings_fingerprint(b));
}

TEST(IndexFiles, IndexesSkipsUnchangedRecordsFailuresAndRedoesChanges)
{
    test::TempDir dir;
    mesh::write_mesh(dir / "star2.off", star_with(2).mesh);
    mesh::write_mesh(dir / "star3.off", star_with(3).mesh);
    test::write_bytes(dir / "broken.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n");
    const std::vector<std::filesystem::path> input = {dir.path()};
    const std::vector<std::filesystem::path> files = collect_mesh_files(input);
    ASSERT_EQ(files.size(), 3U);

    ShapeStore store(dir / "shapes.db", StoreMode::ReadWrite);
    IndexOptions opt;
    opt.describe = fast_options();
    opt.jobs = 2;
    opt.labels = {{"star2.off", "Star"}, {"star3.off", "Star"}};
    std::vector<IndexEvent> events;
    opt.on_progress = [&](const IndexEvent& e) { events.push_back(e); };
    IndexReport r = index_files(store, files, opt);
    EXPECT_EQ(r.indexed, 2U);
    EXPECT_EQ(r.failed, 1U);
    ASSERT_EQ(r.failures.size(), 1U);
    EXPECT_NE(r.failures[0].failure.find("broken.off"), std::string::npos)
        << r.failures[0].failure;
    ASSERT_EQ(events.size(), 3U);
    for (std::size_t i = 0; i < events.size(); ++i)
    {
        EXPECT_EQ(events[i].done, i + 1);
        EXPECT_EQ(events[i].total, 3U);
    }
    // stored in input order (sorted file names): broken, star2, star3
    const std::vector<ModelSummary> s = store.summaries();
    ASSERT_EQ(s.size(), 3U);
    EXPECT_EQ(s[0].status, ModelStatus::Failed);
    EXPECT_EQ(s[1].label, std::optional<std::string>("Star"));
    EXPECT_EQ(store.metadata("settings"),
              std::optional<std::string>(settings_fingerprint(opt.describe)));

    events.clear();
    r = index_files(store, files, opt);
    EXPECT_EQ(r.unchanged, 3U);
    EXPECT_EQ(r.indexed, 0U);

    mesh::write_mesh(dir / "star2.off", star_with(4).mesh);
    opt.labels["star3.off"] = "Tristar";
    r = index_files(store, files, opt);
    EXPECT_EQ(r.indexed, 1U);
    EXPECT_EQ(r.unchanged, 2U);
    const auto star2 =
        store.find(std::filesystem::absolute(dir / "star2.off").string());
    ASSERT_TRUE(star2.has_value());
    const auto rec = store.load(star2->id);
    ASSERT_TRUE(rec.has_value());
    EXPECT_EQ(rec->parts.size(), 5U) << "the new content was described";
    const auto star3 =
        store.find(std::filesystem::absolute(dir / "star3.off").string());
    ASSERT_TRUE(star3.has_value());
    EXPECT_EQ(star3->label, std::optional<std::string>("Tristar"));
}

TEST(CollectMeshFiles, WalksDirectoriesAndRejectsMissingPaths)
{
    test::TempDir dir;
    std::filesystem::create_directories(dir / "a/b");
    test::write_bytes(dir / "a/b/x.ply", "");
    test::write_bytes(dir / "a/y.OFF", "");
    test::write_bytes(dir / "a/notes.txt", "");
    const std::vector<std::filesystem::path> in = {dir / "a", dir / "a/y.OFF"};
    const auto files = collect_mesh_files(in);
    ASSERT_EQ(files.size(), 2U);
    EXPECT_EQ(files[0].filename(), "x.ply");
    EXPECT_EQ(files[1].filename(), "y.OFF");
    const std::vector<std::filesystem::path> missing = {dir / "nope"};
    EXPECT_THROW((void)collect_mesh_files(missing), IoError);
}

}  // namespace
}  // namespace salient::retrieval

namespace salient::retrieval {
namespace {

TEST(StoreSettings, RoundTripAndRejectMalformedValues)
{
    test::TempDir dir;
    ShapeStore store(dir / "s.db", StoreMode::ReadWrite);
    DescribeOptions o;
    o.spread.frequency = 6;
    o.spread.radius_rad = 0.375;
    o.anchor = PartAnchor::Centroid;
    o.include_body = false;
    o.decomposition = decompose::DecompositionOptions::faithful();
    o.d2.pairs = 4096;
    write_settings(store, o);
    const DescribeOptions back = read_settings(store);
    EXPECT_EQ(back.spread, o.spread);
    EXPECT_EQ(back.anchor, o.anchor);
    EXPECT_EQ(back.include_body, o.include_body);
    EXPECT_EQ(back.d2.pairs, o.d2.pairs);
    EXPECT_EQ(settings_fingerprint(back), settings_fingerprint(o));
    store.set_metadata("spread.frequency", "eight");
    EXPECT_THROW((void)read_settings(store), StoreError);
    store.set_metadata("spread.frequency", "0");
    EXPECT_THROW((void)read_settings(store), StoreError);
}

}  // namespace
}  // namespace salient::retrieval
