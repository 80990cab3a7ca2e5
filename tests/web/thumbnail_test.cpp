// SPDX-License-Identifier: GPL-3.0-or-later
// The software rasteriser and PNG encoder of the thumbnail view
// (salient/web/thumbnail.h), on shapes whose picture is known.
#include "salient/web/thumbnail.h"

#include <png.h>

#include <cmath>
#include <numbers>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

#include "salient/core/error.h"
#include "salient/shapes/shapes.h"

namespace salient::web {
namespace {

struct Coverage
{
    double pixels = 0.0;
    double cx = 0.0;
    double cy = 0.0;
};

Coverage coverage(const Image& img)
{
    Coverage c;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            if (img.at(x, y).a != 0)
            {
                c.pixels += 1.0;
                c.cx += x + 0.5;
                c.cy += y + 0.5;
            }
    if (c.pixels > 0.0)
    {
        c.cx /= c.pixels;
        c.cy /= c.pixels;
    }
    return c;
}

TEST(Thumbnail, IcosphereIsAFilledCentredDisc)
{
    const mesh::TriangleMesh m = shapes::icosphere(4).mesh;
    const Image img = render_thumbnail(m, {}, {.width = 128, .height = 128});
    ASSERT_EQ(img.rgba.size(), 128U * 128U * 4U);
    const Coverage c = coverage(img);
    const double r = kThumbnailFill * 64.0;
    EXPECT_NEAR(c.pixels, std::numbers::pi * r * r,
                0.03 * std::numbers::pi * r * r);
    EXPECT_NEAR(c.cx, 64.0, 0.5);
    EXPECT_NEAR(c.cy, 64.0, 0.5);
    // filled: every pixel well inside the radius is drawn, every pixel
    // well outside is background
    for (int y = 0; y < 128; ++y)
        for (int x = 0; x < 128; ++x)
        {
            const double d = std::hypot(x + 0.5 - 64.0, y + 0.5 - 64.0);
            if (d < r - 2.0)
            {
                ASSERT_EQ(img.at(x, y).a, 255) << x << "," << y;
            }
            if (d > r + 1.0)
            {
                ASSERT_EQ(img.at(x, y).a, 0) << x << "," << y;
            }
        }
    // lit from the upper left: that side is brighter than the lower right
    EXPECT_GT(img.at(45, 45).r, img.at(83, 83).r);
}

TEST(Thumbnail, ScaleAndPlacementDoNotChangeThePicture)
{
    mesh::TriangleMesh m = shapes::icosphere(3).mesh;
    const Image a = render_thumbnail(m, {});
    for (Eigen::Vector3d& p : m.positions)
        p = 1e4 * p + Eigen::Vector3d(-3e5, 7e4, 12.0);
    const Image b = render_thumbnail(m, {});
    const Coverage ca = coverage(a);
    const Coverage cb = coverage(b);
    EXPECT_NEAR(ca.pixels, cb.pixels, 0.002 * ca.pixels);
    EXPECT_NEAR(ca.cx, cb.cx, 0.1);
}

TEST(Thumbnail, FacesTakeTheirPartsColour)
{
    shapes::StarOptions o;
    o.limb_count = 4;
    o.resolution = {.target_faces = 3000};
    const shapes::Shape star = shapes::star(o);
    std::vector<std::int32_t> labels(star.mesh.face_count(), 0);
    for (std::size_t f = 0; f < labels.size(); ++f)
        labels[f] = static_cast<std::int32_t>(f % 2);
    // every shaded pixel is a shade of part 0's or part 1's colour
    const Image img = render_thumbnail(star.mesh, labels);
    std::set<std::tuple<int, int, int>> hues;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
        {
            const Colour c = img.at(x, y);
            if (c.a == 0)
                continue;
            // the ratio of channels survives the shading
            const bool is_part0 = std::abs(c.r * part_colour(0).b -
                                           c.b * part_colour(0).r) < 2 * 255;
            const bool is_part1 = std::abs(c.r * part_colour(1).b -
                                           c.b * part_colour(1).r) < 2 * 255;
            ASSERT_TRUE(is_part0 || is_part1) << x << "," << y;
        }
    EXPECT_NE(part_colour(0), part_colour(1));
    EXPECT_EQ(part_colour(-1), part_colour(-7)) << "no part: one grey";
    EXPECT_EQ(part_colour(0), part_colour(12)) << "the palette repeats";
}

TEST(Thumbnail, EmptyMeshIsBackgroundOnly)
{
    const Image img =
        render_thumbnail(mesh::TriangleMesh{}, {}, {.width = 20, .height = 30});
    EXPECT_EQ(img.width, 20);
    EXPECT_EQ(img.height, 30);
    EXPECT_EQ(coverage(img).pixels, 0.0);
}

TEST(Thumbnail, RefusesBadOptionsAndLabels)
{
    const mesh::TriangleMesh m = shapes::icosphere(1).mesh;
    EXPECT_THROW((void)render_thumbnail(m, {}, {.width = 8, .height = 64}),
                 InvalidOptions);
    EXPECT_THROW((void)render_thumbnail(m, {}, {.width = 64, .height = 5000}),
                 InvalidOptions);
    const std::vector<std::int32_t> short_labels(3, 0);
    EXPECT_THROW((void)render_thumbnail(m, short_labels), InvalidOptions);
}

TEST(Thumbnail, PngRoundTripsThePixels)
{
    const Image img = render_thumbnail(shapes::icosphere(2).mesh, {},
                                       {.width = 40, .height = 24});
    const std::string bytes = encode_png(img);
    ASSERT_GT(bytes.size(), 8U);
    EXPECT_EQ(bytes.substr(1, 3), "PNG");
    png_image back{};
    back.version = PNG_IMAGE_VERSION;
    ASSERT_NE(
        png_image_begin_read_from_memory(&back, bytes.data(), bytes.size()), 0);
    back.format = PNG_FORMAT_RGBA;
    std::vector<std::uint8_t> pixels(PNG_IMAGE_SIZE(back));
    ASSERT_NE(png_image_finish_read(&back, nullptr, pixels.data(), 0, nullptr),
              0);
    EXPECT_EQ(back.width, 40U);
    EXPECT_EQ(back.height, 24U);
    EXPECT_EQ(pixels, img.rgba);
}

}  // namespace
}  // namespace salient::web
