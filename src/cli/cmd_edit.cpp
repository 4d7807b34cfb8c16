// `sunshift edit PHOTO|SCENE_DIR`: the interactive editor (paper sections 3 and 8), an OpenCV
// highgui window over the library's edit::Session and edit::Renderer. Everything it shows
// is made by the library; this file only maps mouse, keys and trackbars onto EditSettings,
// shows frames and writes what `s` saves.
//
//   1. A photo: click the sun (n: no sun in view, a: find it automatically); the analysis
//      runs on a thread while the window counts the seconds; the scene bundle is written to
//      OUT/scene and read back, so frames are made from exactly what `sunshift render
//      OUT/scene` reads. A bundle is used as it is.
//   2. Drag the sun: quarter-size previews while the mouse moves; at rest the half- and
//      full-size frames replace it, cancelled at once by the next drag.
//   3. s: the full-size frame to OUT/NAME-NNN.png and the `sunshift render` command that
//      reproduces it (printed, and saved as OUT/NAME-NNN.txt). q or Esc: quit.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <iterator>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/highgui.hpp>

#include <sunshift/analysis/analyze.h>
#include <sunshift/clouds/noise.h>
#include <sunshift/edit/renderer.h>
#include <sunshift/edit/session.h>
#include <sunshift/io/atomic_file.h>
#include <sunshift/io/image_io.h>

#include "analysis_options.h"
#include "args.h"
#include "atmosphere_options.h"
#include "commands.h"

namespace sunshift::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
constexpr const char* kWindow = "sunshift edit";

struct EditOptions {
    CommonOptions common;
    AtmosphereOptions atmosphere;
    AnalysisOptions analysis;
    std::string input, output;
    std::string max_display = "1280x800";
    bool no_refine = false;
    double exit_after = 0.0;  ///< seconds; 0: run until q (scripted runs and tests)
    bool analysis_given = false;
};

// --- The display ----------------------------------------------------------------------------

// Whether an X server answers at $DISPLAY (":N[.S]" through its Unix socket; any other form
// is left to Qt). Qt aborts the process when it cannot connect, so the editor asks first and
// exits with one line instead.
Status check_display() {
    const char* d = std::getenv("DISPLAY");
    const char* wl = std::getenv("WAYLAND_DISPLAY");
    if ((!d || !*d) && (!wl || !*wl))
        return Status::bad_input("sunshift edit needs a display and DISPLAY is not set (sunshift render does the "
                                 "same work without one)");
    if (!d || d[0] != ':') return Status::ok();
    const int n = std::atoi(d + 1);
    const std::string path = "/tmp/.X11-unix/X" + std::to_string(n);
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd < 0) return Status::ok();
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
    const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr);
    ::close(fd);
    if (rc != 0)
        return Status::bad_input(std::string("sunshift edit needs a display and none answers at DISPLAY=") + d +
                                 " (sunshift render does the same work without one)");
    return Status::ok();
}

cv::Mat as_mat(const std::vector<std::uint8_t>& bgr, int w, int h) {
    return cv::Mat(h, w, CV_8UC3, const_cast<std::uint8_t*>(bgr.data())).clone();
}

cv::Mat show_linear(const ImageF& linear, int w, int h) {
    std::vector<std::uint8_t> bgr;
    edit::to_bgr8(edit::resize_area(linear, w, h), bgr);
    return as_mat(bgr, w, h);
}

// --- Saving -----------------------------------------------------------------------------------

// The atmosphere flags the editor was given, for the saved command.
std::vector<std::string> atmosphere_arguments(const AtmosphereOptions& a) {
    std::vector<std::string> v;
    char buf[64];
    if (!a.settings_file.empty()) v.insert(v.end(), {"--atmosphere", fs::absolute(a.settings_file).string()});
    if (a.haze >= 0) {
        std::snprintf(buf, sizeof buf, "%.17g", a.haze);
        v.insert(v.end(), {"--haze", buf});
    }
    if (a.ground_albedo >= 0) {
        std::snprintf(buf, sizeof buf, "%.17g", a.ground_albedo);
        v.insert(v.end(), {"--ground-albedo", buf});
    }
    if (a.orders > 0) v.insert(v.end(), {"--orders", std::to_string(a.orders)});
    if (!a.cache_dir.empty()) v.insert(v.end(), {"--cache-dir", fs::absolute(a.cache_dir).string()});
    if (a.no_cache) v.emplace_back("--no-cache");
    return v;
}

