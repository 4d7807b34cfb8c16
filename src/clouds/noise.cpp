// Cloud noise generation (include/sunshift/clouds/noise.h): the primitives of
// noise_kernels.h and the textures assembled from them.
//
// Cost. A shape texel needs Worley F1 at five frequencies (4, 8, 16, 32 and 64 cells per
// period: the R, G, B and A FBMs share them) and Perlin at four; each Worley evaluation
// tests 27 feature points. Rows are evaluated whole (the feature points and gradients of an
// octave are tabulated once), four texels at a time, rows in parallel: about 0.3 s for the
// 128^3 texture on two cores where a per-texel generator that hashes every neighbour takes
// a minute.
#include <sunshift/clouds/noise.h>

#include <algorithm>
#include <cmath>


#include <sunshift/core/rng.h>

#include "imaging/filters.h"

#include "clouds/noise_kernels.h"

namespace sunshift::clouds {
namespace detail {
namespace {

typedef float v4 __attribute__((vector_size(16)));

inline int wrap(int i, int n) { return i & (n - 1); }  // n a power of two

// The 12 edge gradients of improved Perlin noise.
constexpr float kGrad3[12][3] = {{1, 1, 0}, {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0}, {1, 0, 1}, {-1, 0, 1},
                                 {1, 0, -1}, {-1, 0, -1}, {0, 1, 1}, {0, -1, 1}, {0, 1, -1}, {0, -1, -1}};

inline float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }
inline float lerp(float a, float b, float t) { return a + t * (b - a); }

}  // namespace

Worley3::Worley3(int n, int cells, std::uint64_t seed, std::uint32_t tag)
    : m_n(n), m_cells(cells), m_scale(float(cells) / float(n)) {
    m_jit.resize(std::size_t(cells) * cells * cells * 3);
    for (int i = 0; i < cells * cells * cells; ++i) {
        Rng r = rng_for(seed, StageId::cloud_noise, i, int(tag), 0, 0);
        for (int c = 0; c < 3; ++c) m_jit[std::size_t(3 * i + c)] = r.uniform();
    }
}

const float* Worley3::point(int i, int j, int k) const {
    const int f = m_cells;
    return &m_jit[3 * ((std::size_t(wrap(k, f)) * f + std::size_t(wrap(j, f))) * f + std::size_t(wrap(i, f)))];
}

float Worley3::reference(int x, int y, int z) const {
    const float u = (float(x) + 0.5f) * m_scale, v = (float(y) + 0.5f) * m_scale, w = (float(z) + 0.5f) * m_scale;
    const int ci = int(std::floor(u)), cj = int(std::floor(v)), ck = int(std::floor(w));
    float best = 1e30f;
    for (int dk = -2; dk <= 2; ++dk)
        for (int dj = -2; dj <= 2; ++dj)
            for (int di = -2; di <= 2; ++di) {
                const float* p = point(ci + di, cj + dj, ck + dk);
                const float dx = float(ci + di) + p[0] - u, dy = float(cj + dj) + p[1] - v, dz = float(ck + dk) + p[2] - w;
                best = std::min(best, dx * dx + dy * dy + dz * dz);
            }
    return 1.0f - std::min(std::sqrt(best), 1.0f);
}

void Worley3::row(int y, int z, float* out) const {
    const float v = (float(y) + 0.5f) * m_scale, w = (float(z) + 0.5f) * m_scale;
    const int cj = int(std::floor(v)), ck = int(std::floor(w));
    for (int x0 = 0; x0 < m_n; x0 += 4) {
        const v4 u = {(float(x0) + 0.5f) * m_scale, (float(x0) + 1.5f) * m_scale, (float(x0) + 2.5f) * m_scale,
                      (float(x0) + 3.5f) * m_scale};
        const int ci0 = int(std::floor(u[0])), ci1 = int(std::floor(u[3]));
        v4 best = {1e30f, 1e30f, 1e30f, 1e30f};
        for (int dk = -1; dk <= 1; ++dk)
            for (int dj = -1; dj <= 1; ++dj) {
                const float fy = float(cj + dj) - v, fz = float(ck + dk) - w;
                for (int i = ci0 - 1; i <= ci1 + 1; ++i) {
                    const float* p = point(i, cj + dj, ck + dk);
                    const float dy = fy + p[1], dz = fz + p[2];
                    const float dyz = dy * dy + dz * dz;
                    const v4 dx = (float(i) + p[0]) - u;
                    const v4 d2 = dx * dx + dyz;
                    best = d2 < best ? d2 : best;
                }
            }
        for (int l = 0; l < 4; ++l)
            out[x0 + l] = best[l] <= 1.0f ? 1.0f - std::sqrt(best[l]) : reference(x0 + l, y, z);
    }
}

Perlin3::Perlin3(int n, int cells, std::uint64_t seed, std::uint32_t tag)
    : m_n(n), m_cells(cells), m_scale(float(cells) / float(n)) {
    m_grad.resize(std::size_t(cells) * cells * cells);
    for (std::size_t i = 0; i < m_grad.size(); ++i) {
        Rng r = rng_for(seed, StageId::cloud_noise, int(i), int(tag), 1, 0);
        m_grad[i] = std::uint8_t(r.next_u64() % 12u);
    }
}

void Perlin3::row(int y, int z, float* out) const {
    const int f = m_cells;
    const float v = (float(y) + 0.5f) * m_scale, w = (float(z) + 0.5f) * m_scale;
    const int j0 = int(std::floor(v)), k0 = int(std::floor(w));
    const float fy = v - float(j0), fz = w - float(k0);
    const float sy = fade(fy), sz = fade(fz);
    const int j[2] = {wrap(j0, f), wrap(j0 + 1, f)}, k[2] = {wrap(k0, f), wrap(k0 + 1, f)};
    for (int x = 0; x < m_n; ++x) {
        const float u = (float(x) + 0.5f) * m_scale;
        const int i0 = int(std::floor(u));
        const float fx = u - float(i0), sx = fade(fx);
        const int i[2] = {wrap(i0, f), wrap(i0 + 1, f)};
        float c[2][2][2];
        for (int dz = 0; dz < 2; ++dz)
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx) {
                    const float* g = kGrad3[m_grad[(std::size_t(k[dz]) * f + std::size_t(j[dy])) * f + std::size_t(i[dx])]];
                    c[dz][dy][dx] = g[0] * (fx - float(dx)) + g[1] * (fy - float(dy)) + g[2] * (fz - float(dz));
                }
        const float a = lerp(lerp(c[0][0][0], c[0][0][1], sx), lerp(c[0][1][0], c[0][1][1], sx), sy);
        const float b = lerp(lerp(c[1][0][0], c[1][0][1], sx), lerp(c[1][1][0], c[1][1][1], sx), sy);
        out[x] = lerp(a, b, sz);
    }
}

