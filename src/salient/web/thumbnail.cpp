// SPDX-License-Identifier: GPL-3.0-or-later
// Software z-buffer thumbnails and in-memory PNG (thumbnail.h).
#include "salient/web/thumbnail.h"

#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>

#include "salient/core/assert.h"
#include "salient/core/error.h"

namespace salient::web {
namespace {

// Twelve colours that stay apart for neighbouring labels (Tableau 10 and
// two more); web/app.js does not repeat them, it receives them with the mesh.
constexpr std::array<Colour, 12> kPalette = {{
    {78, 121, 167, 255},
    {242, 142, 43, 255},
    {225, 87, 89, 255},
    {118, 183, 178, 255},
    {89, 161, 79, 255},
    {237, 201, 72, 255},
    {176, 122, 161, 255},
    {255, 157, 167, 255},
    {156, 117, 95, 255},
    {186, 176, 172, 255},
    {95, 70, 144, 255},
    {29, 105, 150, 255},
}};
constexpr Colour kNoPartColour{190, 190, 190, 255};
// Lambert shading: ambient term plus diffuse term, summing to 1.
constexpr double kAmbient = 0.3;
constexpr double kDiffuse = 0.7;

// The view rotation: yaw about +y, then pitch about +x (the viewer looks
// along -z with +y up).
Eigen::Matrix3d view_rotation()
{
    const double yaw = kThumbnailYawDeg * std::numbers::pi / 180.0;
    const double pitch = kThumbnailPitchDeg * std::numbers::pi / 180.0;
    return (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
            Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitY()))
        .toRotationMatrix();
}

std::uint8_t shade(std::uint8_t channel, double intensity)
{
    return static_cast<std::uint8_t>(
        std::clamp(std::lround(channel * intensity), 0L, 255L));
}

}  // namespace

Colour part_colour(std::int32_t label)
{
    if (label < 0)
        return kNoPartColour;
    return kPalette[static_cast<std::size_t>(label) % kPalette.size()];
}

Colour Image::at(int x, int y) const
{
    SALIENT_ASSERT(x >= 0 && x < width && y >= 0 && y < height,
                   "pixel outside the image");
    const std::size_t i =
        (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
         static_cast<std::size_t>(x)) *
        4;
    return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
}

void ThumbnailOptions::validate() const
{
    if (width < kMinThumbnailSize || width > kMaxThumbnailSize)
        throw InvalidOptions("thumbnail width " + std::to_string(width) +
                             " outside [16, 1024]");
    if (height < kMinThumbnailSize || height > kMaxThumbnailSize)
        throw InvalidOptions("thumbnail height " + std::to_string(height) +
                             " outside [16, 1024]");
}

