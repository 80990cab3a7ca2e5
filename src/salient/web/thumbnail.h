// SPDX-License-Identifier: GPL-3.0-or-later
// Thumbnails of the thumbnail view (§3.3, Fig. 3.10: "all of the thumbnail
// pictures of 3-D models in the database"): a small software z-buffer
// rasteriser that draws a mesh, normalised to its bounding sphere, from a
// fixed three-quarter view with flat Lambert shading and its faces coloured
// by part, and a PNG encoder (libpng) that works in memory.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "salient/mesh/triangle_mesh.h"

namespace salient::web {

/// Default thumbnail edge, pixels.
inline constexpr int kDefaultThumbnailSize = 160;
/// Smallest and largest thumbnail edge accepted, pixels.
inline constexpr int kMinThumbnailSize = 16;
inline constexpr int kMaxThumbnailSize = 1024;
/// The fixed three-quarter view: the model turned by this yaw about the
/// vertical axis, then tilted by this pitch towards the viewer. Choice: the
/// seed's figures show models from an oblique view without giving angles;
/// 35 and 25 degrees show the front, one side and the top of a model in its
/// file's orientation.
inline constexpr double kThumbnailYawDeg = 35.0;
inline constexpr double kThumbnailPitchDeg = 25.0;
/// Fraction of the half-edge the bounding sphere's radius fills, (0, 1].
inline constexpr double kThumbnailFill = 0.92;

/// An 8-bit RGBA colour.
struct Colour
{
    std::uint8_t r = 0;
    std::uint8_t g = 0;
    std::uint8_t b = 0;
    std::uint8_t a = 255;
    bool operator==(const Colour&) const = default;
};

/// The colour of part `label` (a fixed palette of 12 colours, repeated);
/// a neutral grey for a negative label (no part).
[[nodiscard]] Colour part_colour(std::int32_t label);

/// The sphere a model is framed by (thumbnails, the model view): centred on
/// its bounding box, through its farthest vertex. Radius 0 for a mesh
/// without vertices (centre at the origin).
struct ViewSphere
{
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    double radius = 0.0;
};

/// The ViewSphere of every vertex position of `mesh`.
[[nodiscard]] ViewSphere view_sphere(const mesh::TriangleMesh& mesh);

/// An RGBA image, rows top to bottom.
struct Image
{
    int width = 0;
    int height = 0;
    /// width * height * 4 bytes, RGBA per pixel.
    std::vector<std::uint8_t> rgba{};

    /// The pixel at column x, row y.
    /// \pre 0 <= x < width, 0 <= y < height
    [[nodiscard]] Colour at(int x, int y) const;
};

/// Options of render_thumbnail().
struct ThumbnailOptions
{
    int width = kDefaultThumbnailSize;   ///< pixels, [16, 1024]
    int height = kDefaultThumbnailSize;  ///< pixels, [16, 1024]
    /// Background; transparent by default, so the page's colour shows.
    Colour background{.r = 0, .g = 0, .b = 0, .a = 0};

    /// \throw InvalidOptions naming the field and value out of range
    void validate() const;
};

/// Draws `mesh` from the fixed three-quarter view (orthographic), centred
/// on the centre of its bounding box and scaled so that the smallest sphere
/// about that centre holding every vertex fills kThumbnailFill of the
/// shorter half-edge. Faces are shaded flat, lit from the upper left of the
/// viewer and two-sided (orientation does not matter).
/// \param face_labels [in] empty, or one part label per face (#F): the
///                    face's colour is part_colour(label)
/// \return the image; only the background for a mesh without faces
/// \throw InvalidOptions for bad options or a label array of the wrong size
[[nodiscard]] Image render_thumbnail(const mesh::TriangleMesh& mesh,
                                     std::span<const std::int32_t> face_labels,
                                     const ThumbnailOptions& options = {});

/// Encodes an image as an 8-bit RGBA PNG, in memory.
/// \pre image.rgba.size() == width * height * 4
/// \throw IoError if libpng fails
[[nodiscard]] std::string encode_png(const Image& image);

}  // namespace salient::web