// OUT/STEM-NNN.png for the first NNN not taken.
std::string next_output(const fs::path& dir, const std::string& stem) {
    for (int i = 1;; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "-%03d.png", i);
        const fs::path p = dir / (stem + name);
        if (!fs::exists(p)) return p.string();
    }
}

// --- The window's state -----------------------------------------------------------------------

struct Controls {
    int clouds = 0, coverage = 50, type = 75, sun_size = 100, exposure = 30;
    int shadows = 0, shafts = 0, flare = 0, transfer = 1;

    void to(edit::EditSettings& e) const {
        e.clouds = edit::cloud_modes()[std::size_t(std::clamp(clouds, 0, 5))];
        e.coverage = coverage / 100.0;
        e.cloud_type = type / 100.0;
        e.sun_size = std::max(10, sun_size) / 100.0;
        e.exposure_ev = (exposure - 30) / 10.0;
        e.shadows = shadows != 0;
        e.shafts = shafts != 0;
        e.flare = flare != 0;
        e.transfer = transfer != 0;
    }
};

struct Editor {
    // Phase 1: the sun click.
    enum class Phase { click, analysing, loading, editing } phase = Phase::click;
    bool clicked = false;
    double click_x = 0, click_y = 0;
    // Phase 2.
    edit::EditSettings state;
    Controls controls;
    edit::Renderer* renderer = nullptr;
    bool dragging = false;
    Clock::time_point last_move;
    bool overlay = false;
    int display_w = 0, display_h = 0, photo_w = 0, photo_h = 0;
    bool updating_trackbars = false;

    double to_photo_x(int x) const { return (x + 0.5) * double(photo_w) / double(display_w); }
    double to_photo_y(int y) const { return (y + 0.5) * double(photo_h) / double(display_h); }

    void changed(bool rest) {
        if (!renderer) return;
        controls.to(state);
        renderer->request(state, rest);
    }
};

void on_mouse(int event, int x, int y, int flags, void* user) {
    Editor& ed = *static_cast<Editor*>(user);
    if (ed.phase == Editor::Phase::click) {
        if (event == cv::EVENT_LBUTTONDOWN) {
            ed.clicked = true;
            ed.click_x = ed.to_photo_x(x) - 0.5;
            ed.click_y = ed.to_photo_y(y) - 0.5;
        }
        return;
    }
    if (ed.phase != Editor::Phase::editing) return;
    const bool down = event == cv::EVENT_LBUTTONDOWN;
    const bool drag = event == cv::EVENT_MOUSEMOVE && (flags & cv::EVENT_FLAG_LBUTTON) && ed.dragging;
    if (down || drag) {
        ed.dragging = true;
        ed.last_move = Clock::now();
        ed.state.set_sun(ed.to_photo_x(x), ed.to_photo_y(y));
        ed.changed(false);
    } else if (event == cv::EVENT_LBUTTONUP && ed.dragging) {
        ed.dragging = false;
        ed.state.set_sun(ed.to_photo_x(x), ed.to_photo_y(y));
        ed.changed(true);
    }
}

// A trackbar's value goes to its field of the controls (OpenCV's value pointer is deprecated:
// the callback carries the position).
struct Binding {
    Editor* editor = nullptr;
    int* field = nullptr;
};

void on_trackbar(int pos, void* user) {
    const Binding& b = *static_cast<const Binding*>(user);
    *b.field = pos;
    if (!b.editor->updating_trackbars && b.editor->phase == Editor::Phase::editing) b.editor->changed(true);
}

