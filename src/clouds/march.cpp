// The cloud ray march (include/sunshift/clouds/march.h has the method).
#include <sunshift/clouds/march.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include <sunshift/core/fast_math.h>

namespace sunshift::clouds {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kLog2e = 1.44269504f;

inline float fexp(float x) { return fast_exp2(x * kLog2e); }
using detail::clamp01;

// Fixed off-axis pushes of the light cone: unit vectors spread over the sphere (a spherical
// Fibonacci set), the same for every sample so that the shadow is smooth, not noisy.
struct Cone {
    float v[16][3];
    Cone() {
        for (int k = 0; k < 16; ++k) {
            const float z = 1.0f - (2.0f * float(k) + 1.0f) / 16.0f;
            const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
            const float a = 2.39996323f * float(k);  // the golden angle
            v[k][0] = r * std::cos(a);
            v[k][1] = r * std::sin(a);
            v[k][2] = z;
        }
    }
};
const Cone kCone;

// Bilinear lookup of a 1-channel map at continuous pixel coordinates, clamped to its edge.
inline float bilinear_clamped(const ImageF& m, float px, float py) {
    const int w = m.width(), h = m.height();
    const float fx = std::clamp(px - 0.5f, 0.0f, float(w - 1)), fy = std::clamp(py - 0.5f, 0.0f, float(h - 1));
    const int x0 = std::min(int(fx), std::max(0, w - 2)), y0 = std::min(int(fy), std::max(0, h - 2));
    const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
    const float tx = fx - float(x0), ty = fy - float(y0);
    const float* r0 = m.row(y0);
    const float* r1 = m.row(y1);
    const float a = r0[x0] + tx * (r0[x1] - r0[x0]), b = r1[x0] + tx * (r1[x1] - r1[x0]);
    return a + ty * (b - a);
}

}  // namespace

float henyey_greenstein(float c, float g) {
    const float g2 = g * g, d = 1.0f + g2 - 2.0f * g * c;
    return (1.0f - g2) / (4.0f * kPi * d * std::sqrt(d));
}

