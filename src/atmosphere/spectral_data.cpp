// Measured spectral data, 48 values at 10 nm steps from 360 to 830 nm, averaged into the
// 30 nm bands of spectrum.h.
//
// Each value is the average of its source over [l, l + 10) nm, but Bruneton's reference model
// (whose sky we are checked against) reads value i as the sample at l = 360 + 10 i of a
// piecewise-linear spectrum. We read them the same way: a band [a, a + 30) then averages that
// piecewise-linear function, (v(a)/2 + v(a+10) + v(a+20) + v(a+30)/2) / 3 (the last point
// held constant past 830 nm). Reading them as bin averages instead shifts the data by 5 nm,
// which lowered our blue by 2.5 % against the reference (solar irradiance climbs steeply
// from 390 to 440 nm).
//
// Sources (numeric data, the same binned values used by Bruneton's 2017 demo):
//  - solar irradiance: ASTM G-173-03 extraterrestrial spectrum, each value the bin average;
//  - ozone: Serdyuchenko, Gorshelev, Weber, Chehade & Burrows 2014 (University of Bremen
//    reference spectra 2011) at 233 K, bin averages, in m^2.
#include "spectral_data.h"

namespace sunshift::atmosphere::detail {
namespace {

constexpr int kBins = 48;

constexpr double kSolarIrradiance[kBins] = {
    1.11776, 1.14259, 1.01249, 1.14716, 1.72765, 1.73054, 1.6887,  1.61253,
    1.91198, 2.03474, 2.02042, 2.02212, 1.93377, 1.95809, 1.91686, 1.8298,
    1.8685,  1.8931,  1.85149, 1.8504,  1.8341,  1.8345,  1.8147,  1.78158,
    1.7533,  1.6965,  1.68194, 1.64654, 1.6048,  1.52143, 1.55622, 1.5113,
    1.474,   1.4482,  1.41018, 1.36775, 1.34188, 1.31429, 1.28303, 1.26758,
    1.2367,  1.2082,  1.18737, 1.14683, 1.12362, 1.1058,  1.07124, 1.04992};

constexpr double kOzoneCrossSection[kBins] = {
    1.18e-27,  2.182e-28, 2.818e-28, 6.636e-28, 1.527e-27, 2.763e-27, 5.52e-27,  8.451e-27,
    1.582e-26, 2.316e-26, 3.669e-26, 4.924e-26, 7.752e-26, 9.016e-26, 1.48e-25,  1.602e-25,
    2.139e-25, 2.755e-25, 3.091e-25, 3.5e-25,   4.266e-25, 4.672e-25, 4.398e-25, 4.701e-25,
    5.019e-25, 4.305e-25, 3.74e-25,  3.215e-25, 2.662e-25, 2.238e-25, 1.852e-25, 1.473e-25,
    1.209e-25, 9.423e-26, 7.455e-26, 6.566e-26, 5.105e-26, 4.15e-26,  4.228e-26, 3.237e-26,
    2.451e-26, 2.801e-26, 2.534e-26, 1.624e-26, 1.465e-26, 2.078e-26, 1.383e-26, 7.105e-27};

static_assert(kBins == 3 * kBands, "each band spans three 10 nm steps");

Spectrum band_average(const double (&v)[kBins]) {
    Spectrum s{};
    for (int k = 0; k < kBands; ++k) {
        const int i = 3 * k;
        const double end = i + 3 < kBins ? v[i + 3] : v[kBins - 1];
        s[std::size_t(k)] = float((0.5 * v[i] + v[i + 1] + v[i + 2] + 0.5 * end) / 3.0);
    }
    return s;
}

}  // namespace

Spectrum solar_irradiance_bands() { return band_average(kSolarIrradiance); }
Spectrum ozone_cross_section_bands() { return band_average(kOzoneCrossSection); }

}  // namespace sunshift::atmosphere::detail
