// SPDX-License-Identifier: GPL-3.0-or-later
// Each subcommand registers itself on the root CLI11 app and returns the
// function that runs it once the command line has been parsed.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace salient::cli {

/// Runs a parsed subcommand; returns its exit code (cli/exit_codes.h).
using Runner = std::function<int()>;

Runner add_info_command(CLI::App& root);
Runner add_generate_command(CLI::App& root);
Runner add_demo_command(CLI::App& root);
Runner add_convert_command(CLI::App& root);
Runner add_eval_command(CLI::App& root);
Runner add_decompose_command(CLI::App& root);
Runner add_watermark_command(CLI::App& root);
Runner add_attack_command(CLI::App& root);
Runner add_index_command(CLI::App& root);
Runner add_query_command(CLI::App& root);
/// `serve`: the retrieval web interface (salient/web/server.h).
Runner add_serve_command(CLI::App& root);
/// `eval retrieval`, registered on the `eval` subcommand.
Runner add_eval_retrieval_command(CLI::App& eval);

}  // namespace salient::cli
