// SPDX-License-Identifier: GPL-3.0-or-later
// Lookup of the embedded files (assets.h); the table itself is generated
// by embed_assets.cmake.
#include "salient/web/assets.h"

namespace salient::web {

const Asset* find_asset(std::string_view path)
{
    if (path == "/")
        path = "/index.html";
    for (const Asset& a : assets())
        if (a.path == path)
            return &a;
    return nullptr;
}

}  // namespace salient::web