struct Trackbar {
    const char* name;
    int Controls::*field;
    int max;
};
constexpr Trackbar kTrackbars[] = {
    {"clouds", &Controls::clouds, 5},     {"coverage", &Controls::coverage, 100}, {"type", &Controls::type, 100},
    {"sun size", &Controls::sun_size, 400}, {"exposure", &Controls::exposure, 60}, {"shadows", &Controls::shadows, 1},
    {"shafts", &Controls::shafts, 1},     {"flare", &Controls::flare, 1},         {"transfer", &Controls::transfer, 1},
};

void sync_trackbars(Editor& ed) {
    ed.updating_trackbars = true;
    for (const Trackbar& t : kTrackbars) cv::setTrackbarPos(t.name, kWindow, ed.controls.*t.field);
    ed.updating_trackbars = false;
}

// Names are short: Qt lays the trackbars out in rows under the image.
void add_trackbars(Editor& ed, std::vector<Binding>& bindings) {
    bindings.resize(std::size(kTrackbars));
    for (std::size_t i = 0; i < std::size(kTrackbars); ++i) {
        const Trackbar& t = kTrackbars[i];
        bindings[i] = {&ed, &(ed.controls.*t.field)};
        cv::createTrackbar(t.name, kWindow, nullptr, t.max, on_trackbar, &bindings[i]);
        cv::setTrackbarPos(t.name, kWindow, ed.controls.*t.field);
    }
}

void status(const std::string& text) { cv::displayStatusBar(kWindow, text, 0); }

const char* kHelp = "drag: move the sun | c clouds  h shadows  l shafts  f flare  t transfer  +/- exposure  o overlay  "
                    "s save  q quit";

// --- The command ------------------------------------------------------------------------------

