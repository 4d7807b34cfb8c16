// Frames written while the next one renders (include/sunshift/sequence/frame_writer.h).
#include <sunshift/sequence/frame_writer.h>

#include <sunshift/io/image_io.h>

namespace sunshift::sequence {
namespace {

ExecContext one_thread(const ExecContext& ctx) {
    ExecSettings s = ctx.settings();
    s.threads = 1;
    return ExecContext(s, [ctx](LogLevel level, const std::string& msg) { ctx.log(level, msg); });
}

}  // namespace

FrameWriter::FrameWriter(const ExecContext& ctx) : m_ctx(one_thread(ctx)) {}

FrameWriter::~FrameWriter() {
    if (m_pending.valid()) m_pending.wait();
}

std::optional<WriteOutcome> FrameWriter::wait() {
    if (!m_pending.valid()) return std::nullopt;
    return WriteOutcome{m_frame, m_pending.get()};
}

std::optional<WriteOutcome> FrameWriter::write(int frame, const std::string& path, const ImageF& image,
                                               const io::WriteSettings& settings) {
    std::optional<WriteOutcome> previous = wait();
    m_frame = frame;
    m_pending = std::async(std::launch::async, [this, &image, path, settings] {
        return io::write_image(path, image, nullptr, settings, m_ctx);
    });
    return previous;
}

}  // namespace sunshift::sequence
