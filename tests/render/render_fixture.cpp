// Render test fixture (render_fixture.h).
#include "render/render_fixture.h"

#include <algorithm>
#include <cmath>

#include <catch2/catch.hpp>

#include <sunshift/analysis/analyze.h>
#include <sunshift/atmosphere/sky.h>
#include <sunshift/clouds/noise.h>
#include <sunshift/core/color.h>

#include "atmosphere/atmosphere_fixture.h"
#include "imaging/filters.h"
#include "support/test_env.h"

namespace sunshift::test {

const Photo& palm_island() {
    static const Photo p = [] {
        Photo q;
        REQUIRE(io::read_image(photo("cumulus_sea_palm_island_01.png").string(), q.img).is_ok());
        REQUIRE(analysis::analyze(q.img.rgb, q.img.info, analysis::AnalysisSettings{}, ExecContext(), q.scene).is_ok());
        return q;
    }();
    return p;
}

Photo downsized_photo(const char* name, int factor) {
    Photo q;
    io::LoadedImage full;
    REQUIRE(io::read_image(photo(name).string(), full).is_ok());
    q.img.rgb = imaging::downsample(full.rgb, factor, ExecContext());
    q.img.info = full.info;
    q.img.info.path.clear();
    REQUIRE(analysis::analyze(q.img.rgb, q.img.info, analysis::AnalysisSettings{}, ExecContext(), q.scene).is_ok());
    return q;
}

const render::CloudResources& cloud_resources() {
    static const render::CloudResources r = [] {
        clouds::NoiseTextures t;
        REQUIRE(clouds::generate_noise(t, clouds::NoiseSettings{}, ExecContext()).is_ok());
        render::CloudResources q;
        q.noise = std::make_shared<const clouds::CloudNoise>(t, ExecContext());
        return q;
    }();
    return r;
}

render::Frame render_at(const Photo& p, render::RelightSettings s, const ExecContext& ctx,
                        const render::CloudResources* clouds) {
    const atmosphere::Sky sky(default_luts());
    s.keep_aovs = true;
    render::Frame f;
    REQUIRE(render::relight(p.img.rgb, p.scene, sky, s, ctx, f, nullptr, clouds ? clouds : &cloud_resources()).is_ok());
    return f;
}

render::RelightSettings sun_at(double elevation_deg, double azimuth_deg, const char* clouds_mode) {
    render::RelightSettings s;
    s.sun.placement = render::SunPlacement::angles;
    s.sun.elevation_deg = elevation_deg;
    s.sun.azimuth_deg = azimuth_deg;
    s.clouds.mode = clouds_mode;
    return s;
}

bool same_bits(const ImageF& a, const ImageF& b) {
    return a.width() == b.width() && a.height() == b.height() && a.channels() == b.channels() &&
           std::equal(a.data().begin(), a.data().end(), b.data().begin());
}

namespace {
// Display (sRGB) PSNR over the pixels `keep` selects.
template <class Keep>
double psnr_where(const ImageF& a, const ImageF& b, Keep keep) {
    double se = 0, n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            if (!keep(x, y)) continue;
            for (int c = 0; c < 3; ++c) {
                const double d = linear_to_srgb(std::clamp(double(a.at(x, y, c)), 0.0, 1.0)) -
                                 linear_to_srgb(std::clamp(double(b.at(x, y, c)), 0.0, 1.0));
                se += d * d;
                n += 1;
            }
        }
    return 10.0 * std::log10(1.0 / std::max(se / std::max(n, 1.0), 1e-12));
}
}  // namespace

double psnr(const ImageF& a, const ImageF& b, const ImageF& alpha, bool sky) {
    return psnr_where(a, b, [&](int x, int y) { return (alpha.at(x, y, 0) > 0.5f) == sky; });
}

double psnr(const ImageF& a, const ImageF& b) {
    return psnr_where(a, b, [](int, int) { return true; });
}

}  // namespace sunshift::test