Perlin2::Perlin2(int n, int cells, std::uint64_t seed, std::uint32_t tag)
    : m_n(n), m_cells(cells), m_scale(float(cells) / float(n)) {
    m_grad.resize(std::size_t(cells) * cells);
    for (std::size_t i = 0; i < m_grad.size(); ++i) {
        Rng r = rng_for(seed, StageId::cloud_noise, int(i), int(tag), 2, 0);
        m_grad[i] = std::uint8_t(r.next_u64() % 16u);
    }
}

void Perlin2::row(int y, float* out) const {
    const int f = m_cells;
    const float v = (float(y) + 0.5f) * m_scale;
    const int j0 = int(std::floor(v));
    const float fy = v - float(j0), sy = fade(fy);
    const int j[2] = {wrap(j0, f), wrap(j0 + 1, f)};
    for (int x = 0; x < m_n; ++x) {
        const float u = (float(x) + 0.5f) * m_scale;
        const int i0 = int(std::floor(u));
        const float fx = u - float(i0), sx = fade(fx);
        const int i[2] = {wrap(i0, f), wrap(i0 + 1, f)};
        float c[2][2];
        for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
                // 16 unit gradients at 22.5 degree steps: no axis is preferred (8 would leave
                // the diagonal star of cheap 2D Perlin noise).
                const float a = float(m_grad[std::size_t(j[dy]) * f + std::size_t(i[dx])]) * 0.39269908f;
                c[dy][dx] = std::cos(a) * (fx - float(dx)) + std::sin(a) * (fy - float(dy));
            }
        out[x] = lerp(lerp(c[0][0], c[0][1], sx), lerp(c[1][0], c[1][1], sx), sy);
    }
}

}  // namespace detail

