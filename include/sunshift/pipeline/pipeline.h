// The sunshift pipeline: entry points that read top to bottom, stage by stage.
//
/// Principles shared by every stage of the library:
///  - Pixels are linear float Rec.709 in memory (ImageF); files are decoded and encoded only
///    at the edges (io/).
///  - Each stage takes its own settings struct by const reference and an ExecContext; there
///    are no globals and no environment variables below the CLI.
///  - Every per-pixel loop runs through parallel_tiles(); the result is bit-identical for any
///    thread count and tile size. Randomness is counter-based (core/rng.h); reductions use
///    deterministic_reduce().
///  - Errors are returned as Status with a one-line message naming the file or setting; the
///    library never prints and never exits.
///  - Outputs are written atomically and carry the version, command line and parameters.
#pragma once

#include <string>

#include <sunshift/core/exec.h>
#include <sunshift/core/status.h>
#include <sunshift/core/timer.h>
#include <sunshift/io/settings.h>
#include <sunshift/post/settings.h>

namespace sunshift::pipeline {

/// Settings of `convert`: decode, expose, encode.
struct ConvertSettings {
    io::ReadSettings read;
    post::ExposureSettings exposure;
    io::WriteSettings write;
};

Status validate(const ConvertSettings& settings);

struct ConvertReport {
    int width = 0;
    int height = 0;
    double applied_ev = 0.0;  ///< total exposure change, stops
    StageTimings timings;
};

/// Read `input` (any format), apply the exposure, write `output` (format from its extension).
/// The output path is checked before the input is decoded.
Status convert(const std::string& input, const std::string& output,
               const ConvertSettings& settings, const ExecContext& ctx,
               ConvertReport* report = nullptr);

}  // namespace sunshift::pipeline
