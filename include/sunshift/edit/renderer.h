// The editor's background renderer: a thread that turns the newest requested state of an
// editing Session into frames for the display, quickest first.
//
// Every request (a drag of the sun, a slider) gets the next generation number and cancels the
// refine under way (TBB task cancellation through a CancelToken). For the newest generation
// the thread renders the quarter-size preview, upsamples it to the display (upsample_frame)
// and publishes it; then, once the state rests (request(..., true) or rest()), it refines at
// half and at full size, each cancelled at once by the next request. A frame is published
// only while its generation is still the newest, so a stale frame never follows a newer one:
// take() hands out generations (and, within one, scales) in increasing order.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <sunshift/edit/session.h>

namespace sunshift::edit {

/// A frame ready for the display.
struct DisplayFrame {
    std::uint64_t generation = 0;
    int scale = 4;                    ///< the preview's (4 or 8), 2 half, 1 full resolution
    bool final = false;               ///< the last refine: nothing sharper will come for this state
    int width = 0, height = 0;        ///< the display's size
    std::vector<std::uint8_t> bgr;    ///< 8-bit sRGB, interleaved B, G, R, rows top down
    double render_ms = 0.0;           ///< relight + upsample + conversion
    std::chrono::steady_clock::time_point requested;  ///< when its request arrived
    double sun_elevation_deg = 0.0, sun_azimuth_deg = 0.0;
    double sun_visible = 0.0;
};

struct RendererSettings {
    int display_width = 0, display_height = 0;  ///< 0: the photo's size
    bool refine = true;  ///< after the preview, half and full resolution once the state rests
};

class Renderer {
public:
    /// Start the thread. `session` must outlive the renderer and is used only by its thread
    /// while the renderer lives (save() runs there too).
    Renderer(Session& session, const RendererSettings& settings, const ExecContext& ctx);
    ~Renderer();  ///< cancels, stops and joins the thread
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    /// A new state; `rest`: it will not change soon (refine it). Returns its generation.
    std::uint64_t request(const EditSettings& e, bool rest);
    /// The newest state rests now: refine it (no new generation).
    void rest();
    /// The newest frame published since the last take(), if any.
    std::optional<DisplayFrame> take();

    /// Render `e` at full resolution on the renderer's thread (after what it is doing; a
    /// refine under way is cancelled) and call `done` there with the frame or the error.
    void run_full(const EditSettings& e, std::function<void(const Status&, const render::Frame&)> done);

    /// Generations requested and frames published so far, and the last error of a render.
    std::uint64_t generation() const;
    std::string last_error() const;

    int display_width() const { return m_width; }
    int display_height() const { return m_height; }
    /// The scale of the preview and of the last refine (see the file comment).
    int preview_scale() const { return m_preview_scale; }
    int final_scale() const { return m_final_scale; }

private:
    void loop();
    bool publish(std::uint64_t generation, int scale, bool final, const render::Frame& frame, double ms,
                 std::chrono::steady_clock::time_point requested);

    Session& m_session;
    RendererSettings m_settings;
    ExecContext m_ctx;
    int m_width = 0, m_height = 0;
    ImageF m_display_photo, m_display_alpha;

    mutable std::mutex m_mutex;
    std::condition_variable m_wake;
    bool m_stop = false;
    std::uint64_t m_generation = 0;  ///< newest requested
    EditSettings m_state;
    bool m_rest = false;
    std::chrono::steady_clock::time_point m_requested;
    std::uint64_t m_preview_done = 0;  ///< newest generation whose preview ran
    std::size_t m_refined = 0;         ///< of m_preview_done: refine steps done
    int m_preview_scale = 4, m_final_scale = 1;
    std::vector<int> m_refines;        ///< the refine steps' scales, coarse to fine
    std::optional<CancelToken> m_running;  ///< token of the render under way, if any
    std::vector<std::pair<EditSettings, std::function<void(const Status&, const render::Frame&)>>> m_jobs;
    std::optional<DisplayFrame> m_ready;
    std::string m_error;
    std::thread m_thread;  // last: started when everything else is ready
};

/// Linear [0, 1] RGB to 8-bit sRGB BGR (the display's byte order), rows top down.
void to_bgr8(const ImageF& linear, std::vector<std::uint8_t>& out, const ExecContext& ctx = {});

}  // namespace sunshift::edit
