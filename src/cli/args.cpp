// Common CLI options, execution context, error reporting.
#include "args.h"

#include <cmath>
#include <sstream>

#include <cstdio>
#include <iostream>

#include <opencv2/core/utility.hpp>

#include <sunshift/io/image_io.h>

namespace sunshift::cli {

void add_common_options(CLI::App& cmd, CommonOptions& o) {
    cmd.add_option("--threads", o.exec.threads, "Worker threads, 0 = all cores")
        ->capture_default_str()
        ->check(CLI::Range(0, 1024));
    cmd.add_option("--tile-size", o.exec.tile_size,
                   "Tile edge in pixels of the parallel executor (results do not depend on it)")
        ->capture_default_str()
        ->check(CLI::Range(8, 4096));
    cmd.add_option("--seed", o.exec.seed, "Seed of every random number (dither, noise)")
        ->capture_default_str();
    auto* quiet = cmd.add_flag("-q,--quiet", o.quiet, "Print only errors");
    cmd.add_flag("-v,--verbose", o.verbose, "Print details and progress")->excludes(quiet);
}

Status make_context(const CommonOptions& o, ExecContext& ctx) {
    SUNSHIFT_RETURN_IF_ERROR(validate(o.exec));
    const bool quiet = o.quiet, verbose = o.verbose;
    ctx = ExecContext(o.exec, [quiet, verbose](LogLevel level, const std::string& msg) {
        if (level == LogLevel::warning && !quiet)
            std::fprintf(stderr, "sunshift: warning: %s\n", msg.c_str());
        else if (level != LogLevel::warning && verbose)
            std::fprintf(stderr, "sunshift: %s\n", msg.c_str());
    });
    // The libraries' own pools get the same count: a farm job given 2 threads uses 2, also
    // while OpenCV filters or OpenEXR compresses.
    cv::setNumThreads(ctx.threads());
    io::set_library_threads(ctx.threads());
    return Status::ok();
}

std::string command_line(int argc, char** argv) {
    std::string out;
    for (int i = 0; i < argc; ++i) {
        std::string a = argv[i];
        if (i == 0) a = "sunshift";
        const bool plain = !a.empty() && a.find_first_not_of(
                                             "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                             "0123456789-_=.,/:+@%") == std::string::npos;
        if (!out.empty()) out += ' ';
        if (plain) {
            out += a;
        } else {
            out += '\'';
            for (char c : a) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
            out += '\'';
        }
    }
    return out;
}

int exit_code(StatusCode code) {
    switch (code) {
        case StatusCode::ok: return kExitOk;
        case StatusCode::invalid_argument: return kExitUsage;
        case StatusCode::bad_input:
        case StatusCode::io_error: return kExitBadInput;
        case StatusCode::internal:
        case StatusCode::cancelled: return kExitInternal;  // the CLI never cancels
    }
    return kExitInternal;
}

int report(const Status& status) {
    if (status.is_ok()) return kExitOk;
    std::fprintf(stderr, "sunshift: error: %s\n", status.message().c_str());
    return exit_code(status.code());
}

bool parse_numbers(const std::string& text, int n, double* out) {
    std::stringstream ss(text);
    std::string item;
    int k = 0;
    while (std::getline(ss, item, ',')) {
        if (k >= n) return false;
        try {
            std::size_t used = 0;
            out[k] = std::stod(item, &used);
            if (used != item.size() || !std::isfinite(out[k])) return false;
        } catch (...) {
            return false;
        }
        ++k;
    }
    return k == n;
}

}  // namespace sunshift::cli
