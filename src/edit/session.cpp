// The editing session (include/sunshift/edit/session.h): plans per frame scale, made once and
// remade only when a setting they depend on changes; the settings <-> `sunshift render` flags.
#include <sunshift/edit/session.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "imaging/filters.h"

namespace sunshift::edit {
namespace {

int level_index(int scale) { return scale == 1 ? 0 : scale == 2 ? 1 : scale == 4 ? 2 : 3; }

// The shortest %g that parses back to the same double, so the command reads well and still
// reproduces the frame.
std::string number(double v) {
    char buf[40];
    for (int digits = 6; digits <= 17; ++digits) {
        std::snprintf(buf, sizeof buf, "%.*g", digits, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

}  // namespace

void EditSettings::set_sun(double x, double y) {
    // n / 100 is the double nearest the decimal n/100, which %.2f prints and strtod reads back.
    sun_moved = true;
    sun_x = std::round(x * 100.0) / 100.0;
    sun_y = std::round(y * 100.0) / 100.0;
}

const std::vector<std::string>& cloud_modes() {
    static const std::vector<std::string> modes = {"keep", "paper", "remove", "add", "procedural", "off"};
    return modes;
}

render::RelightSettings relight_settings(const EditSettings& e, int scale) {
    // The same assignments cmd_render.cpp makes from the flags render_arguments() writes.
    render::RelightSettings s;
    if (e.sun_moved) {
        s.sun.placement = render::SunPlacement::pixel;
        s.sun.x_px = e.sun_x;
        s.sun.y_px = e.sun_y;
    }
    s.clouds.mode = e.clouds;
    s.clouds.coverage = e.coverage;
    s.clouds.volume.type = e.cloud_type;
    s.sun.size = e.sun_size;
    s.tone_map.exposure_ev = e.exposure_ev;
    s.lighting.shadows = e.shadows;
    s.lighting.shafts = e.shafts;
    s.lighting.flare = e.flare;
    s.transfer.enabled = e.transfer;
    s.quality.scale = scale;
    return s;
}

std::vector<std::string> render_arguments(const EditSettings& e) {
    std::vector<std::string> a;
    if (e.sun_moved) {
        char buf[80];
        std::snprintf(buf, sizeof buf, "%.2f,%.2f", e.sun_x, e.sun_y);
        a.insert(a.end(), {"--sun-to", buf});
    }
    a.insert(a.end(), {"--clouds", e.clouds, "--coverage", number(e.coverage), "--cloud-type", number(e.cloud_type),
                       "--sun-size", number(e.sun_size), "--exposure", number(e.exposure_ev)});
    if (e.shadows) a.emplace_back("--shadows");
    if (e.shafts) a.emplace_back("--shafts");
    if (e.flare) a.emplace_back("--flare");
    if (!e.transfer) a.emplace_back("--no-transfer");
    return a;
}

std::string shell_command(const std::vector<std::string>& argv) {
    std::string out;
    for (const std::string& arg : argv) {
        if (!out.empty()) out += ' ';
        bool plain = !arg.empty();
        for (char c : arg)
            if (!std::isalnum(static_cast<unsigned char>(c)) && std::string_view("-_./,:=+@%").find(c) == std::string_view::npos)
                plain = false;
        if (plain) {
            out += arg;
            continue;
        }
        out += '\'';
        for (char c : arg) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
        out += '\'';
    }
    return out;
}

Session::Session(ImageF photo, analysis::Scene scene, const atmosphere::AtmosphereLuts& luts,
                 render::CloudResources clouds, const ExecContext& ctx)
    : m_photo(std::move(photo)),
      m_scene(std::move(scene)),
      m_sky(std::make_shared<const atmosphere::Sky>(luts)),
      m_clouds(std::move(clouds)) {
    for (int scale : {2, 4, 8}) {
        Level& l = level(scale);
        l.photo = imaging::downsample(m_photo, scale, ctx);
        l.alpha = imaging::downsample(m_scene.sky_alpha, scale, ctx);
    }
}

Session::Level& Session::level(int scale) { return m_levels[level_index(scale)]; }
const Session::Level& Session::level(int scale) const { return m_levels[level_index(scale)]; }

const ImageF& Session::photo_at(int scale) const { return scale == 1 ? m_photo : level(scale).photo; }
const ImageF& Session::alpha_at(int scale) const { return scale == 1 ? m_scene.sky_alpha : level(scale).alpha; }

int Session::preview_scale() const {
    for (int k : {1, 2, 4}) {
        const double px = double((width() + k - 1) / k) * double((height() + k - 1) / k);
        if (px <= 80000.0) return k;
    }
    return 8;
}

Status Session::render(const EditSettings& e, int scale, const ExecContext& ctx, render::Frame& frame,
                       StageTimings* timings) {
    if (scale != 1 && scale != 2 && scale != 4 && scale != 8)
        return Status::invalid_argument("edit: scale must be 1, 2, 4 or 8");
    const render::RelightSettings s = relight_settings(e, scale);
    SUNSHIFT_RETURN_IF_ERROR(render::validate(s));
    Level& l = level(scale);
    if (l.plan.empty() || !render::check_plan(l.plan, s).is_ok()) {
        // Per-photo work: the first time, or when a setting the plan depends on changed.
        render::RelightPlan plan;
        const Status st = render::make_plan(m_photo, m_scene, *m_sky, s, ctx, plan, timings, &m_clouds);
        if (st.code() == StatusCode::cancelled) ++m_counters.cancelled;
        SUNSHIFT_RETURN_IF_ERROR(st);
        ++m_counters.plans;
        l.plan = std::move(plan);
    }
    const Status st = render::relight(l.plan, s, ctx, frame, timings);
    if (st.code() == StatusCode::cancelled) ++m_counters.cancelled;
    SUNSHIFT_RETURN_IF_ERROR(st);
    ++m_counters.frames;
    return Status::ok();
}

}  // namespace sunshift::edit