ViewSphere view_sphere(const mesh::TriangleMesh& mesh)
{
    ViewSphere out;
    if (mesh.positions.empty())
        return out;
    Eigen::Vector3d lo = mesh.positions.front();
    Eigen::Vector3d hi = lo;
    for (const Eigen::Vector3d& p : mesh.positions)
    {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    out.centre = 0.5 * (lo + hi);
    for (const Eigen::Vector3d& p : mesh.positions)
        out.radius = std::max(out.radius, (p - out.centre).norm());
    return out;
}

Image render_thumbnail(const mesh::TriangleMesh& mesh,
                       std::span<const std::int32_t> face_labels,
                       const ThumbnailOptions& options)
{
    options.validate();
    if (!face_labels.empty() && face_labels.size() != mesh.face_count())
        throw InvalidOptions(
            "thumbnail: " + std::to_string(face_labels.size()) +
            " face labels for " + std::to_string(mesh.face_count()) + " faces");
    const int w = options.width;
    const int h = options.height;
    const std::size_t pixels =
        static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
    Image image{.width = w, .height = h, .rgba = {}};
    image.rgba.resize(pixels * 4);
    for (std::size_t i = 0; i < pixels; ++i)
    {
        image.rgba[4 * i] = options.background.r;
        image.rgba[4 * i + 1] = options.background.g;
        image.rgba[4 * i + 2] = options.background.b;
        image.rgba[4 * i + 3] = options.background.a;
    }
    if (mesh.face_count() == 0 || mesh.vertex_count() == 0)
        return image;

    // normalise to the bounding sphere about the box centre
    const ViewSphere view = view_sphere(mesh);
    const Eigen::Vector3d& centre = view.centre;
    const double radius = view.radius;
    if (!(radius > 0.0) || !std::isfinite(radius))
        return image;
    const double scale = kThumbnailFill * 0.5 * std::min(w, h) / radius;

    // project every vertex: screen x right, screen y down, z towards the
    // viewer
    const Eigen::Matrix3d R = view_rotation();
    std::vector<Eigen::Vector3d> screen(mesh.vertex_count());
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v)
    {
        const Eigen::Vector3d q = R * (mesh.positions[v] - centre);
        screen[v] = {0.5 * w + scale * q.x(), 0.5 * h - scale * q.y(), q.z()};
    }
    const Eigen::Vector3d light =
        Eigen::Vector3d(-0.4, 0.6, 1.0).normalized();  // view space
    std::vector<double> depth(pixels, -std::numeric_limits<double>::infinity());

    for (std::size_t f = 0; f < mesh.face_count(); ++f)
    {
        const mesh::Triangle& t = mesh.faces[f];
        const Eigen::Vector3d& a = screen[t[0].value()];
        const Eigen::Vector3d& b = screen[t[1].value()];
        const Eigen::Vector3d& c = screen[t[2].value()];
        // signed doubled area in screen space; zero-area faces draw nothing
        const double area = (b.x() - a.x()) * (c.y() - a.y()) -
                            (b.y() - a.y()) * (c.x() - a.x());
        if (area == 0.0 || !std::isfinite(area))
            continue;
        // flat Lambert shading from the view-space normal, two-sided
        const Eigen::Vector3d n =
            (R * (mesh.positions[t[1].value()] - mesh.positions[t[0].value()]))
                .cross(R * (mesh.positions[t[2].value()] -
                            mesh.positions[t[0].value()]));
        const double n_norm = n.norm();
        const double lambert =
            n_norm > 0.0 ? std::abs(n.dot(light)) / n_norm : 0.0;
        const double intensity = kAmbient + kDiffuse * lambert;
        const Colour base =
            part_colour(face_labels.empty() ? -1 : face_labels[f]);

        // pixel centres inside the triangle's box, tested by edge functions
        const int x0 = std::max(
            0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
        const int x1 = std::min(
            w - 1,
            static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
        const int y0 = std::max(
            0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
        const int y1 = std::min(
            h - 1,
            static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
        for (int y = y0; y <= y1; ++y)
        {
            const double py = y + 0.5;
            for (int x = x0; x <= x1; ++x)
            {
                const double px = x + 0.5;
                // barycentric weights, positive inside for either winding
                const double wa = ((b.x() - px) * (c.y() - py) -
                                   (b.y() - py) * (c.x() - px)) /
                                  area;
                const double wb = ((c.x() - px) * (a.y() - py) -
                                   (c.y() - py) * (a.x() - px)) /
                                  area;
                const double wc = 1.0 - wa - wb;
                if (wa < 0.0 || wb < 0.0 || wc < 0.0)
                    continue;
                const double z = wa * a.z() + wb * b.z() + wc * c.z();
                const std::size_t i =
                    static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                    static_cast<std::size_t>(x);
                if (z <= depth[i])
                    continue;
                depth[i] = z;
                image.rgba[4 * i] = shade(base.r, intensity);
                image.rgba[4 * i + 1] = shade(base.g, intensity);
                image.rgba[4 * i + 2] = shade(base.b, intensity);
                image.rgba[4 * i + 3] = 255;
            }
        }
    }
    return image;
}

std::string encode_png(const Image& image)
{
    SALIENT_ASSERT(
        image.rgba.size() == static_cast<std::size_t>(image.width) *
                                 static_cast<std::size_t>(image.height) * 4,
        "image size does not match its pixels");
    png_image png{};
    png.version = PNG_IMAGE_VERSION;
    png.width = static_cast<png_uint_32>(image.width);
    png.height = static_cast<png_uint_32>(image.height);
    png.format = PNG_FORMAT_RGBA;
    // first ask for the size, then write into a buffer of that size
    png_alloc_size_t size = 0;
    if (png_image_write_to_memory(&png, nullptr, &size, 0, image.rgba.data(), 0,
                                  nullptr) == 0)
    {
        const std::string why = png.message;
        png_image_free(&png);
        throw IoError("PNG encoding failed: " + why);
    }
    std::string out(size, '\0');
    if (png_image_write_to_memory(&png, out.data(), &size, 0, image.rgba.data(),
                                  0, nullptr) == 0)
    {
        const std::string why = png.message;
        png_image_free(&png);
        throw IoError("PNG encoding failed: " + why);
    }
    png_image_free(&png);
    out.resize(size);
    return out;
}

}  // namespace salient::web
