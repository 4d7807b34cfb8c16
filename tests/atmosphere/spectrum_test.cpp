// Colour of spectra: the CIE fit integrates like the CIE 1931 tables, and RGB luminance is Y.
#include <catch2/catch.hpp>

#include <sunshift/atmosphere/spectrum.h>

using namespace sunshift::atmosphere;

TEST_CASE("CIE 1931 fit: each colour-matching function integrates to about 106.86 nm",
          "[atmosphere][spectrum]") {
    // CIE 1931 2-degree tables: the integrals of xbar, ybar, zbar over 360-830 nm are
    // 106.865, 106.857 and 106.892 nm (equal-energy white has x = y = 1/3).
    double sx = 0, sy = 0, sz = 0;
    for (double l = 360.0; l < 830.0; l += 0.1) {
        const auto xyz = cie_xyz_bar(l + 0.05);
        sx += xyz[0] * 0.1;
        sy += xyz[1] * 0.1;
        sz += xyz[2] * 0.1;
    }
    CHECK(sx == Approx(106.865).epsilon(0.01));
    CHECK(sy == Approx(106.857).epsilon(0.01));
    CHECK(sz == Approx(106.892).epsilon(0.015));
    // ybar peaks at 555 nm with value 1.
    CHECK(cie_xyz_bar(555.0)[1] == Approx(1.0).epsilon(0.01));
}

TEST_CASE("Rec.709 luminance of the converted spectrum equals Y", "[atmosphere][spectrum]") {
    Spectrum s{};
    for (int k = 0; k < kBands; ++k) s[std::size_t(k)] = float(1.0 + 0.1 * k * (k % 3));
    const auto rgb = spectrum_to_rgb(s);
    const auto xyz = spectrum_to_xyz(s);
    CHECK(0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2] == Approx(xyz[1]).epsilon(1e-4));
    // A flat spectrum of 1 W m^-2 sr^-1 nm^-1 has Y = 683 * 106.86 cd/m^2 over 360-840 nm.
    Spectrum flat;
    flat.fill(1.0f);
    CHECK(spectrum_to_xyz(flat)[1] == Approx(683.0 * 106.857).epsilon(0.01));
    CHECK(band_centre_nm(0) == 375.0);
    CHECK(band_centre_nm(kBands - 1) == 825.0);
}
