// Options shared by every sunshift command, and the mapping of Status to exit codes.
//
// This folder is the only code that reads argv (and, later, the environment); it builds the
// settings structs and hands them to the library.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include <sunshift/core/exec.h>
#include <sunshift/core/status.h>

namespace sunshift::cli {

/// Exit codes (README "Exit codes").
enum ExitCode : int {
    kExitOk = 0,
    kExitUsage = 1,
    kExitBadInput = 2,
    kExitInternal = 3,
};

struct CommonOptions {
    ExecSettings exec;
    bool quiet = false;    ///< only errors on stderr
    bool verbose = false;  ///< also progress and details
};

/// --threads, --tile-size, --seed, --quiet, --verbose on `cmd`.
void add_common_options(CLI::App& cmd, CommonOptions& options);

/// Validate the common options and build the execution context (sets OpenCV's thread
/// count to the same number, since OpenCV keeps its own pool).
Status make_context(const CommonOptions& options, ExecContext& ctx);

/// Parse "a,b[,...]" into exactly n numbers; false on anything else.
bool parse_numbers(const std::string& text, int n, double* out);

/// The command line as one shell-quoted string, for output metadata.
std::string command_line(int argc, char** argv);

/// Print "sunshift: error: <message>" on stderr and return the exit code of `status`.
int report(const Status& status);
int exit_code(StatusCode code);

}  // namespace sunshift::cli
