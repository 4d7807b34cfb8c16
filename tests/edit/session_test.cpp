// The editing session (src/edit/): per-photo work done once while the sun moves, the preview
// close to the full frame, cancellation, and the saved command reproducing a frame bit for bit.
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include <sunshift/analysis/scene.h>
#include <sunshift/core/color.h>
#include <sunshift/edit/session.h>
#include <sunshift/io/image_io.h>

#include "atmosphere/atmosphere_fixture.h"
#include "imaging/filters.h"
#include "render/render_fixture.h"
#include "support/test_env.h"

using namespace sunshift;

namespace {

std::unique_ptr<edit::Session> palm_session(const ExecContext& ctx = {}) {
    const test::Photo& p = test::palm_island();
    return std::make_unique<edit::Session>(p.img.rgb, p.scene, test::default_luts(), test::cloud_resources(), ctx);
}

}  // namespace

TEST_CASE("edit session: a new sun reuses the plan, settings it depends on remake it", "[edit][session]") {
    auto s = palm_session();
    edit::EditSettings e;
    render::Frame f;
    e.set_sun(300, 120);
    REQUIRE(s->render(e, 4, ExecContext(), f).is_ok());
    CHECK(f.image.width() == (s->width() + 3) / 4);
    CHECK(s->counters().plans == 1);
    const double el1 = f.sun_elevation_deg;
    // Dragging: new suns, a new exposure, the transfer off: no per-photo work.
    for (int i = 0; i < 4; ++i) {
        e.set_sun(300 + 40 * i, 150 + 50 * i);
        REQUIRE(s->render(e, 4, ExecContext(), f).is_ok());
    }
    CHECK(f.sun_elevation_deg < el1);  // lower on the screen is lower in the sky
    e.exposure_ev = -0.5;
    e.transfer = false;
    e.flare = true;
    REQUIRE(s->render(e, 4, ExecContext(), f).is_ok());
    CHECK(s->counters().plans == 1);
    CHECK(s->counters().frames == 6);
    // Shadows (the original sun's are in the plan) and the cloud mode remake it, once each.
    e.shadows = true;
    REQUIRE(s->render(e, 4, ExecContext(), f).is_ok());
    e.set_sun(500, 100);
    REQUIRE(s->render(e, 4, ExecContext(), f).is_ok());
    CHECK(s->counters().plans == 2);
    e.clouds = "remove";
    REQUIRE(s->render(e, 4, ExecContext(), f).is_ok());
    CHECK(s->counters().plans == 3);
    // Another scale has its own plan.
    REQUIRE(s->render(e, 1, ExecContext(), f).is_ok());
    CHECK(f.image.width() == s->width());
    CHECK(s->counters().plans == 4);
    edit::EditSettings bad = e;
    bad.coverage = 2;
    CHECK(s->render(bad, 4, ExecContext(), f).code() == StatusCode::invalid_argument);
    CHECK(s->render(e, 3, ExecContext(), f).code() == StatusCode::invalid_argument);
}

TEST_CASE("edit session: the preview is close to the full frame, the upsample closer than bilinear", "[edit][session]") {
    auto s = palm_session();
    const ImageF& alpha = s->scene().sky_alpha;
    edit::EditSettings e;
    e.set_sun(420, 170);
    render::Frame full, quarter;
    REQUIRE(s->render(e, 1, ExecContext(), full).is_ok());
    REQUIRE(s->render(e, 4, ExecContext(), quarter).is_ok());
    // At the preview's own size, against the full frame box-downsampled.
    const ImageF full_small = imaging::downsample(full.image, 4, ExecContext());
    const double small_all = test::psnr(quarter.image, full_small);
    // At the display's size: bilinear against the mask-aware, photo-guided upsample.
    const ImageF bilinear = imaging::upsample(quarter.image, s->width(), s->height(), ExecContext());
    ImageF guided;
    edit::upsample_frame(quarter.image, s->photo_at(4), s->alpha_at(4), s->photo(), alpha, ExecContext(), guided);
    const double bil_fg = test::psnr(bilinear, full.image, alpha, false), gui_fg = test::psnr(guided, full.image, alpha, false);
    const double bil_sky = test::psnr(bilinear, full.image, alpha, true), gui_sky = test::psnr(guided, full.image, alpha, true);
    const double bil_all = test::psnr(bilinear, full.image), gui_all = test::psnr(guided, full.image);
    INFO("quarter vs downsampled full " << small_all << " dB; full size: bilinear fg " << bil_fg << " sky " << bil_sky
                                        << " all " << bil_all << ", guided fg " << gui_fg << " sky " << gui_sky
                                        << " all " << gui_all);
    // Measured: 32.1 dB at 1/4 size; at full size bilinear 29.9 dB (foreground 31.2), guided
    // 30.5 dB (foreground 32.5). What is left is the clouds marched at 1/16 of the rays.
    // (Before the sky took in the cumulus blocks the analysis had called ground, those smooth
    // blocks were foreground: 31.4 -> 34.5 dB there.)
    CHECK(small_all > 27.0);
    CHECK(gui_fg > bil_fg + 1.0);    // the foreground's texture is the photo's own
    CHECK(gui_sky > bil_sky - 0.2);  // the sky no worse
    CHECK(gui_all > 27.0);
    WARN("preview PSNR: quarter " << small_all << " dB; upsampled: bilinear " << bil_all << " dB, guided " << gui_all
                                  << " dB (foreground " << bil_fg << " -> " << gui_fg << ")");
}

