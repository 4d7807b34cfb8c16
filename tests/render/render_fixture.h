// Photos analysed once and relit, shared by the render tests.
#pragma once

#include <sunshift/analysis/scene.h>
#include <sunshift/io/image_io.h>
#include <sunshift/render/relight.h>

namespace sunshift::test {

struct Photo {
    io::LoadedImage img;
    analysis::Scene scene;
};

/// cumulus_sea_palm_island_01.png (768 x 512), analysed with the default settings, once.
const Photo& palm_island();

/// A shipped photo at 1/factor size per axis (1: as it is), analysed.
Photo downsized_photo(const char* name, int factor = 4);

/// The cloud noise (default settings), generated once for the test process.
const render::CloudResources& cloud_resources();

/// One frame of `p` with the test atmosphere (default LUT sizes), keep_aovs on, the clouds
/// from `clouds` (null: cloud_resources()).
render::Frame render_at(const Photo& p, render::RelightSettings s, const ExecContext& ctx = {},
                        const render::CloudResources* clouds = nullptr);

/// Settings with the new sun at camera-relative elevation and azimuth (degrees) and the cloud mode.
render::RelightSettings sun_at(double elevation_deg, double azimuth_deg, const char* clouds_mode = "keep");

/// The same size and the same bits.
bool same_bits(const ImageF& a, const ImageF& b);

/// PSNR in display (sRGB) values over the pixels where (alpha > 0.5) == sky.
double psnr(const ImageF& a, const ImageF& b, const ImageF& alpha, bool sky);
/// The same over every pixel.
double psnr(const ImageF& a, const ImageF& b);

}  // namespace sunshift::test
