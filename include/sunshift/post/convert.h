// The convert pipeline (`sunshift convert`): decode, expose, encode; the post-processing stage
// applied to a photo as it is.
#pragma once

#include <string>

#include <sunshift/core/exec.h>
#include <sunshift/core/status.h>
#include <sunshift/core/timer.h>
#include <sunshift/io/settings.h>
#include <sunshift/post/settings.h>

namespace sunshift::post {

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

}  // namespace sunshift::post