TEST_CASE("edit session: a cancelled frame says so, and the next frame is whole and the same bits", "[edit][session][cancel]") {
    const ExecContext ctx(ExecSettings{2, 64, 0});
    auto s = palm_session(ctx);
    edit::EditSettings e;
    e.set_sun(380, 140);
    e.shadows = e.shafts = e.flare = true;
    render::Frame reference;
    REQUIRE(s->render(e, 1, ctx, reference).is_ok());
    // Cancelled before it starts: nothing runs.
    {
        const CancelToken token;
        token.cancel();
        render::Frame f;
        CHECK(s->render(e, 1, ctx.with_cancel(token), f).code() == StatusCode::cancelled);
    }
    // Cancelled from another thread while it runs (a drag arriving).
    render::Frame f;
    int cancelled = 0;
    for (int attempt = 0; attempt < 5 && cancelled == 0; ++attempt) {
        const CancelToken token;
        std::thread canceller([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(5 + 10 * attempt));
            token.cancel();
        });
        const Status st = s->render(e, 1, ctx.with_cancel(token), f);
        canceller.join();
        if (st.code() == StatusCode::cancelled) ++cancelled;
        else REQUIRE(st.is_ok());
    }
    CHECK(cancelled == 1);
    CHECK(s->counters().cancelled >= 2);
    // The next, uncancelled frame into the same Frame (its buffers reused) is the reference.
    REQUIRE(s->render(e, 1, ctx, f).is_ok());
    CHECK(test::same_bits(f.image, reference.image));
    // A cancelled plan is not kept: a new plan under a cancelled token fails, the next works.
    e.clouds = "paper";
    const CancelToken token;
    token.cancel();
    CHECK(s->render(e, 4, ctx.with_cancel(token), f).code() == StatusCode::cancelled);
    const auto plans = s->counters().plans;
    REQUIRE(s->render(e, 4, ctx, f).is_ok());
    CHECK(s->counters().plans == plans + 1);
}

TEST_CASE("edit: render_arguments give sunshift render the session's frame bit for bit", "[edit][session][cli]") {
    namespace fs = std::filesystem;
    test::TempDir tmp;
    const test::Photo& p = test::palm_island();
    // The editor works from a saved bundle, as `sunshift render` will.
    analysis::Scene sc = p.scene;
    sc.photo_path = test::photo("cumulus_sea_palm_island_01.png").string();
    REQUIRE(analysis::save_scene((tmp / "scene").string(), sc, ImageF()).is_ok());
    analysis::Scene loaded;
    REQUIRE(analysis::load_scene((tmp / "scene").string(), loaded).is_ok());
    io::LoadedImage photo;
    REQUIRE(io::read_image(analysis::resolve_photo_path((tmp / "scene").string(), loaded), photo).is_ok());
    edit::Session s(photo.rgb, loaded, test::default_luts(), test::cloud_resources(), ExecContext());
    edit::EditSettings e;
    e.set_sun(401.237, 133.5);
    e.coverage = 0.35;
    e.cloud_type = 0.4;
    e.exposure_ev = 0.3;
    e.sun_size = 1.5;
    e.shadows = e.flare = true;
    e.transfer = false;
    render::Frame f;
    REQUIRE(s.render(e, 1, ExecContext(), f).is_ok());
    REQUIRE(io::write_image((tmp / "editor.png").string(), f.image, nullptr, io::WriteSettings{}, ExecContext()).is_ok());

    std::vector<std::string> argv = {"render", (tmp / "scene").string(), "-o", (tmp / "cli.png").string()};
    for (const std::string& a : edit::render_arguments(e)) argv.push_back(a);
    argv.insert(argv.end(), {"--cache-dir", test::output_dir("atmosphere-cache").string(), "--threads", "1"});
    const std::string cmd = edit::shell_command(argv);
    CHECK(cmd.find("--sun-to 401.24,133.50") != std::string::npos);
    const test::RunResult r = test::run_cli(cmd);
    INFO(cmd << "\n" << r.out << r.err);
    REQUIRE(r.exit_code == 0);
    io::LoadedImage a, b;
    REQUIRE(io::read_image((tmp / "editor.png").string(), a).is_ok());
    REQUIRE(io::read_image((tmp / "cli.png").string(), b).is_ok());
    CHECK(test::same_bits(a.rgb, b.rgb));
    CHECK(edit::shell_command({"a b", "it's", "plain-1.5,2"}) == "'a b' 'it'\\''s' plain-1.5,2");
}
