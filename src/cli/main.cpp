// sunshift: the command-line tool. Parses arguments and calls the library; nothing else.
#include <cstdio>
#include <exception>
#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include <sunshift/version.h>

#include "args.h"
#include "commands.h"

int main(int argc, char** argv) {
    using namespace sunshift::cli;
    CLI::App app{"sunshift: move the sun in a landscape photograph and relight it.\n"
                 "Run 'sunshift <command> --help' for the options of a command.",
                 "sunshift"};
    app.set_version_flag("--version", std::string("sunshift ") + sunshift::kVersion +
                                          " (build " + sunshift::kBuildId + ")");
    app.require_subcommand(1, 1);

    const std::string cmdline = command_line(argc, argv);
    std::map<std::string, RunFn> commands;
    commands["info"] = add_info_command(app);
    commands["convert"] = add_convert_command(app, cmdline);
    commands["analyze"] = add_analyze_command(app);
    commands["evaluate"] = add_evaluate_command(app);
    commands["render"] = add_render_command(app, cmdline);
    commands["edit"] = add_edit_command(app);
    commands["passes"] = add_passes_command(app);
    commands["sky"] = add_sky_command(app, cmdline);
    commands["sun"] = add_sun_command(app);
    commands["sequence"] = add_sequence_command(app);
    commands["encode"] = add_encode_command(app);
    commands["precompute"] = add_precompute_command(app);

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "sunshift: error: %s (see 'sunshift --help')\n", e.what());
        return kExitUsage;
    }

    try {
        for (auto* sub : app.get_subcommands()) return commands.at(sub->get_name())();
        return kExitUsage;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sunshift: internal error: %s\n", e.what());
        return kExitInternal;
    } catch (...) {
        std::fprintf(stderr, "sunshift: internal error: unknown exception\n");
        return kExitInternal;
    }
}
