// The cloud volume's density (include/sunshift/clouds/volume.h has the maths).
#include <sunshift/clouds/volume.h>

#include <algorithm>
#include <cmath>

#include "imaging/filters.h"


namespace sunshift::clouds {
namespace {

using detail::clamp01;
inline float unorm(std::uint8_t v) { return float(v) * (1.0f / 255.0f); }


// Map v linearly so that its 2nd and 98th percentiles go to 0 and 1 (clamped); a near
// constant texture (as the tests make) stays as it is.
void stretch_percentiles(std::vector<float, LargeAllocator<float>>& v) {
    std::vector<std::uint32_t> hist(4096, 0);
    for (float x : v) ++hist[std::size_t(std::clamp(x, 0.0f, 1.0f) * 4095.0f)];
    const double total = double(v.size());
    double acc = 0;
    float lo = 0, hi = 1;
    bool got_lo = false;
    for (int b = 0; b < 4096; ++b) {
        acc += hist[std::size_t(b)];
        if (!got_lo && acc >= 0.02 * total) {
            lo = float(b) / 4095.0f;
            got_lo = true;
        }
        if (acc >= 0.98 * total) {
            hi = float(b + 1) / 4095.0f;
            break;
        }
    }
    if (hi - lo <= 1e-2f) return;
    const float scale = 1.0f / (hi - lo);
    for (float& x : v) x = std::clamp((x - lo) * scale, 0.0f, 1.0f);
}

}  // namespace

Status validate(const CloudVolumeSettings& s) {
    auto finite = [](double v) { return std::isfinite(v); };
    if (!(s.base_m >= 0 && s.base_m <= 20000)) return Status::invalid_argument("--cloud-base must be in [0, 20000] m");
    if (!(s.top_m >= s.base_m + 100 && s.top_m <= 30000))
        return Status::invalid_argument("--cloud-top must be at least 100 m above the base and at most 30000 m");
    if (!(s.type >= 0 && s.type <= 1)) return Status::invalid_argument("--cloud-type must be in [0, 1]");
    if (!(s.extinction > 0 && s.extinction <= 1)) return Status::invalid_argument("cloud extinction must be in (0, 1] per m");
    if (!(s.albedo > 0 && s.albedo <= 1)) return Status::invalid_argument("cloud albedo must be in (0, 1]");
    if (!(s.g_forward > -1 && s.g_forward < 1 && s.g_back > -1 && s.g_back < 1))
        return Status::invalid_argument("cloud phase g must be in (-1, 1)");
    if (!(s.forward_weight >= 0 && s.forward_weight <= 1)) return Status::invalid_argument("cloud lobe weight must be in [0, 1]");
    if (s.ms_octaves < 1 || s.ms_octaves > 8) return Status::invalid_argument("cloud multiple-scattering octaves must be in [1, 8]");
    if (!(s.ms_a > 0 && s.ms_a <= 1 && s.ms_b > 0 && s.ms_b <= 1 && s.ms_c > 0 && s.ms_c <= 1))
        return Status::invalid_argument("cloud multiple-scattering a, b, c must be in (0, 1]");
    if (!(s.ambient >= 0 && s.ambient <= 4)) return Status::invalid_argument("cloud ambient must be in [0, 4]");
    if (!(s.diffuse >= 0 && s.diffuse <= 4)) return Status::invalid_argument("cloud diffuse light must be in [0, 4]");
    if (s.steps < 8 || s.steps > 512 || s.steps_horizon < s.steps || s.steps_horizon > 1024)
        return Status::invalid_argument("--cloud-steps must be in [8, 512] (horizon steps >= steps, <= 1024)");
    if (s.light_samples < 1 || s.light_samples > 16) return Status::invalid_argument("cloud light samples must be in [1, 16]");
    for (double v : {s.shape_period_m, s.detail_period_m, s.curl_period_m, s.light_step_m, s.max_distance_m})
        if (!(v > 0 && finite(v))) return Status::invalid_argument("cloud periods, steps and distances must be positive");
    if (!(s.fade_start_m >= 0 && s.fade_end_m > s.fade_start_m)) return Status::invalid_argument("cloud fade must end after it starts");
    if (!(finite(s.wind_x_m) && finite(s.wind_y_m) && finite(s.curl_m) && s.curl_m >= 0 && s.detail_distance_m >= 0))
        return Status::invalid_argument("cloud wind, curl and detail distance must be finite");
    return Status::ok();
}

CloudNoise::CloudNoise(const NoiseTextures& t, const ExecContext& ctx)
    : m_n(t.settings.shape_size), m_m(t.settings.detail_size), m_k(t.settings.curl_size) {
    // Padded copies: texel (i, j, k) of the (n + 1)^3 grid is texel (i mod n, ...) of the texture.
    const int n = m_n, np = n + 1;
    m_shape.resize(std::size_t(np) * np * np);
    // Rows in parallel (imaging::parallel_ranges: one thread when ctx has one).
    imaging::parallel_ranges(np * np, ctx, [&](int r0, int r1) {
        for (int jk = r0; jk < r1; ++jk) {
            const int j = jk % np, k = jk / np;
            const std::uint8_t* src = &t.shape[(std::size_t(k % n) * n + std::size_t(j % n)) * std::size_t(n) * 4];
            float* dst = &m_shape[std::size_t(jk) * std::size_t(np)];
            for (int i = 0; i < np; ++i) {
                const std::uint8_t* s = src + 4 * (i % n);
                const float r = unorm(s[0]);
                const float fbm = 0.625f * unorm(s[1]) + 0.25f * unorm(s[2]) + 0.125f * unorm(s[3]);
                dst[i] = (r + 1.0f - fbm) / (2.0f - fbm);  // remap(R, F - 1, 1, 0, 1)
            }
        }
    });
    // Calibration: b mapped linearly so that its 2nd and 98th percentiles (over the texture)
    // go to 0 and 1 (clamped). Schneider's b lies in about [0.6, 1] (mean 0.83), so the
    // coverage remap b - (1 - c) made a coverage of 0.5 cover nine tenths of the layer;
    // calibrated, b is near uniform and coverage c clouds about c of it (at profile 1).
    stretch_percentiles(m_shape);
    // Mip 1: 2 x 2 x 2 means of the level above (with wrap), padded likewise.
    const int n1 = n / 2, n1p = n1 + 1;
    m_shape1.resize(std::size_t(n1p) * n1p * n1p);
    for (int k = 0; k < n1p; ++k)
        for (int j = 0; j < n1p; ++j)
            for (int i = 0; i < n1p; ++i) {
                float sum = 0.0f;
                for (int dz = 0; dz < 2; ++dz)
                    for (int dy = 0; dy < 2; ++dy)
                        for (int dx = 0; dx < 2; ++dx) {
                            const int x = (2 * i + dx) % n, y = (2 * j + dy) % n, z = (2 * k + dz) % n;
                            sum += m_shape[(std::size_t(z) * np + std::size_t(y)) * np + std::size_t(x)];
                        }
                m_shape1[(std::size_t(k) * n1p + std::size_t(j)) * n1p + std::size_t(i)] = 0.125f * sum;
            }
    const int m = m_m, mp = m + 1;
    m_detail.resize(std::size_t(mp) * mp * mp);
    for (int k = 0; k < mp; ++k)
        for (int j = 0; j < mp; ++j)
            for (int i = 0; i < mp; ++i) {
                const std::uint8_t* s = &t.detail[((std::size_t(k % m) * m + std::size_t(j % m)) * m + std::size_t(i % m)) * 3];
                m_detail[(std::size_t(k) * mp + std::size_t(j)) * mp + std::size_t(i)] =
                    0.625f * unorm(s[0]) + 0.25f * unorm(s[1]) + 0.125f * unorm(s[2]);
            }
    // The detail FBM likewise (its raw spread is about 0.48 +- 0.1: an erosion by it was
    // nearly uniform and left the clouds' edges smooth).
    stretch_percentiles(m_detail);
    const int kk = m_k, kp = kk + 1;
    m_curl.resize(std::size_t(kp) * kp * 3);
    for (int j = 0; j < kp; ++j)
        for (int i = 0; i < kp; ++i) {
            const std::uint8_t* s = &t.curl[(std::size_t(j % kk) * kk + std::size_t(i % kk)) * 3];
            float* d = &m_curl[(std::size_t(j) * kp + std::size_t(i)) * 3];
            d[0] = 2.0f * unorm(s[0]) - 1.0f;
            d[1] = 2.0f * unorm(s[1]) - 1.0f;
            d[2] = unorm(s[2]);
        }
}


void CloudNoise::curl(float u, float v, float out[2]) const {
    int i, j;
    float fx, fy;
    detail::split(u, m_k, i, fx);
    detail::split(v, m_k, j, fy);
    const std::size_t kp = std::size_t(m_k) + 1;
    const float* a = &m_curl[(std::size_t(j) * kp + std::size_t(i)) * 3];
    const float* b = a + 3 * kp;
    for (int c = 0; c < 2; ++c) {
        const float top = a[c] + fx * (a[3 + c] - a[c]), bot = b[c] + fx * (b[3 + c] - b[c]);
        out[c] = top + fy * (bot - top);
    }
}

float CloudNoise::weather(float u, float v) const {
    int i, j;
    float fx, fy;
    detail::split(u, m_k, i, fx);
    detail::split(v, m_k, j, fy);
    const std::size_t kp = std::size_t(m_k) + 1;
    const float* a = &m_curl[(std::size_t(j) * kp + std::size_t(i)) * 3 + 2];
    const float* b = a + 3 * kp;
    const float top = a[0] + fx * (a[3] - a[0]), bot = b[0] + fx * (b[3] - b[0]);
    return top + fy * (bot - top);
}

CloudVolume::CloudVolume(const CloudNoise& noise, const CloudVolumeSettings& s, double planet_radius_m,
                         double camera_altitude_m)
    : m_noise(noise), m_s(s), m_R(planet_radius_m), m_cam_r(planet_radius_m + camera_altitude_m) {
    m_Rf = float(planet_radius_m);
    m_alt = float(camera_altitude_m);
    m_base = float(s.base_m);
    m_top = float(s.top_m);
    m_inv_thickness = 1.0f / (m_top - m_base);
    m_inv_shape = float(1.0 / s.shape_period_m);
    m_inv_detail = float(1.0 / s.detail_period_m);
    m_inv_curl = float(1.0 / s.curl_period_m);
    // Profile anchors at T = 0 (stratus: a thin sheet low in the shell), 0.5 (stratocumulus)
    // and 1 (cumulus: towers that round off near the top), linear in between.
    const float t = float(s.type);
    const auto pick = [t](float a, float b, float c) { return t < 0.5f ? a + 2.0f * t * (b - a) : b + 2.0f * (t - 0.5f) * (c - b); };
    m_rise = pick(0.05f, 0.08f, 0.1f);
    m_fall0 = pick(0.1f, 0.25f, 0.55f);
    m_fall1 = pick(0.22f, 0.45f, 0.95f);
    m_inv_rise = 1.0f / m_rise;
    m_inv_fall = 1.0f / (m_fall1 - m_fall0);
    m_fade0 = float(s.fade_start_m);
    m_inv_fade = float(1.0 / (s.fade_end_m - s.fade_start_m));
}



float CloudVolume::density(const float p[3], float f, float coverage, bool detail) const {
    if (coverage <= 0.0f) return 0.0f;
    const float g = profile(f);
    if (g <= 0.0f) return 0.0f;
    const float h = (f * (m_top - m_base) + m_base);
    const float wx = float(m_s.wind_x_m), wy = float(m_s.wind_y_m);
    const float x = p[0] + wx, y = p[1] + wy;
    float b = m_noise.shape(x * m_inv_shape, y * m_inv_shape, h * m_inv_shape) * g;
    // remap(b, 1 - c, 1, 0, 1) x c = b - (1 - c)
    b -= 1.0f - coverage;
    if (b <= 0.0f) return 0.0f;
    if (detail) {
        float cv[2];
        m_noise.curl(x * m_inv_curl, y * m_inv_curl, cv);
        const float push = float(m_s.curl_m) * (1.0f - clamp01(f));
        const float d = m_noise.detail((x + push * cv[0]) * m_inv_detail, (y + push * cv[1]) * m_inv_detail, h * m_inv_detail);
        const float mix = clamp01(10.0f * f);
        const float e = 0.35f * (d + mix * (1.0f - 2.0f * d));  // mix(D, 1 - D, min(1, 10 f))
        b = (b - e) / (1.0f - e);
        if (b <= 0.0f) return 0.0f;
    }
    return b > 1.0f ? 1.0f : b;
}


namespace {
typedef float v4f __attribute__((vector_size(16)));
typedef int v4i __attribute__((vector_size(16)));
inline v4f load4(const float* p) {
    v4f v;
    __builtin_memcpy(&v, p, sizeof v);
    return v;
}
inline v4f clamp01_4(v4f v) {
    const v4f zero = {0, 0, 0, 0}, one = {1, 1, 1, 1};
    v = v < zero ? zero : v;
    return v > one ? one : v;
}
inline v4f sqrt4(v4f v) {
    v4f r;
    for (int l = 0; l < 4; ++l) r[l] = __builtin_sqrtf(v[l]);
    return r;
}
}  // namespace

void CloudVolume::shell_fraction4(const float* x, const float* y, const float* z, float* out) const {
    const v4f px = load4(x), py = load4(y), zz = load4(z) + m_alt;
    const v4f q = px * px + py * py + zz * (2.0f * m_Rf + zz);
    const v4f h = q / (sqrt4(q + m_Rf * m_Rf) + m_Rf);
    const v4f f = (h - m_base) * m_inv_thickness;
    __builtin_memcpy(out, &f, sizeof f);
}

void CloudVolume::density_coarse4(const float* x, const float* y, const float* z, const float* coverage,
                                  float* out) const {
    v4f f;
    shell_fraction4(x, y, z, reinterpret_cast<float*>(&f));
    const v4f cov = load4(coverage);
    // The profile (zero outside (0, 1)).
    const v4f a = clamp01_4(f * m_inv_rise), b = clamp01_4((f - m_fall0) * m_inv_fall);
    v4f g = a * a * (3.0f - 2.0f * a) * (1.0f - b * b * (3.0f - 2.0f * b));
    const v4f zero = {0, 0, 0, 0}, one = {1, 1, 1, 1};
    g = (f <= zero) | (f >= one) | (cov <= zero) ? zero : g;
    // Texel coordinates of the coarse shape: u - floor(u) in periods, times n.
    const int n = m_noise.coarse_size();
    const v4f h = f * (m_top - m_base) + m_base;
    const v4f u = (load4(x) + float(m_s.wind_x_m)) * m_inv_shape, v = (load4(y) + float(m_s.wind_y_m)) * m_inv_shape,
              w = h * m_inv_shape;
    auto frac_n = [n](v4f c) {
        const v4i ci = __builtin_convertvector(c, v4i);
        v4f fl = __builtin_convertvector(ci, v4f);
        fl = fl > c ? fl - 1.0f : fl;
        return (c - fl) * float(n);
    };
    const v4f su = frac_n(u), sv = frac_n(v), sw = frac_n(w);
    v4i iu = __builtin_convertvector(su, v4i), iv = __builtin_convertvector(sv, v4i), iw = __builtin_convertvector(sw, v4i);
    const v4i nm1 = {n - 1, n - 1, n - 1, n - 1};
    iu = iu > nm1 ? nm1 : iu;
    iv = iv > nm1 ? nm1 : iv;
    iw = iw > nm1 ? nm1 : iw;
    const v4f fx = su - __builtin_convertvector(iu, v4f), fy = sv - __builtin_convertvector(iv, v4f),
              fz = sw - __builtin_convertvector(iw, v4f);
    const int np = n + 1;
    const v4i base = (iw * np + iv) * np + iu;
    const float* t = m_noise.coarse_data();
    const std::size_t row = std::size_t(np), plane = std::size_t(np) * std::size_t(np);
    v4f c00, c10, c01, c11, c00b, c10b, c01b, c11b;
    for (int l = 0; l < 4; ++l) {
        const float* p = t + std::size_t(base[l]);
        c00[l] = p[0];
        c00b[l] = p[1];
        c10[l] = p[row];
        c10b[l] = p[row + 1];
        c01[l] = p[plane];
        c01b[l] = p[plane + 1];
        c11[l] = p[plane + row];
        c11b[l] = p[plane + row + 1];
    }
    const v4f e00 = c00 + fx * (c00b - c00), e10 = c10 + fx * (c10b - c10), e01 = c01 + fx * (c01b - c01),
              e11 = c11 + fx * (c11b - c11);
    const v4f e0 = e00 + fy * (e10 - e00), e1 = e01 + fy * (e11 - e01);
    const v4f shape = e0 + fz * (e1 - e0);
    v4f d = shape * g - (1.0f - cov);
    d = clamp01_4(d);
    d = g <= zero ? zero : d;
    __builtin_memcpy(out, &d, sizeof d);
}

bool CloudVolume::shell_span(const double d[3], double& t0, double& t1) const {
    // Spheres about the centre C; the camera at distance r from C along +z: |O - C| = r,
    // b = (O - C).d = r d_z. A ray hits the ground sphere if b < 0 and b^2 - (r^2 - R^2) >= 0.
    const double r = m_cam_r, b = r * d[2];
    const double ground = b * b - (r * r - m_R * m_R);
    if (b < 0.0 && ground >= 0.0) return false;
    const auto exit_of = [&](double radius) {
        const double c = r * r - radius * radius;  // < 0: the camera is inside
        return -b + std::sqrt(std::max(0.0, b * b - c));
    };
    const double r_in = m_R + m_s.base_m, r_out = m_R + m_s.top_m;
    if (r >= r_out) return false;  // a camera above the clouds: not supported (altitude is a few m)
    t0 = r < r_in ? exit_of(r_in) : 0.0;
    t1 = std::min(exit_of(r_out), m_s.max_distance_m);
    return t1 > t0;
}

float CloudVolume::fade(float t) const {
    const float a = clamp01((t - m_fade0) * m_inv_fade);
    return 1.0f - a * a * (3.0f - 2.0f * a);
}

}  // namespace sunshift::clouds
