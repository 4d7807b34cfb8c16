// CIE 1931 colour matching (analytic fit) and band-spectrum to Rec.709 conversion.
#include <sunshift/atmosphere/spectrum.h>

#include <cmath>

namespace sunshift::atmosphere {
namespace {

// Piecewise Gaussian of Wyman et al. 2013: width s1 left of the mean, s2 right of it.
double lobe(double x, double mean, double s1, double s2) {
    const double t = (x - mean) / (x < mean ? s1 : s2);
    return std::exp(-0.5 * t * t);
}

// XYZ -> linear Rec.709 (sRGB primaries, D65), IEC 61966-2-1.
constexpr double kXyzToRgb[3][3] = {{3.2404542, -1.5371385, -0.4985314},
                                    {-0.9692660, 1.8760108, 0.0415560},
                                    {0.0556434, -0.2040259, 1.0572252}};

// Maximum luminous efficacy, lm/W: turns W/(m^2 sr) weighted by ybar into cd/m^2.
constexpr double kLuminousEfficacy = 683.0;

// Band integrals of xbar, ybar, zbar (midpoint rule, 0.25 nm steps) times 683 lm/W.
std::array<std::array<double, kBands>, 3> xyz_weights() {
    std::array<std::array<double, kBands>, 3> w{};
    constexpr int kSteps = 120;
    for (int k = 0; k < kBands; ++k) {
        const double a = kFirstBandStartNm + kBandWidthNm * k;
        for (int i = 0; i < kSteps; ++i) {
            const double lambda = a + (i + 0.5) * (kBandWidthNm / kSteps);
            const auto xyz = cie_xyz_bar(lambda);
            for (int c = 0; c < 3; ++c)
                w[std::size_t(c)][std::size_t(k)] +=
                    kLuminousEfficacy * xyz[std::size_t(c)] * (kBandWidthNm / kSteps);
        }
    }
    return w;
}

}  // namespace

std::array<double, 3> cie_xyz_bar(double l) {
    const double x = 1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) -
                     0.065 * lobe(l, 501.1, 20.4, 26.2);
    const double y = 0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1);
    const double z = 1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8);
    return {x, y, z};
}

const std::array<std::array<double, kBands>, 3>& spectrum_to_rgb_weights() {
    static const std::array<std::array<double, kBands>, 3> weights = [] {
        const auto xyz = xyz_weights();
        std::array<std::array<double, kBands>, 3> rgb{};
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < kBands; ++k)
                for (int j = 0; j < 3; ++j)
                    rgb[std::size_t(c)][std::size_t(k)] +=
                        kXyzToRgb[c][j] * xyz[std::size_t(j)][std::size_t(k)];
        return rgb;
    }();
    return weights;
}

std::array<double, 3> spectrum_to_xyz(const Spectrum& s) {
    static const auto w = xyz_weights();
    std::array<double, 3> out{};
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < kBands; ++k)
            out[std::size_t(c)] += w[std::size_t(c)][std::size_t(k)] * s[std::size_t(k)];
    return out;
}

std::array<double, 3> spectrum_to_rgb(const Spectrum& s) {
    const auto& w = spectrum_to_rgb_weights();
    std::array<double, 3> out{};
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < kBands; ++k)
            out[std::size_t(c)] += w[std::size_t(c)][std::size_t(k)] * s[std::size_t(k)];
    return out;
}

}  // namespace sunshift::atmosphere
