// Frames to a video file (paper 7.5's time-lapses): OpenCV's videoio through its FFmpeg
// backend (Debian's OpenCV), H.264 when the FFmpeg build has it (Debian's does, libx264),
// else MPEG-4 part 2. The file is written under a temporary name beside the target and
// renamed when complete, like every sunshift output.
#pragma once

#include <string>
#include <vector>

#include <sunshift/core/exec.h>
#include <sunshift/core/status.h>

namespace sunshift::io {

struct VideoSettings {
    double fps = 24.0;      ///< frames per second, (0, 240]
    std::string codec = "auto";  ///< auto (h264, else mpeg4), h264 or mpeg4
};

/// Encode the images `frames` (in order, all of one size; any format io::read_image reads,
/// shown as sRGB) into `output` (.mp4, .mov, .mkv or .avi). `codec_used` receives "h264" or
/// "mpeg4".
Status encode_video(const std::vector<std::string>& frames, const std::string& output,
                    const VideoSettings& settings, const ExecContext& ctx, std::string* codec_used = nullptr);

}  // namespace sunshift::io
