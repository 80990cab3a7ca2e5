// SPDX-License-Identifier: GPL-3.0-or-later
// The salient program: parses the command line, runs one subcommand, and
// translates errors into one line on stderr and a documented exit code.
#include <cstdio>
#include <exception>
#include <map>
#include <new>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "cli/exit_codes.h"
#include "salient/core/error.h"

namespace {

int run(int argc, char** argv)
{
    using namespace salient::cli;
    CLI::App app{
        "salient: perceptual analysis of 3-D triangle meshes "
        "(decomposition, retrieval, authentication)",
        "salient"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "salient 0.1.0");

    std::map<const CLI::App*, Runner> runners;
    auto add = [&](Runner (*adder)(CLI::App&)) {
        const std::size_t before = app.get_subcommands({}).size();
        Runner r = adder(app);
        const auto subs = app.get_subcommands({});
        if (subs.size() > before)
        {
            runners[subs.back()] = std::move(r);
        }
    };
    add(&add_info_command);
    add(&add_generate_command);
    add(&add_convert_command);
    add(&add_decompose_command);
    add(&add_eval_command);
    add(&add_watermark_command);
    add(&add_attack_command);
    add(&add_index_command);
    add(&add_query_command);
    add(&add_serve_command);
    add(&add_demo_command);

    try
    {
        app.parse(argc, argv);
    }
    catch (const CLI::Success& e)
    {
        return app.exit(e);  // --help, --version
    }
    catch (const CLI::ParseError& e)
    {
        app.exit(e);
        return kExitUsage;
    }

    for (const CLI::App* sub : app.get_subcommands())
    {
        auto it = runners.find(sub);
        if (it != runners.end())
        {
            return it->second();
        }
    }
    std::fprintf(stderr, "salient: error: no command given\n");
    return kExitUsage;
}

}  // namespace

int main(int argc, char** argv)
{
    using namespace salient::cli;
    try
    {
        return run(argc, argv);
    }
    catch (const salient::InputError& e)
    {
        std::fprintf(stderr, "salient: error: %s\n", e.what());
        return kExitBadInput;
    }
    catch (const salient::InvalidOptions& e)
    {
        std::fprintf(stderr, "salient: error: %s\n", e.what());
        return kExitBadInput;
    }
    catch (const salient::IoError& e)
    {
        std::fprintf(stderr, "salient: error: %s\n", e.what());
        return kExitIo;
    }
    catch (const salient::StoreError& e)
    {
        std::fprintf(stderr, "salient: error: %s\n", e.what());
        return kExitIo;
    }
    catch (const salient::Error& e)
    {
        std::fprintf(stderr, "salient: error: %s\n", e.what());
        return kExitBadInput;
    }
    catch (const std::bad_alloc&)
    {
        std::fprintf(stderr, "salient: error: out of memory\n");
        return kExitIo;
    }
    catch (const std::exception& e)
    {
        std::fprintf(stderr, "salient: internal error: %s\n", e.what());
        return kExitInternal;
    }
}