CloudLight::CloudLight(const atmosphere::Sky& sky, const CloudVolumeSettings& s, const glm::dvec3& sun, double scale,
                       const ExecContext&)
    : m_base(float(s.base_m)), m_top(float(s.top_m)) {
    m_sun[0] = float(sun.x);
    m_sun[1] = float(sun.y);
    m_sun[2] = float(sun.z);
    const double R = sky.luts().model.bottom_radius;
    // Any point whose zenith makes mu_s with the sun: the sky is spherically symmetric.
    const glm::dvec3 s_dir = glm::normalize(sun);
    const glm::dvec3 other = std::fabs(s_dir.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
    const glm::dvec3 perp = glm::normalize(glm::cross(s_dir, other));
    m_table.resize(std::size_t(kHeights) * kMu * 6);
    for (int i = 0; i < kHeights; ++i) {
        const double h = s.base_m + (s.top_m - s.base_m) * i / (kHeights - 1);
        for (int j = 0; j < kMu; ++j) {
            const double mu = kMuMin + (1.0 - kMuMin) * j / (kMu - 1);
            const glm::dvec3 up = mu * s_dir + std::sqrt(std::max(0.0, 1.0 - mu * mu)) * perp;
            const glm::dvec3 point = (R + h) * up;
            atmosphere::Rgb e_sun, e_sky, e_sun_up, e_sky_up;
            sky.sun_and_sky_irradiance(point, s_dir, s_dir, e_sun, e_sky);
            sky.sun_and_sky_irradiance(point, up, s_dir, e_sun_up, e_sky_up);
            float* o = &m_table[(std::size_t(i) * kMu + std::size_t(j)) * 6];
            for (int c = 0; c < 3; ++c) {
                o[c] = float(scale * e_sun[c]);
                o[3 + c] = float(scale * e_sky_up[c]);
            }
        }
    }
}

void CloudLight::at(float h, float mu, float sun[3], float sky[3]) const {
    const float fh = clamp01((h - m_base) / (m_top - m_base)) * float(kHeights - 1);
    const float fm = clamp01((mu - kMuMin) / (1.0f - kMuMin)) * float(kMu - 1);
    const int i = std::min(int(fh), kHeights - 2), j = std::min(int(fm), kMu - 2);
    const float ti = fh - float(i), tj = fm - float(j);
    const float* a = &m_table[(std::size_t(i) * kMu + std::size_t(j)) * 6];
    const float* b = a + std::size_t(kMu) * 6;
    for (int c = 0; c < 6; ++c) {
        const float lo = a[c] + tj * (a[6 + c] - a[c]), hi = b[c] + tj * (b[6 + c] - b[c]);
        (c < 3 ? sun[c] : sky[c - 3]) = lo + ti * (hi - lo);
    }
}

CoverageField::CoverageField(const ImageF& map, const CameraSettings& cs, int w, int h) : m_map(&map) {
    const PinholeCamera cam(cs, w, h);
    for (int c = 0; c < 3; ++c) {
        m_fwd[c] = float(cam.forward()[c]);
        m_right[c] = float(cam.right()[c]);
        m_up[c] = float(cam.up()[c]);
    }
    // project(): px = (x / (tan_v aspect) + 1) w / 2, py = (1 - y / tan_v) h / 2, then to map pixels.
    const double tan_v = std::tan(0.5 * cs.vfov_deg * 3.14159265358979323846 / 180.0);
    const double aspect = double(w) / h;
    const double mx = double(map.width()) / w, my = double(map.height()) / h;
    m_kx = float(0.5 * w / (tan_v * aspect) * mx);
    m_sx = float(0.5 * w * mx);
    m_ky = float(-0.5 * h / tan_v * my);
    m_sy = float(0.5 * h * my);
}

CoverageField::CoverageField(const CloudNoise& noise, const CloudVolumeSettings& s, double coverage)
    : m_noise(&noise), m_coverage(float(coverage)), m_inv_period(float(1.0 / s.curl_period_m)),
      m_wind_x(float(s.wind_x_m)), m_wind_y(float(s.wind_y_m)) {}

float CoverageField::at(const float p[3]) const {
    if (m_constant) return m_coverage;
    if (m_noise) {
        const float n = m_noise->weather((p[0] + m_wind_x) * m_inv_period, (p[1] + m_wind_y) * m_inv_period);
        return clamp01(m_coverage + 1.6f * (n - 0.5f));
    }
    const float z = p[0] * m_fwd[0] + p[1] * m_fwd[1] + p[2] * m_fwd[2];
    const ImageF& m = *m_map;
    float px, py;
    if (z <= 1e-3f) {
        if (m_outside >= 0.0f) return m_outside;
        px = 0.5f * float(m.width());
        py = 0.0f;  // behind the camera: the top of the frame's sky
    } else {
        const float inv = 1.0f / z;
        px = m_sx + m_kx * (p[0] * m_right[0] + p[1] * m_right[1] + p[2] * m_right[2]) * inv;
        py = m_sy + m_ky * (p[0] * m_up[0] + p[1] * m_up[1] + p[2] * m_up[2]) * inv;
        if (m_outside >= 0.0f && (px < 0.0f || py < 0.0f || px > float(m.width()) || py > float(m.height())))
            return m_outside;
    }
    return bilinear_clamped(m, px, py);
}

void CoverageField::at4(const float* x, const float* y, const float* z, float* out) const {
    if (m_constant || m_noise || m_outside >= 0.0f) {
        for (int l = 0; l < 4; ++l) {
            const float p[3] = {x[l], y[l], z[l]};
            out[l] = at(p);
        }
        return;
    }
    // The projection four lanes at a time, the bilinear taps per lane.
    float px[4], py[4];
    for (int l = 0; l < 4; ++l) {
        const float zc = x[l] * m_fwd[0] + y[l] * m_fwd[1] + z[l] * m_fwd[2];
        const float inv = 1.0f / (zc > 1e-3f ? zc : 1.0f);
        px[l] = zc > 1e-3f ? m_sx + m_kx * (x[l] * m_right[0] + y[l] * m_right[1] + z[l] * m_right[2]) * inv
                           : 0.5f * float(m_map->width());
        py[l] = zc > 1e-3f ? m_sy + m_ky * (x[l] * m_up[0] + y[l] * m_up[1] + z[l] * m_up[2]) * inv : 0.0f;
    }
    for (int l = 0; l < 4; ++l) out[l] = bilinear_clamped(*m_map, px[l], py[l]);
}

void march(const MarchInput& in, const double dir_d[3], float view_coverage, float jitter, MarchResult& out) {
    out = MarchResult{};
    const CloudVolume& vol = *in.volume;
    const CloudVolumeSettings& s = vol.settings();
    double t0d, t1d;
    if (!vol.shell_span(dir_d, t0d, t1d)) return;
    const float dir[3] = {float(dir_d[0]), float(dir_d[1]), float(dir_d[2])};
    const float t0 = float(t0d), t1 = float(t1d);
    // More steps toward the horizon: n = steps at 30 degrees up and above, steps_horizon at 0.
    const float up = clamp01(dir[2] / 0.5f);
    const int n = int(float(s.steps) + (1.0f - up) * float(s.steps_horizon - s.steps) + 0.5f);
    const float ds = (t1 - t0) / float(n);
    const float sigma_t = float(s.extinction), albedo = float(s.albedo);
    const float detail_far = float(s.detail_distance_m);
    const float ls = float(s.light_step_m);
    const int nl = s.light_samples;
    const float base = float(s.base_m), inv_thick = float(1.0 / (s.top_m - s.base_m));
    const float gf = float(s.g_forward), gb = float(s.g_back), wf = float(s.forward_weight);
    const float amb = float(s.ambient) / kPi;
    const float ms_a = float(s.ms_a), ms_b = float(s.ms_b), ms_c = float(s.ms_c);
    const int n_light = (nl + 1 + 3) / 4 * 4;  // the cone and the far sample, in fours
    const float diffuse = float(s.diffuse), diffuse_k = 0.75f * (1.0f - gf);
    const int octaves = s.ms_octaves;
    // Per sun: cos theta and the phase of every octave (constant along the ray).
    float phase[2][8];
    for (int k = 0; k < in.suns; ++k) {
        const float* sd = in.lights[k]->sun_dir();
        const float c = dir[0] * sd[0] + dir[1] * sd[1] + dir[2] * sd[2];
        float g_scale = 1.0f;
        for (int o = 0; o < octaves; ++o) {
            phase[k][o] = wf * henyey_greenstein(c, gf * g_scale) + (1.0f - wf) * henyey_greenstein(c, gb * g_scale);
            g_scale *= ms_c;
        }
    }

    auto coverage_at = [&](const float p[3]) { return view_coverage >= 0.0f ? view_coverage : in.light_coverage->at(p); };
    auto sample_density = [&](float t, bool detail, float p[3], float& f, float& h) {
        p[0] = dir[0] * t;
        p[1] = dir[1] * t;
        p[2] = dir[2] * t;
        h = vol.height(p);
        f = (h - base) * inv_thick;
        if (f <= 0.0f || f >= 1.0f) return 0.0f;
        float d = vol.density(p, f, coverage_at(p), detail);
        if (d > 0.0f && in.fade) d *= vol.fade(t);
        return d;
    };

    float T = 1.0f, depth_w = 0.0f, depth_sum = 0.0f;
    float t = t0 + jitter * ds;
    int empty_run = 0;
    bool fine = false;
    while (t < t1) {
        float p[3], f, h;
        if (!fine) {
            const float d = sample_density(t, false, p, f, h);
            ++out.samples;
            if (d <= 0.0f) {
                t += 2.0f * ds;
                continue;
            }
            fine = true;
            empty_run = 0;
            t = std::max(t0, t - ds);  // step back: the cloud starts within the last coarse step
            continue;
        }
        const float d = sample_density(t, t < detail_far, p, f, h);
        ++out.samples;
        if (d <= 0.0f) {
            if (++empty_run >= 6) fine = false;
            t += ds;
            continue;
        }
        empty_run = 0;
        const float sigma = sigma_t * d;
        const float step_T = fexp(-sigma * ds);
        const float w = T * (1.0f - step_T);  // this step's share of the opacity
        const float powder = 1.0f - fexp(-2.0f * sigma * ls);
        for (int k = 0; k < in.suns; ++k) {
            const CloudLight& L = *in.lights[k];
            const float* sd = L.sun_dir();
            // Optical depth toward the sun through the cone (and the far sample), four light
            // samples at a time: lanes j < nl at (j + 1/2) l pushed off the axis, lane nl the
            // far one at 18 l (weight 3 l), the rest padding (weight 0).
            float od = 0.0f;
            for (int j0 = 0; j0 < n_light; j0 += 4) {
                float qx[4], qy[4], qz[4], wt[4], cov[4], dens[4];
                for (int l = 0; l < 4; ++l) {
                    const int j = j0 + l;
                    float a, push;
                    if (j < nl) {
                        a = (float(j) + 0.5f) * ls;
                        push = 0.4f * a;
                        wt[l] = ls;
                    } else {
                        a = 18.0f * ls;
                        push = 0.0f;
                        wt[l] = j == nl ? 3.0f * ls : 0.0f;
                    }
                    const float* cv = kCone.v[j & 15];
                    qx[l] = p[0] + sd[0] * a + push * cv[0];
                    qy[l] = p[1] + sd[1] * a + push * cv[1];
                    qz[l] = p[2] + sd[2] * a + push * cv[2];
                }
                in.light_coverage->at4(qx, qy, qz, cov);
                vol.density_coarse4(qx, qy, qz, cov, dens);
                for (int l = 0; l < 4; ++l) od += dens[l] * wt[l];
            }
            const float tau = sigma_t * od;
            float scatter = 0.0f, a_i = 1.0f, b_i = 1.0f;
            for (int o = 0; o < octaves; ++o) {
                scatter += b_i * phase[k][o] * fexp(-a_i * tau) * (o > 0 ? powder : 1.0f);
                a_i *= ms_a;
                b_i *= ms_b;
            }
            // Two-stream diffuse light: through optical depth tau a conservative slab passes
            // 1 / (1 + 3/4 (1 - g) tau) of the flux as diffuse light (Eddington), seen
            // isotropically; (1 - exp(-tau)) keeps it off thin edges the octaves light.
            scatter += diffuse * (1.0f - fexp(-tau)) / (1.0f + diffuse_k * tau) * (1.0f / (4.0f * kPi));
            float e_sun[3], e_sky[3];
            L.at(h, vol.mu_s(p, h, sd), e_sun, e_sky);
            const float ambient = amb * (0.5f + 0.5f * f);
            for (int c = 0; c < 3; ++c) out.radiance[k][c] += w * albedo * (e_sun[c] * scatter + e_sky[c] * ambient);
        }
        depth_sum += w * t;
        depth_w += w;
        T *= step_T;
        if (T < 0.01f) break;
        t += ds;
    }
    out.transmittance = T;
    out.depth_m = depth_w > 0.0f ? depth_sum / depth_w : 0.0f;
}

}  // namespace sunshift::clouds