namespace {

using detail::Perlin2;
using detail::Perlin3;
using detail::Worley3;

bool power_of_two(int v) { return v > 0 && (v & (v - 1)) == 0; }

std::uint8_t unorm8(float v) { return std::uint8_t(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); }

// Perlin FBM (octaves of doubling frequency, amplitudes halving) mapped to [0, 1]: the sum is
// divided by its amplitudes' sum, then stretched about 0.5 so that its central 99 % spans
// about [0.05, 0.95] (measured over the 128^3 texture: the normalised sum's standard
// deviation is about 0.14).
constexpr float kPerlinStretch = 2.2f;

// Worley FBM weights of three octaves f, 2f, 4f (Schneider's 0.625, 0.25, 0.125) and of two
// (f, 2f) where a third would have fewer than two texels a cell.
inline float fbm3(float a, float b, float c) { return 0.625f * a + 0.25f * b + 0.125f * c; }
inline float fbm2(float a, float b) { return 0.625f * a + 0.375f * b; }

// Tags keep every octave's hash stream apart (shape 0-19, detail 20-29, curl 30-39).
void make_shape(const NoiseSettings& s, const ExecContext& ctx, NoiseTextures& out) {
    const int n = s.shape_size;
    // Worley at 4, 8, 16, 32, 64 cells per 128 texels (scaled with n), Perlin at 4..32.
    const int base = std::max(2, n / 32);
    std::vector<Worley3> worley;
    for (int o = 0; o < 5; ++o) worley.emplace_back(n, std::min(n / 2, base << o), s.seed, std::uint32_t(o));
    std::vector<Perlin3> perlin;
    for (int o = 0; o < 4; ++o) perlin.emplace_back(n, std::min(n / 2, base << o), s.seed, std::uint32_t(10 + o));
    out.shape.resize(std::size_t(n) * n * n * 4);
    // Rows in parallel (imaging::parallel_ranges: one thread when ctx has one).
    imaging::parallel_ranges(n * n, ctx, [&](int r0, int r1) {
        for (int yz = r0; yz < r1; ++yz) {
            const int y = yz % n, z = yz / n;
            const std::size_t un = static_cast<std::size_t>(n);
            std::vector<float> wr(5 * un), pr(un), fbm(un, 0.0f);
            for (int o = 0; o < 5; ++o) worley[std::size_t(o)].row(y, z, &wr[std::size_t(o * n)]);
            float amp = 1.0f, amp_sum = 0.0f;
            for (int o = 0; o < 4; ++o) {
                perlin[std::size_t(o)].row(y, z, pr.data());
                for (int x = 0; x < n; ++x) fbm[std::size_t(x)] += amp * pr[std::size_t(x)];
                amp_sum += amp;
                amp *= 0.5f;
            }
            std::uint8_t* o = &out.shape[std::size_t(yz) * std::size_t(n) * 4];
            const float* w = wr.data();
            for (int x = 0; x < n; ++x) {
                const float w4 = w[x], w8 = w[n + x], w16 = w[2 * n + x], w32 = w[3 * n + x], w64 = w[4 * n + x];
                const float p = std::clamp(0.5f + kPerlinStretch * fbm[std::size_t(x)] / amp_sum, 0.0f, 1.0f);
                const float wf = fbm3(w4, w8, w16);
                o[4 * x + 0] = unorm8(wf + p * (1.0f - wf));  // remap(P, 0, 1, W, 1)
                o[4 * x + 1] = unorm8(fbm3(w8, w16, w32));
                o[4 * x + 2] = unorm8(fbm3(w16, w32, w64));
                o[4 * x + 3] = unorm8(fbm2(w32, w64));
            }
        }
    });
}

void make_detail(const NoiseSettings& s, const ExecContext& ctx, NoiseTextures& out) {
    const int n = s.detail_size;
    // 2, 4, 8, 16 cells per 32 texels.
    const int base = std::max(1, n / 16);
    std::vector<Worley3> worley;
    for (int o = 0; o < 4; ++o) worley.emplace_back(n, std::min(n / 2, base << o), s.seed, std::uint32_t(20 + o));
    out.detail.resize(std::size_t(n) * n * n * 3);
    // Rows in parallel (imaging::parallel_ranges: one thread when ctx has one).
    imaging::parallel_ranges(n * n, ctx, [&](int r0, int r1) {
        for (int yz = r0; yz < r1; ++yz) {
            const int y = yz % n, z = yz / n;
            std::vector<float> wr(std::size_t(4 * n));
            for (int o = 0; o < 4; ++o) worley[std::size_t(o)].row(y, z, &wr[std::size_t(o * n)]);
            std::uint8_t* o = &out.detail[std::size_t(yz) * std::size_t(n) * 3];
            const float* w = wr.data();
            for (int x = 0; x < n; ++x) {
                o[3 * x + 0] = unorm8(fbm3(w[x], w[n + x], w[2 * n + x]));
                o[3 * x + 1] = unorm8(fbm3(w[n + x], w[2 * n + x], w[3 * n + x]));
                o[3 * x + 2] = unorm8(fbm2(w[2 * n + x], w[3 * n + x]));
            }
        }
    });
}

// Curl of a 2D potential: v = (d psi / dy, -d psi / dx), central differences with wrap,
// scaled so that the largest |v| is 1, stored as 0.5 + 0.5 v.
void make_curl(const NoiseSettings& s, NoiseTextures& out) {
    const int n = s.curl_size;
    const int base = std::max(2, n / 32);
    const std::size_t un = static_cast<std::size_t>(n);
    std::vector<float> psi(un * un, 0.0f), row(un);
    float amp = 1.0f, amp_sum = 0.0f;
    for (int o = 0; o < 4; ++o) {
        const Perlin2 p(n, std::min(n / 2, base << o), s.seed, std::uint32_t(30 + o));
        for (int y = 0; y < n; ++y) {
            p.row(y, row.data());
            for (int x = 0; x < n; ++x) psi[std::size_t(y) * n + std::size_t(x)] += amp * row[std::size_t(x)];
        }
        amp_sum += amp;
        amp *= 0.5f;
    }
    for (float& v : psi) v /= amp_sum;
    auto at = [&](int x, int y) { return psi[std::size_t(y & (n - 1)) * n + std::size_t(x & (n - 1))]; };
    std::vector<float> vx(psi.size()), vy(psi.size());
    float vmax = 1e-12f;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const std::size_t i = std::size_t(y) * n + std::size_t(x);
            vx[i] = 0.5f * (at(x, y + 1) - at(x, y - 1));
            vy[i] = -0.5f * (at(x + 1, y) - at(x - 1, y));
            vmax = std::max(vmax, std::sqrt(vx[i] * vx[i] + vy[i] * vy[i]));
        }
    out.curl.resize(psi.size() * 3);
    for (std::size_t i = 0; i < psi.size(); ++i) {
        out.curl[3 * i + 0] = unorm8(0.5f + 0.5f * vx[i] / vmax);
        out.curl[3 * i + 1] = unorm8(0.5f + 0.5f * vy[i] / vmax);
        out.curl[3 * i + 2] = unorm8(0.5f + kPerlinStretch * psi[i]);
    }
}

}  // namespace

