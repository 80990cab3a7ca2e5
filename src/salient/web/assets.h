// SPDX-License-Identifier: GPL-3.0-or-later
// The static files of the retrieval user interface (web/index.html,
// web/app.js, web/style.css), embedded into the library at build time
// (embed_assets.cmake), so that an installed program serves them without
// reading anything but its database.
#pragma once

#include <span>
#include <string_view>

namespace salient::web {

/// One embedded file.
struct Asset
{
    std::string_view path;          ///< URL path, e.g. "/app.js"
    std::string_view content_type;  ///< e.g. "text/javascript; charset=utf-8"
    std::string_view bytes;         ///< the file's content
};

/// Every embedded file, sorted by path.
[[nodiscard]] std::span<const Asset> assets();

/// The file served at URL path `path` ("/" is "/index.html").
/// \return nullptr if there is none (the lookup is by exact name, so no
///         path can reach anything but the embedded files)
[[nodiscard]] const Asset* find_asset(std::string_view path);

}  // namespace salient::web
