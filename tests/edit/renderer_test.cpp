// The editor's background renderer without a window: frames arrive in order (never a stale one
// after a newer), the preview first and the full frame once the state rests, the next request
// cancels a refine under way, and the full frame is the session's own bit for bit.
#include <catch2/catch.hpp>

#include <chrono>
#include <future>
#include <thread>

#include <sunshift/edit/renderer.h>

#include "atmosphere/atmosphere_fixture.h"
#include "render/render_fixture.h"

using namespace sunshift;
using Clock = std::chrono::steady_clock;

namespace {

std::unique_ptr<edit::Session> palm_session(const ExecContext& ctx) {
    const test::Photo& p = test::palm_island();
    return std::make_unique<edit::Session>(p.img.rgb, p.scene, test::default_luts(), test::cloud_resources(), ctx);
}

// Take frames until one of `generation` at full size arrives (or 120 s pass).
std::vector<edit::DisplayFrame> frames_until(edit::Renderer& r, std::uint64_t generation) {
    std::vector<edit::DisplayFrame> got;
    const auto deadline = Clock::now() + std::chrono::seconds(120);
    while (Clock::now() < deadline) {
        if (auto f = r.take()) {
            got.push_back(std::move(*f));
            if (got.back().generation == generation && got.back().scale == 1) break;
        } else {
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
    }
    return got;
}

}  // namespace

TEST_CASE("edit renderer: in order, preview first, full at rest, same bits as the session", "[edit][renderer]") {
    const ExecContext ctx(ExecSettings{2, 64, 0});
    auto session = palm_session(ctx);
    edit::EditSettings e;
    std::uint64_t last = 0;
    std::vector<edit::DisplayFrame> got;
    {
        edit::Renderer r(*session, edit::RendererSettings{}, ctx);
        CHECK(r.display_width() == session->width());
        // A drag: many states in a row, then the button comes up.
        for (int i = 0; i < 12; ++i) {
            e.set_sun(200 + 20 * i, 100 + 8 * i);
            r.request(e, false);
            if (auto f = r.take()) got.push_back(std::move(*f));
            std::this_thread::sleep_for(std::chrono::milliseconds(8));
        }
        last = r.request(e, true);
        auto rest = frames_until(r, last);
        got.insert(got.end(), rest.begin(), rest.end());
        CHECK(r.last_error().empty());
    }
    REQUIRE(!got.empty());
    for (std::size_t i = 1; i < got.size(); ++i) {
        INFO("frame " << i << ": generation " << got[i].generation << " scale " << got[i].scale << " after "
                      << got[i - 1].generation << " / " << got[i - 1].scale);
        CHECK(got[i].generation >= got[i - 1].generation);
        if (got[i].generation == got[i - 1].generation) CHECK(got[i].scale < got[i - 1].scale);
    }
    CHECK(got.back().generation == last);
    REQUIRE(got.back().scale == 1);
    // A drag's states are previews only: nothing at full size before the rest.
    for (const auto& f : got)
        if (f.generation < last) CHECK(f.scale == session->preview_scale());
    // The full frame on the display is the session's frame, converted.
    auto reference = palm_session(ctx);
    render::Frame full;
    REQUIRE(reference->render(e, 1, ctx, full).is_ok());
    std::vector<std::uint8_t> bgr;
    edit::to_bgr8(full.image, bgr);
    CHECK(bgr == got.back().bgr);
    CHECK(session->counters().plans == 3);  // one per scale (preview, half, full): none per drag state
}

TEST_CASE("edit renderer: the next request cancels the refine under way, run_full gives the full frame", "[edit][renderer][cancel]") {
    const ExecContext ctx(ExecSettings{2, 64, 0});
    auto session = palm_session(ctx);
    edit::EditSettings e;
    e.shadows = e.shafts = true;  // a slower full frame
    {
        edit::Renderer r(*session, edit::RendererSettings{}, ctx);
        for (int attempt = 0; attempt < 6; ++attempt) {
            e.set_sun(300 + 30 * attempt, 150);
            const std::uint64_t g = r.request(e, true);
            // As soon as its preview is on screen, a refine is under way: move again.
            const auto deadline = Clock::now() + std::chrono::seconds(60);
            while (Clock::now() < deadline) {
                auto f = r.take();
                if (f && f->generation == g) break;
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        e.set_sun(420, 120);
        const std::uint64_t g = r.request(e, true);
        frames_until(r, g);
        std::promise<std::vector<std::uint8_t>> done;
        r.run_full(e, [&](const Status& st, const render::Frame& f) {
            std::vector<std::uint8_t> bgr;
            if (st.is_ok()) edit::to_bgr8(f.image, bgr);
            done.set_value(bgr);
        });
        auto fut = done.get_future();
        REQUIRE(fut.wait_for(std::chrono::seconds(120)) == std::future_status::ready);
        const std::vector<std::uint8_t> saved = fut.get();
        auto reference = palm_session(ctx);
        render::Frame full;
        REQUIRE(reference->render(e, 1, ctx, full).is_ok());
        std::vector<std::uint8_t> bgr;
        edit::to_bgr8(full.image, bgr);
        CHECK(saved == bgr);
    }
    INFO("cancelled " << session->counters().cancelled << ", frames " << session->counters().frames);
    CHECK(session->counters().cancelled >= 1);
}

TEST_CASE("edit renderer: a window half the photo's size is final at half size", "[edit][renderer]") {
    const ExecContext ctx(ExecSettings{2, 64, 0});
    auto session = palm_session(ctx);
    edit::RendererSettings rs;
    rs.display_width = session->width() / 2;
    rs.display_height = session->height() / 2;
    edit::Renderer r(*session, rs, ctx);
    CHECK(r.preview_scale() == 4);
    CHECK(r.final_scale() == 2);
    edit::EditSettings e;
    e.set_sun(350, 150);
    const std::uint64_t g = r.request(e, true);
    std::vector<edit::DisplayFrame> got;
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    while (Clock::now() < deadline && (got.empty() || !got.back().final)) {
        if (auto f = r.take()) got.push_back(std::move(*f));
        else std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    REQUIRE(!got.empty());
    CHECK(got.back().generation == g);
    CHECK(got.back().final);
    CHECK(got.back().scale == 2);
    CHECK(got.back().width == rs.display_width);
    CHECK(int(got.back().bgr.size()) == rs.display_width * rs.display_height * 3);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    CHECK(!r.take().has_value());  // nothing at full size follows
}
