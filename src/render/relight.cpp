// relight(): one frame for a new sun, as an ordered list of passes (kPasses below; one file a
// pass in passes/, the buffers they share in frame_state.h). The per-photo work is the plan
// (plan/plan.cpp), made once and reused by every frame of a strip, a sequence or an editing
// session.
//
// Units. The atmosphere renders absolute radiance; the photo is display-referred linear
// light of unknown exposure. The rendered skies are brought to the photo's units by one
// factor e = mean photo sky luminance / mean rendered sky luminance at the ORIGINAL sun, so
// brightness changes between the original and the new sun carry through.
//
// The method pass by pass (each file has the maths): the new sun (sun_placement); the clear
// sky for it (sky_render, 5.1); Reinhard's transfer onto it (transfer, 6.1); the volumetric
// clouds and what becomes of the photo's (clouds, 5.2, 7.2-7.3); the shadow maps at the new
// sun (shadows, 5.3); its disc (sun_disc); the photo's sky relit by the ratio of the
// transferred renders, clouds kept, the photo's glare taken out (sky_layer, eq. 12); light
// shafts on its rows (shafts, 5.3); aerial perspective (aerial); the foreground's gain, per
// pixel under the shadows, and Hunt effect (foreground, eqs. 13-14); the Laplacian blend in a
// compressed domain (blend, 6.3); the HDR frame with the disc and exposure (composite);
// Reinhard 2002 (tone_map, 6.3); the photo's glare around the new sun (glare); the lens flare
// (flare, 7.4); grey stays grey (monochrome).
//
// Timing. Each pass is timed under its name (--timings); a pass may split its time into named
// parts, reported as "pass: part". Layers (--aovs) are what the passes publish.
#include <sunshift/render/relight.h>

#include <cmath>
#include <iterator>

#include "render/frame_state.h"
#include "render/pass.h"
#include "render/passes/passes.h"
#include "render/plan/plan.h"

