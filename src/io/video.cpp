// Frames to a video file (include/sunshift/io/video.h).
#include <sunshift/io/video.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <unistd.h>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include <sunshift/core/color.h>
#include <sunshift/io/image_io.h>

namespace sunshift::io {

Status encode_video(const std::vector<std::string>& frames, const std::string& output,
                    const VideoSettings& s, const ExecContext& ctx, std::string* codec_used) {
    namespace fs = std::filesystem;
    if (frames.empty()) return Status::invalid_argument("video: no frames to encode");
    if (!(s.fps > 0 && s.fps <= 240)) return Status::invalid_argument("--fps must be in (0, 240]");
    const std::string ext = fs::path(output).extension().string();
    if (ext != ".mp4" && ext != ".mov" && ext != ".mkv" && ext != ".avi")
        return Status::invalid_argument(output + ": a video must be .mp4, .mov, .mkv or .avi");
    if (s.codec != "auto" && s.codec != "h264" && s.codec != "mpeg4")
        return Status::invalid_argument("--codec must be auto, h264 or mpeg4");
    LoadedImage first;
    SUNSHIFT_RETURN_IF_ERROR(read_image(frames.front(), first, {}, ctx));
    const int w = first.rgb.width(), h = first.rgb.height();
    // The container keeps its extension: FFmpeg picks the muxer by it.
    const fs::path target(output);
    const fs::path temp = target.parent_path() / ("." + target.stem().string() + ".tmp-" + std::to_string(::getpid()) + ext);
    cv::VideoWriter writer;
    std::string codec;
    for (const char* c : {"h264", "mpeg4"}) {
        if (s.codec != "auto" && s.codec != c) continue;
        const int fourcc = std::string(c) == "h264" ? cv::VideoWriter::fourcc('a', 'v', 'c', '1')
                                                    : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
        if (writer.open(temp.string(), cv::CAP_FFMPEG, fourcc, s.fps, cv::Size(w, h))) {
            codec = c;
            break;
        }
    }
    if (!writer.isOpened())
        return Status::io_error(output + ": no video encoder (" + s.codec + ") in this OpenCV/FFmpeg build");
    cv::Mat bgr(h, w, CV_8UC3);
    for (std::size_t i = 0; i < frames.size(); ++i) {
        LoadedImage img;
        Status st = i == 0 ? Status::ok() : read_image(frames[i], img, {}, ctx);
        const ImageF& rgb = i == 0 ? first.rgb : img.rgb;
        if (st.is_ok() && (rgb.width() != w || rgb.height() != h))
            st = Status::bad_input(frames[i] + ": " + std::to_string(rgb.width()) + "x" + std::to_string(rgb.height()) +
                                   ", the first frame is " + std::to_string(w) + "x" + std::to_string(h));
        if (!st.is_ok()) {
            writer.release();
            std::error_code ec;
            fs::remove(temp, ec);
            return st;
        }
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const float* p = rgb.pixel(x, y);
                auto* o = bgr.ptr<std::uint8_t>(y) + 3 * x;
                for (int c = 0; c < 3; ++c)
                    o[2 - c] = std::uint8_t(std::lround(255.0 * linear_to_srgb(std::clamp(double(p[c]), 0.0, 1.0))));
            }
        writer.write(bgr);
    }
    writer.release();
    std::error_code ec;
    fs::rename(temp, target, ec);
    if (ec) {
        fs::remove(temp, ec);
        return Status::io_error(output + ": cannot move the finished video into place");
    }
    if (codec_used) *codec_used = codec;
    return Status::ok();
}

}  // namespace sunshift::io
