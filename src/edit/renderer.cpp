// The editor's background renderer (include/sunshift/edit/renderer.h).
//
// One thread owns the session's rendering. Its loop, under the mutex, picks the most useful
// work for the newest generation: a queued full-resolution job (save), else the preview if
// that generation has none yet, else (when the state rests) the half- then the full-size
// refine. Previews are not cancellable: one takes 13-32 ms on two cores, and cancelling the
// plan a slider change is remaking would let a steady drag starve it. Refines run under a
// CancelToken that request() cancels.
#include <sunshift/edit/renderer.h>

#include <algorithm>
#include <array>
#include <cmath>

#include <sunshift/core/color.h>

#include "edit/srgb8.h"
#include "imaging/filters.h"

namespace sunshift::edit {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

void to_bgr8(const ImageF& linear, std::vector<std::uint8_t>& out, const ExecContext& ctx) {
    const int w = linear.width(), h = linear.height(), n = linear.channels();
    out.resize(std::size_t(w) * std::size_t(h) * 3);
    imaging::parallel_ranges(h, ctx, [&](int y0, int y1) {
        std::vector<float> grey(n == 1 ? std::size_t(w) * 3 : 0);
        for (int y = y0; y < y1; ++y) {
            const float* row = linear.row(y);
            if (n == 1) {
                for (int x = 0; x < w; ++x) grey[3 * std::size_t(x)] = grey[3 * std::size_t(x) + 1] = grey[3 * std::size_t(x) + 2] = row[x];
                row = grey.data();
            }
            srgb8_row(row, w, out.data() + std::size_t(y) * std::size_t(w) * 3);
        }
    });
}

Renderer::Renderer(Session& session, const RendererSettings& settings, const ExecContext& ctx)
    : m_session(session), m_settings(settings), m_ctx(ctx) {
    m_width = settings.display_width > 0 ? settings.display_width : session.width();
    m_height = settings.display_height > 0 ? settings.display_height : session.height();
    m_display_photo = resize_area(session.photo(), m_width, m_height);
    m_display_alpha = resize_area(session.scene().sky_alpha, m_width, m_height);
    m_preview_scale = session.preview_scale();
    // The final scale: the largest k whose frame covers the display; refines from the preview
    // to it, with a half-size step between a 1/4 (or smaller) preview and a full frame.
    m_final_scale = 1;
    for (int k : {2, 4, 8})
        if (k <= m_preview_scale && (session.width() + k - 1) / k >= m_width && (session.height() + k - 1) / k >= m_height)
            m_final_scale = k;
    if (m_final_scale < m_preview_scale) {
        if (m_final_scale == 1 && m_preview_scale >= 4) m_refines.push_back(2);
        m_refines.push_back(m_final_scale);
    }
    m_thread = std::thread([this] { loop(); });
}

Renderer::~Renderer() {
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_stop = true;
        if (m_running) m_running->cancel();
    }
    m_wake.notify_all();
    m_thread.join();
}

std::uint64_t Renderer::request(const EditSettings& e, bool rest) {
    std::uint64_t g;
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        g = ++m_generation;
        m_state = e;
        m_rest = rest;
        m_requested = Clock::now();
        if (m_running) m_running->cancel();  // the refine of an older state: stop it now
    }
    m_wake.notify_all();
    return g;
}

void Renderer::rest() {
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_rest = true;
    }
    m_wake.notify_all();
}

std::optional<DisplayFrame> Renderer::take() {
    std::lock_guard<std::mutex> lock(m_mutex);
    std::optional<DisplayFrame> f = std::move(m_ready);
    m_ready.reset();
    return f;
}

void Renderer::run_full(const EditSettings& e, std::function<void(const Status&, const render::Frame&)> done) {
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        m_jobs.emplace_back(e, std::move(done));
        if (m_running) m_running->cancel();
    }
    m_wake.notify_all();
}

std::uint64_t Renderer::generation() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_generation;
}

std::string Renderer::last_error() const {
    std::lock_guard<std::mutex> lock(m_mutex);
    return m_error;
}

bool Renderer::publish(std::uint64_t generation, int scale, bool final, const render::Frame& frame, double ms,
                       Clock::time_point requested) {
    const Clock::time_point t0 = Clock::now();
    DisplayFrame d;
    d.generation = generation;
    d.scale = scale;
    d.final = final;
    d.width = m_width;
    d.height = m_height;
    d.requested = requested;
    d.sun_elevation_deg = frame.sun_elevation_deg;
    d.sun_azimuth_deg = frame.sun_azimuth_deg;
    d.sun_visible = frame.sun_visible;
    if (frame.image.width() == m_width && frame.image.height() == m_height) {
        to_bgr8(frame.image, d.bgr, m_ctx);
    } else if (frame.image.width() < m_width) {
        upsample_frame_bgr8(frame.image, m_session.photo_at(scale), m_session.alpha_at(scale), m_display_photo,
                            m_display_alpha, m_ctx, d.bgr);
    } else {
        to_bgr8(resize_area(frame.image, m_width, m_height), d.bgr, m_ctx);
    }
    d.render_ms = ms + ms_since(t0);
    std::lock_guard<std::mutex> lock(m_mutex);
    if (generation != m_generation) return false;  // a newer state was asked for meanwhile
    m_ready = std::move(d);
    return true;
}

void Renderer::loop() {
    render::Frame frames[4];  // per scale: each keeps its buffers from frame to frame
    for (;;) {
        std::unique_lock<std::mutex> lock(m_mutex);
        m_wake.wait(lock, [&] {
            return m_stop || !m_jobs.empty() || m_preview_done < m_generation ||
                   (m_settings.refine && m_rest && m_refined < m_refines.size());
        });
        if (m_stop) return;
        if (!m_jobs.empty()) {
            auto job = std::move(m_jobs.front());
            m_jobs.erase(m_jobs.begin());
            lock.unlock();
            render::Frame full;
            const Status st = m_session.render(job.first, 1, m_ctx, full);
            job.second(st, full);
            continue;
        }
        const std::uint64_t g = m_generation;
        const EditSettings e = m_state;
        const Clock::time_point requested = m_requested;
        const bool preview = m_preview_done < g;
        const int scale = preview ? m_preview_scale : m_refines[m_refined];
        ExecContext ctx = m_ctx;
        if (!preview) {
            m_running.emplace();
            ctx = m_ctx.with_cancel(*m_running);
        }
        lock.unlock();

        const Clock::time_point t0 = Clock::now();
        render::Frame& frame = frames[scale == 1 ? 0 : scale == 2 ? 1 : scale == 4 ? 2 : 3];
        const Status st = m_session.render(e, scale, ctx, frame);
        const double ms = ms_since(t0);
        // Final: nothing sharper follows for this state (no refine, or its last step).
        const bool final = preview ? (m_refines.empty() || !m_settings.refine) : m_refined + 1 == m_refines.size();
        if (st.is_ok()) publish(g, scale, final, frame, ms, requested);

        lock.lock();
        m_running.reset();
        if (preview) {
            m_preview_done = g;
            m_refined = 0;
        } else if (st.is_ok() && m_preview_done == g) {
            ++m_refined;
        }
        if (!st.is_ok() && st.code() != StatusCode::cancelled) {
            m_error = st.message();
            if (m_preview_done == g) m_refined = m_refines.size();  // do not retry a failing state
        }
    }
}

}  // namespace sunshift::edit