namespace sunshift::render {
namespace {

// The frame, in order. A pass reads what the plan and the passes above it made.
const Pass* const* pass_list(std::size_t& n) {
    static const Pass* const kPasses[] = {
        &passes::sun_placement(),  // the new sun, its move and visibility
        &passes::sky_render(),     // 5.1   clear sky for the new sun
        &passes::transfer(),       // 6.1   colour transfer onto it
        &passes::clouds(),         // 5.2   volumetric clouds, the photo's relit
        &passes::shadows(),        // 5.3   shadow maps at the new sun
        &passes::sun_disc(),       // 5.1   the new disc
        &passes::sky_layer(),      // 6.1   relit sky C's (rows)
        &passes::shafts(),         // 5.3   light shafts (wraps the sky rows)
        &passes::aerial(),         //       haze at the new sun
        &passes::foreground(),     // 6.2   recoloured foreground C''f (rows)
        &passes::blend(),          // 6.3   Laplacian blend (pulls the rows)
        &passes::composite(),      // 6.3   HDR frame: disc, exposure
        &passes::tone_map(),       // 6.3   Reinhard 2002
        &passes::glare(),          //       the photo's glare at the new sun
        &passes::flare(),          // 7.4   lens flare
        &passes::monochrome(),     //       grey photos stay grey
    };
    n = std::size(kPasses);
    return kPasses;
}

bool member(const std::string& v, std::initializer_list<const char*> options) {
    for (const char* o : options)
        if (v == o) return true;
    return false;
}

}  // namespace

Status validate(const RelightSettings& s) {
    if (!(s.sun.size > 0 && s.sun.size <= 50)) return Status::invalid_argument("--sun-size must be in (0, 50]");
    if (!std::isfinite(s.sun.x_px) || !std::isfinite(s.sun.y_px)) return Status::invalid_argument("--sun-to must be finite");
    if (s.sun.placement == SunPlacement::angles && !(s.sun.elevation_deg >= -90 && s.sun.elevation_deg <= 90))
        return Status::invalid_argument("--sun-elevation must be in [-90, 90]");
    if (!(s.sky.altitude_m >= 0 && s.sky.altitude_m <= 1e5)) return Status::invalid_argument("altitude must be in [0, 1e5] m");
    if (!(s.transfer.scale_deg > 0 && s.transfer.scale_deg <= 180))
        return Status::invalid_argument("--transfer-scale must be in (0, 180] degrees");
    if (!member(s.transfer.shift, {"full", "scaled"}))
        return Status::invalid_argument("--transfer-shift must be full or scaled");
    if (!member(s.foreground.gain, {"irradiance", "sky"}))
        return Status::invalid_argument("--foreground-gain must be irradiance or sky");
    if (!member(s.foreground.hunt_light, {"total", "sun"})) return Status::invalid_argument("hunt_light must be total or sun");
    if (!member(s.foreground.normals, {"hemisphere", "up"}))
        return Status::invalid_argument("--foreground-normals must be hemisphere or up");
    if (!(s.tone_map.adaptation >= 0.0 && s.tone_map.adaptation <= 1.0))
        return Status::invalid_argument("--adaptation must be in [0, 1]");
    if (s.blend.levels < 1 || s.blend.levels > 4)
        return Status::invalid_argument("--blend-levels must be in [1, 4]");
    if (!member(s.tone_map.op, {"reinhard", "reinhard-local", "none"}))
        return Status::invalid_argument("--tonemap must be reinhard, reinhard-local or none");
    if (!std::isfinite(s.tone_map.exposure_ev) || std::fabs(s.tone_map.exposure_ev) > 30)
        return Status::invalid_argument("--exposure must be within +-30 EV");
    if (s.quality.scale != 1 && s.quality.scale != 2 && s.quality.scale != 4 && s.quality.scale != 8)
        return Status::invalid_argument("--scale must be 1 (full), 2 (half) or 4 (quarter); 8 for the editor's previews");
    if (!member(s.clouds.mode, {"keep", "paper", "remove", "add", "procedural", "off"}))
        return Status::invalid_argument("--clouds must be keep, paper, remove, add, procedural or off");
    if (!(s.clouds.coverage >= 0.0 && s.clouds.coverage <= 1.0))
        return Status::invalid_argument("--coverage must be in [0, 1]");
    if (s.clouds.march_scale != 0 && s.clouds.march_scale != 1 && s.clouds.march_scale != 2 && s.clouds.march_scale != 4)
        return Status::invalid_argument("--cloud-scale must be 0 (auto), 1, 2 or 4");
    SUNSHIFT_RETURN_IF_ERROR(clouds::validate(s.clouds.volume));
    SUNSHIFT_RETURN_IF_ERROR(lighting::validate(s.lighting));
    return Status::ok();
}

std::vector<PassDescription> frame_passes() {
    std::size_t n = 0;
    const Pass* const* list = pass_list(n);
    std::vector<PassDescription> out;
    for (std::size_t i = 0; i < n; ++i) {
        const PassInfo& info = list[i]->info();
        PassDescription d;
        d.name = info.name;
        d.paper = info.paper;
        for (const PassInput& in : info.inputs) {
            auto& to = in.varies == Varies::photo ? d.photo_inputs : in.varies == Varies::sun ? d.sun_inputs : d.settings_inputs;
            to.emplace_back(in.name);
        }
        for (std::string_view o : info.outputs) d.outputs.emplace_back(o);
        for (std::string_view l : info.layers) d.layers.emplace_back(l);
        out.push_back(std::move(d));
    }
    return out;
}

Status relight(const ImageF& photo, const analysis::Scene& sc, const atmosphere::Sky& sky,
               const RelightSettings& s, const ExecContext& ctx, Frame& frame, StageTimings* timings,
               const CloudResources* clouds) {
    RelightPlan plan;
    SUNSHIFT_RETURN_IF_ERROR(make_plan(photo, sc, sky, s, ctx, plan, timings, clouds));
    return relight(plan, s, ctx, frame, timings);
}

Status check_plan(const RelightPlan& plan, const RelightSettings& s) {
    if (plan.empty()) return Status::invalid_argument("relight: empty plan");
    return check_plan_settings(plan.data(), s);
}

Status relight(const RelightPlan& plan, const RelightSettings& s, const ExecContext& ctx, Frame& frame,
               StageTimings* timings) {
    SUNSHIFT_RETURN_IF_ERROR(validate(s));
    if (plan.empty()) return Status::invalid_argument("relight: empty plan");
    const RelightPlan::Data& p = plan.data();
    SUNSHIFT_RETURN_IF_ERROR(check_plan_settings(p, s));
    // Start afresh, keeping the previous frame's memory (the blend collapses into the old
    // HDR frame's pixels, the composite writes into the old display frame's).
    FrameBuffers buf = std::move(frame.buffers);
    if (buf.collapse.empty()) buf.collapse.resize(1);
    buf.collapse[0] = std::move(frame.hdr);
    ImageF image = std::move(frame.image);
    frame = Frame{};
    frame.image = std::move(image);

    FrameState f(p, s, ctx, frame, buf, nullptr);
    std::size_t n = 0;
    const Pass* const* list = pass_list(n);
    for (std::size_t i = 0; i < n; ++i) {
        const Pass& pass = *list[i];
        const std::string name(pass.info().name);
        StageTimings parts;
        f.timings = timings ? &parts : nullptr;
        Status st = Status::ok();
        {
            ScopedTimer tm(timings ? &parts : nullptr, name);
            st = pass.run(f);
        }
        if (timings) {
            // The pass's own row is its time less its parts; the parts follow it.
            double whole = 0.0, in_parts = 0.0;
            for (const auto& [stage, ms] : parts.entries()) (stage == name ? whole : in_parts) += ms;
            timings->add(name, whole - in_parts);
            for (const auto& [stage, ms] : parts.entries())
                if (stage != name) timings->add(name + ": " + stage, ms);
        }
        if (!st.is_ok()) return st;
        // A cancelled pass skipped tiles: the frame is incomplete and stops here.
        if (ctx.cancelled()) {
            frame.buffers = std::move(buf);  // (their memory, for the next frame)
            return Status::cancelled("relight: cancelled after " + name);
        }
    }
    if (f.shadow1) buf.shadow_storage = f.shadow1->release_storage();  // the next frame's map
    frame.buffers = std::move(buf);
    return Status::ok();
}

}  // namespace sunshift::render
