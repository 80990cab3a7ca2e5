// SPDX-License-Identifier: GPL-3.0-or-later
// Argument checks shared by the table searches of the retrieval module
// (similarity.cpp, overlap_bound.cpp; never included from outside it).
#pragma once

#include "salient/retrieval/descriptors.h"
#include "salient/retrieval/similarity.h"

namespace salient::retrieval::detail {

/// Checks that `a` and `b` are graph-spread descriptors of one channel and
/// SpreadOptions that fit `tables`.
/// \throw InputError naming `who` and the mismatch.
void check_tables(const CorrespondenceTables& tables, const Descriptor& a,
                  const Descriptor& b, const char* who);

}  // namespace salient::retrieval::detail
