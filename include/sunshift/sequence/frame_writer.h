// FrameWriter: a sequence's frames written on a thread of their own, one at a time, so that
// frame N is encoded while frame N + 1 renders.
//
// Why: the encoders are serial (PNG's zlib, EXR's per-file work) while the render uses every
// core, so writing in line leaves cores idle for as long as an encode takes (1210 x 907 on 2
// cores: about 230 ms of PNG encoding against 155 ms of rendering a frame). With the write
// overlapped a frame costs about max(render, encode) plus what they take from each other.
//
// Use: render into one of two Frames in turn; write() waits for the write in flight, starts
// this one and returns the previous one's outcome; the image handed to write() must stay
// untouched until the next write() or wait() returns (the other Frame is the one to render
// into meanwhile). A file's bytes never depend on the overlap (io::write_image is
// deterministic; the writer runs it on a one-thread context of its own).
#pragma once

#include <future>
#include <optional>
#include <string>

#include <sunshift/core/exec.h>
#include <sunshift/core/image.h>
#include <sunshift/io/settings.h>

namespace sunshift::sequence {

struct WriteOutcome {
    int frame = 0;   ///< the frame number given to write()
    Status status;   ///< io::write_image's
};

class FrameWriter {
public:
    /// Messages of the writes go to `ctx`'s log.
    explicit FrameWriter(const ExecContext& ctx);
    ~FrameWriter();  ///< waits for a write in flight (its outcome is dropped)
    FrameWriter(const FrameWriter&) = delete;
    FrameWriter& operator=(const FrameWriter&) = delete;

    /// Wait for the write in flight and start writing `image` to `path` (io::write_image:
    /// atomic, format from the extension). Returns the previous write's outcome, if any.
    std::optional<WriteOutcome> write(int frame, const std::string& path, const ImageF& image,
                                      const io::WriteSettings& settings);
    /// Wait for the write in flight; its outcome, if there was one.
    std::optional<WriteOutcome> wait();

private:
    ExecContext m_ctx;
    int m_frame = 0;
    std::future<Status> m_pending;
};

}  // namespace sunshift::sequence