int run_edit(EditOptions& o) {
    ExecContext ctx;
    if (int rc = report(make_context(o.common, ctx))) return rc;
    int max_w = 0, max_h = 0;
    if (std::sscanf(o.max_display.c_str(), "%dx%d", &max_w, &max_h) != 2 || max_w < 64 || max_h < 64)
        return report(Status::invalid_argument("--max-display takes WxH, each at least 64"));
    const bool bundle = fs::is_directory(o.input);
    if (!bundle)
        if (int rc = report(resolve_analysis(o.analysis))) return rc;
    if (bundle && o.analysis_given)
        return report(Status::invalid_argument("analysis options apply to a photo input, not to a scene bundle"));
    if (int rc = report(check_display())) return rc;

    // The photo (or the bundle) first: a bad input fails before any window opens.
    io::LoadedImage photo;
    analysis::Scene scene;
    if (bundle) {
        if (int rc = report(analysis::load_scene(o.input, scene, true, ctx))) return rc;
        if (int rc = report(io::read_image(analysis::resolve_photo_path(o.input, scene), photo, {}, ctx))) return rc;
    } else if (int rc = report(io::read_image(o.input, photo, o.analysis.read, ctx))) {
        return rc;
    }
    const std::string stem = fs::path(bundle ? analysis::resolve_photo_path(o.input, scene) : o.input).stem().string();
    const fs::path out_dir = o.output.empty() ? fs::path(stem + ".sunshift") : fs::path(o.output);
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec) return report(Status::io_error(out_dir.string() + ": cannot create the folder: " + ec.message()));
    const fs::path scene_dir = bundle ? fs::path(o.input) : out_dir / "scene";

    // The atmosphere and the cloud noise load while the user looks for the sun.
    atmosphere::AtmosphereLuts luts;
    render::CloudResources clouds;
    auto resources = std::async(std::launch::async, [&]() -> Status {
        SUNSHIFT_RETURN_IF_ERROR(load_atmosphere(o.atmosphere, true, ctx, luts));
        atmosphere::AtmosphereSettings unused;
        atmosphere::CacheSettings cache;
        SUNSHIFT_RETURN_IF_ERROR(resolve_atmosphere(o.atmosphere, unused, cache));
        clouds::NoiseTextures t;
        SUNSHIFT_RETURN_IF_ERROR(clouds::get_noise(t, clouds::NoiseSettings{}, cache.dir, cache.read, cache.write, ctx));
        clouds.noise = std::make_shared<const clouds::CloudNoise>(t, ctx);
        return Status::ok();
    });

    Editor ed;
    ed.photo_w = photo.rgb.width();
    ed.photo_h = photo.rgb.height();
    const double fit = std::min({1.0, double(max_w) / ed.photo_w, double(max_h) / ed.photo_h});
    ed.display_w = std::max(1, int(std::lround(ed.photo_w * fit)));
    ed.display_h = std::max(1, int(std::lround(ed.photo_h * fit)));

    cv::namedWindow(kWindow, cv::WINDOW_AUTOSIZE | cv::WINDOW_KEEPRATIO | cv::WINDOW_GUI_EXPANDED);
    std::vector<Binding> bindings;
    ed.updating_trackbars = true;
    add_trackbars(ed, bindings);
    ed.updating_trackbars = false;
    cv::setMouseCallback(kWindow, on_mouse, &ed);
    cv::Mat shown = show_linear(photo.rgb, ed.display_w, ed.display_h);
    cv::imshow(kWindow, shown);
    cv::waitKey(1);
    {
        const cv::Rect r = cv::getWindowImageRect(kWindow);
        // For scripts (xdotool) and tests: where the image is, in window coordinates.
        std::printf("edit: window ready, image at %d,%d size %dx%d, display scale %.6f\n", r.x, r.y, r.width,
                    r.height, fit);
        std::fflush(stdout);
    }
    const Clock::time_point started = Clock::now();
    const auto expired = [&] {
        return o.exit_after > 0 && std::chrono::duration<double>(Clock::now() - started).count() > o.exit_after;
    };

    // Phase 1: the sun, and the analysis.
    if (!bundle) {
        analysis::AnalysisSettings as = o.analysis.settings;
        const bool given = !o.analysis.sun.empty() || o.analysis.no_sun;
        for (;;) {
            if (!given) {
                status("Click the sun  |  n: no sun in view  |  a: find it automatically  |  q: quit");
                ed.phase = Editor::Phase::click;
                ed.clicked = false;
                int mode = -1;  // 0 click, 1 none, 2 automatic
                while (mode < 0) {
                    const int key = cv::waitKey(20);
                    if (key == 'q' || key == 27 || expired()) return kExitOk;
                    if (key == 'n') mode = 1;
                    if (key == 'a') mode = 2;
                    if (ed.clicked) mode = 0;
                    if (cv::getWindowProperty(kWindow, cv::WND_PROP_VISIBLE) < 1) return kExitOk;
                }
                as.sun.mode = mode == 0 ? analysis::SunMode::click : mode == 1 ? analysis::SunMode::none
                                                                               : analysis::SunMode::automatic;
                as.sun.click_x = ed.click_x;
                as.sun.click_y = ed.click_y;
            }
            ed.phase = Editor::Phase::analysing;
            auto job = std::async(std::launch::async, [&] {
                return analysis::analyze(photo.rgb, photo.info, as, ctx, scene);
            });
            while (job.wait_for(std::chrono::milliseconds(0)) != std::future_status::ready) {
                char text[96];
                std::snprintf(text, sizeof text, "Analysing the photo (sky, horizon, clouds, depth) ... %.1f s",
                              std::chrono::duration<double>(Clock::now() - started).count());
                status(text);
                cv::waitKey(50);
            }
            const Status st = job.get();
            if (st.is_ok()) break;
            std::fprintf(stderr, "sunshift: %s\n", st.message().c_str());
            if (given) return report(st);
            status("Not a sun there: " + st.message() + "  |  click again, n: no sun, a: automatic");
            cv::waitKey(2500);
        }
        // The bundle, read back: frames come from exactly what `sunshift render` will read.
        status("Writing the scene bundle ...");
        cv::waitKey(1);
        if (int rc = report(analysis::save_scene(scene_dir.string(), scene, photo.rgb, ctx))) return rc;
        if (int rc = report(analysis::load_scene(scene_dir.string(), scene, true, ctx))) return rc;
        io::LoadedImage again;
        if (int rc = report(io::read_image(analysis::resolve_photo_path(scene_dir.string(), scene), again, {}, ctx)))
            return rc;
        photo = std::move(again);
    }
    ed.phase = Editor::Phase::loading;
    while (resources.wait_for(std::chrono::milliseconds(0)) != std::future_status::ready) {
        status("Loading the atmosphere tables and the cloud noise ...");
        cv::waitKey(50);
    }
    if (int rc = report(resources.get())) return rc;

    // Phase 2: editing.
    const cv::Mat overlay = show_linear(analysis::debug_overlay(photo.rgb, scene), ed.display_w, ed.display_h);
    // Declared before the renderer, whose thread may still finish a save while it stops.
    std::mutex save_mutex;
    std::string save_message;  // set on the renderer's thread, shown here
    edit::Session session(std::move(photo.rgb), scene, luts, clouds, ctx);
    edit::RendererSettings rset;
    rset.display_width = ed.display_w;
    rset.display_height = ed.display_h;
    rset.refine = !o.no_refine;
    edit::Renderer renderer(session, rset, ctx);
    ed.renderer = &renderer;
    ed.phase = Editor::Phase::editing;
    ed.changed(true);

    bool saving = false;
    double latency_ms = 0.0, frame_ms = 0.0;
    int shown_scale = 0;
    edit::DisplayFrame last;
    std::string mode_text = "preview";
    const auto describe = [&] {
        const edit::EditSettings& e = ed.state;
        char text[320];
        std::snprintf(text, sizeof text,
                      "%s | frame %.0f ms | drag->screen %.0f ms | sun el %.1f az %.1f | clouds %s%s%s%s%s | %+.1f EV",
                      mode_text.c_str(), frame_ms, latency_ms, last.sun_elevation_deg, last.sun_azimuth_deg,
                      e.clouds.c_str(), e.shadows ? " +shadows" : "", e.shafts ? " +shafts" : "",
                      e.flare ? " +flare" : "", e.transfer ? "" : " no-transfer", e.exposure_ev);
        return std::string(text);
    };
    status(std::string("Drag the sun. ") + kHelp);
    for (;;) {
        if (auto f = renderer.take()) {
            last = std::move(*f);
            shown = as_mat(last.bgr, last.width, last.height);
            if (!ed.overlay) cv::imshow(kWindow, shown);
            cv::waitKey(1);  // paint it now: the latency is to the frame on screen
            const double latency = std::chrono::duration<double, std::milli>(Clock::now() - last.requested).count();
            const bool is_preview = last.scale == session.preview_scale();
            if (is_preview) latency_ms = latency;  // drag to screen: the preview's
            frame_ms = last.render_ms;
            shown_scale = last.scale;
            mode_text = last.final ? (shown_scale == 1 ? "full resolution" : "full quality (the window's size)")
                        : is_preview ? "preview 1/" + std::to_string(shown_scale)
                                     : "refining 1/" + std::to_string(shown_scale);
            status(describe());
            if (!o.common.quiet && o.common.verbose) {
                std::printf("edit: frame %llu scale %d render %.1f ms latency %.1f ms final %d\n",
                            static_cast<unsigned long long>(last.generation), last.scale, last.render_ms, latency,
                            last.final ? 1 : 0);
                std::fflush(stdout);
            }
        }
        {
            std::lock_guard<std::mutex> lock(save_mutex);
            if (!save_message.empty()) {
                status(save_message);
                std::printf("%s\n", save_message.c_str());
                std::fflush(stdout);
                save_message.clear();
                saving = false;
            }
        }
        if (ed.dragging && std::chrono::duration<double, std::milli>(Clock::now() - ed.last_move).count() > 250)
            renderer.rest();  // the mouse rests with the button held
        const int key = cv::waitKey(5);
        if (key == 'q' || key == 27 || expired()) break;
        if (cv::getWindowProperty(kWindow, cv::WND_PROP_VISIBLE) < 1) break;
        Controls& c = ed.controls;
        bool change = true;
        switch (key) {
            case 'c': c.clouds = (c.clouds + 1) % 6; break;
            case 'h': c.shadows ^= 1; break;
            case 'l': c.shafts ^= 1; break;
            case 'f': c.flare ^= 1; break;
            case 't': c.transfer ^= 1; break;
            case '+': case '=': c.exposure = std::min(60, c.exposure + 1); break;
            case '-': c.exposure = std::max(0, c.exposure - 1); break;
            default: change = false;
        }
        if (change) {
            sync_trackbars(ed);
            ed.changed(true);
        }
        if (key == 'o') {
            ed.overlay = !ed.overlay;
            cv::imshow(kWindow, ed.overlay ? overlay : shown);
            status(ed.overlay ? "Analysis overlay: sky blue, clouds white, sun yellow, horizon red (o: back)" : describe());
        }
        if (key == 's' && !saving) {
            saving = true;
            status("Saving the full-resolution frame ...");
            const edit::EditSettings e = ed.state;
            const std::string image = next_output(out_dir, stem);
            std::vector<std::string> argv = {"sunshift", "render", fs::absolute(scene_dir).lexically_normal().string(),
                                             "-o", fs::absolute(image).lexically_normal().string()};
            for (const std::string& a : edit::render_arguments(e)) argv.push_back(a);
            for (const std::string& a : atmosphere_arguments(o.atmosphere)) argv.push_back(a);
            const std::string command = edit::shell_command(argv);
            renderer.run_full(e, [&, image, command](const Status& st, const render::Frame& frame) {
                Status w = st;
                if (w.is_ok()) {
                    io::WriteSettings ws;
                    ws.command_line = command;
                    w = io::write_image(image, frame.image, nullptr, ws, ctx);
                }
                const std::string txt = fs::path(image).replace_extension(".txt").string();
                if (w.is_ok()) w = io::write_text_atomic(txt, command + "\n");
                std::lock_guard<std::mutex> lock(save_mutex);
                save_message = w.is_ok() ? "saved " + image + "; reproduce it with: " + command
                                         : "sunshift: error: " + w.message();
            });
        }
    }
    ed.renderer = nullptr;
    cv::destroyAllWindows();
    const std::string err = renderer.last_error();
    if (!err.empty()) std::fprintf(stderr, "sunshift: last render error: %s\n", err.c_str());
    return kExitOk;
}

}  // namespace

RunFn add_edit_command(CLI::App& app) {
    auto o = std::make_shared<EditOptions>();
    CLI::App* cmd = app.add_subcommand(
        "edit", "Interactive editor: click the sun, drag it across the sky, save the frame and its render command");
    cmd->add_option("input", o->input, "A photo (analysed after the sun click) or a scene bundle folder")->required();
    cmd->add_option("-o,--output", o->output,
                    "Folder for the scene bundle and the saved frames (default: PHOTO_STEM.sunshift)");
    cmd->add_option("--max-display", o->max_display, "Largest window image, WxH (the photo is shown smaller to fit)")
        ->capture_default_str();
    cmd->add_flag("--no-refine", o->no_refine, "Show only the quarter-size preview (no half and full-size refine)");
    cmd->add_option("--exit-after", o->exit_after, "Quit after this many seconds (scripted sessions)");
    add_analysis_options(*cmd, o->analysis);
    add_atmosphere_options(*cmd, o->atmosphere);
    add_common_options(*cmd, o->common);
    return [o, cmd] {
        o->analysis_given = analysis_options_given(*cmd);
        return run_edit(*o);
    };
}

}  // namespace sunshift::cli