Status validate(const NoiseSettings& s) {
    if (!power_of_two(s.shape_size) || s.shape_size < 32 || s.shape_size > 256)
        return Status::invalid_argument("cloud noise: shape size must be a power of two in [32, 256]");
    if (!power_of_two(s.detail_size) || s.detail_size < 16 || s.detail_size > 128)
        return Status::invalid_argument("cloud noise: detail size must be a power of two in [16, 128]");
    if (!power_of_two(s.curl_size) || s.curl_size < 32 || s.curl_size > 512)
        return Status::invalid_argument("cloud noise: curl size must be a power of two in [32, 512]");
    return Status::ok();
}

NoiseTextures structureless_noise() {
    NoiseTextures t;
    t.settings.shape_size = 32;
    t.settings.detail_size = 16;
    t.settings.curl_size = 32;
    t.shape.assign(std::size_t(32) * 32 * 32 * 4, 255);
    t.detail.assign(std::size_t(16) * 16 * 16 * 3, 0);
    t.curl.assign(std::size_t(32) * 32 * 3, 128);  // 128: a curl of 0
    return t;
}

Status generate_noise(NoiseTextures& out, const NoiseSettings& s, const ExecContext& ctx) {
    SUNSHIFT_RETURN_IF_ERROR(validate(s));
    NoiseTextures t;
    t.settings = s;
    make_shape(s, ctx, t);
    make_detail(s, ctx, t);
    make_curl(s, t);
    out = std::move(t);
    return Status::ok();
}

}  // namespace sunshift::clouds
