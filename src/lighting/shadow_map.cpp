// The scene's 3D points and the sun's shadow map (include/sunshift/lighting/shadow_map.h has
// the method: reconstruction, the fit, the binned rasteriser, PCF and the bias).
#include <sunshift/lighting/shadow_map.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include <sunshift/core/parallel.h>

#include "imaging/filters.h"

namespace sunshift::lighting {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr int kBandRows = 16;  // map rows per raster band
constexpr int kChunks = 64;    // mesh row chunks (fixed: the work does not depend on the threads)

struct Vertex {
    float u, v, z;  // texels, texels, metres
    bool ok;
};

// Rasterise one triangle into rows [y0, y1) of the map: every texel centre inside takes
// min(depth, z + bias), z interpolated in the triangle's plane.
void raster_triangle(const Vertex& a, const Vertex& b, const Vertex& c, float bias, int y0, int y1, int w,
                     float* depth) {
    const float area = (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
    if (std::fabs(area) < 1e-12f) return;
    const float inv = 1.0f / area;
    const int xa = std::max(0, int(std::floor(std::min({a.u, b.u, c.u}) - 0.5f)));
    const int xb = std::min(w - 1, int(std::ceil(std::max({a.u, b.u, c.u}) - 0.5f)));
    const int ya = std::max(y0, int(std::floor(std::min({a.v, b.v, c.v}) - 0.5f)));
    const int yb = std::min(y1 - 1, int(std::ceil(std::max({a.v, b.v, c.v}) - 0.5f)));
    for (int y = ya; y <= yb; ++y) {
        const float py = float(y) + 0.5f;
        float* row = depth + std::size_t(y) * std::size_t(w);
        for (int x = xa; x <= xb; ++x) {
            const float px = float(x) + 0.5f;
            // Barycentric weights of b and c (edge functions over the signed area).
            const float wb = ((px - a.u) * (c.v - a.v) - (py - a.v) * (c.u - a.u)) * inv;
            const float wc = ((b.u - a.u) * (py - a.v) - (b.v - a.v) * (px - a.u)) * inv;
            const float wa = 1.0f - wb - wc;
            if (wa < -1e-5f || wb < -1e-5f || wc < -1e-5f) continue;
            const float z = wa * a.z + wb * b.z + wc * c.z + bias;
            row[x] = std::min(row[x], z);
        }
    }
}

}  // namespace

SceneGeometry reconstruct(const ImageF& depth, const ImageF& sky_alpha, const PinholeCamera& camera,
                          const ExecContext& ctx) {
    SceneGeometry g;
    g.w = depth.width();
    g.h = depth.height();
    g.position = ImageF(g.w, g.h, 3, 0.0f);
    g.valid.assign(std::size_t(g.w) * std::size_t(g.h), 0);
    if (depth.empty()) return g;
    // The farthest point: a max, exact in any order (per-row partials).
    std::vector<float> row_far(std::size_t(g.h), 0.0f);
    imaging::parallel_ranges(g.h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float far = 0.0f;
            for (int x = 0; x < g.w; ++x) {
                const float d = depth.at(x, y, 0);
                const bool sky = !sky_alpha.empty() && sky_alpha.at(x, y, 0) >= 0.5f;
                if (sky || !std::isfinite(d) || d <= 0.0f || d > 1e5f) continue;
                const glm::dvec3 v = camera.direction(x + 0.5, y + 0.5);
                float* p = g.position.pixel(x, y);
                p[0] = float(v.x * d);
                p[1] = float(v.y * d);
                p[2] = float(v.z * d);
                g.valid[std::size_t(y) * std::size_t(g.w) + std::size_t(x)] = 1;
                far = std::max(far, d);
            }
            row_far[std::size_t(y)] = far;
        }
    });
    for (float f : row_far) g.far_m = std::max(g.far_m, double(f));
    g.normal = ImageF(g.w, g.h, 3, 0.0f);
    imaging::parallel_ranges(g.h, ctx, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < g.w; ++x) (void)surface_normal(g, x, y, 2, g.normal.pixel(x, y));
    });
    return g;
}

bool surface_normal(const SceneGeometry& g, int x, int y, int step, float n[3]) {
    auto ok = [&](int i, int j) {
        return i >= 0 && j >= 0 && i < g.w && j < g.h && g.valid[std::size_t(j) * std::size_t(g.w) + std::size_t(i)];
    };
    if (!ok(x, y)) return false;
    // The farthest valid neighbours within `step` on each axis, each side.
    auto span = [&](int dx, int dy, float d[3]) {
        int lo = 0, hi = 0;
        for (int k = step; k >= 1; --k)
            if (ok(x - k * dx, y - k * dy)) {
                lo = k;
                break;
            }
        for (int k = step; k >= 1; --k)
            if (ok(x + k * dx, y + k * dy)) {
                hi = k;
                break;
            }
        if (lo + hi == 0) return false;
        const float* a = g.position.pixel(x - lo * dx, y - lo * dy);
        const float* b = g.position.pixel(x + hi * dx, y + hi * dy);
        for (int c = 0; c < 3; ++c) d[c] = b[c] - a[c];
        return true;
    };
    float du[3], dv[3];
    if (!span(1, 0, du) || !span(0, 1, dv)) return false;
    glm::vec3 nn = glm::cross(glm::vec3(du[0], du[1], du[2]), glm::vec3(dv[0], dv[1], dv[2]));
    const float len = glm::length(nn);
    if (!(len > 0.0f)) return false;
    nn /= len;
    const float* p = g.position.pixel(x, y);
    if (nn.x * p[0] + nn.y * p[1] + nn.z * p[2] > 0.0f) nn = -nn;  // toward the camera
    n[0] = nn.x;
    n[1] = nn.y;
    n[2] = nn.z;
    return true;
}

SunFrame::SunFrame(const glm::dvec3& sun) : s(glm::normalize(sun)) {
    const glm::dvec3 across = glm::cross(glm::dvec3(0, 0, 1), s);
    a = glm::length(across) > 1e-9 ? glm::normalize(across) : glm::dvec3(1, 0, 0);
    b = glm::cross(s, a);
}

ShadowMap::ShadowMap(const SceneGeometry& g, const glm::dvec3& sun, const ShadowSettings& st, const ExecContext& ctx,
                     std::vector<float> storage)
    : m_frame(sun), m_pcf(st.pcf_radius), m_depth(std::move(storage)) {
    for (int c = 0; c < 3; ++c) {
        m_a[c] = float(m_frame.a[c]);
        m_b[c] = float(m_frame.b[c]);
        m_s[c] = float(m_frame.s[c]);
    }
    // Grid vertices in sun space.
    const int step = std::max(1, st.grid_step);
    const int gw = g.w > 0 ? (g.w - 1 + step - 1) / step + 1 : 0, gh = g.h > 0 ? (g.h - 1 + step - 1) / step + 1 : 0;
    std::vector<Vertex> vert(std::size_t(gw) * std::size_t(gh));
    std::vector<glm::vec3> world(vert.size());
    double umin = INFINITY, umax = -INFINITY, vmin = INFINITY, vmax = -INFINITY;
    std::vector<std::array<double, 4>> row_box(std::size_t(std::max(gh, 0)), {INFINITY, -INFINITY, INFINITY, -INFINITY});
    imaging::parallel_ranges(gh, ctx, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j) {
            auto& box = row_box[std::size_t(j)];
            const int y = std::min(j * step, g.h - 1);
            for (int i = 0; i < gw; ++i) {
                const int x = std::min(i * step, g.w - 1);
                Vertex& vx = vert[std::size_t(j) * std::size_t(gw) + std::size_t(i)];
                vx.ok = g.valid[std::size_t(y) * std::size_t(g.w) + std::size_t(x)] != 0;
                const float* p = g.position.pixel(x, y);
                world[std::size_t(j) * std::size_t(gw) + std::size_t(i)] = glm::vec3(p[0], p[1], p[2]);
                if (!vx.ok) continue;
                vx.u = p[0] * m_a[0] + p[1] * m_a[1] + p[2] * m_a[2];
                vx.v = p[0] * m_b[0] + p[1] * m_b[1] + p[2] * m_b[2];
                vx.z = -(p[0] * m_s[0] + p[1] * m_s[1] + p[2] * m_s[2]);
                box = {std::min(box[0], double(vx.u)), std::max(box[1], double(vx.u)), std::min(box[2], double(vx.v)),
                       std::max(box[3], double(vx.v))};
            }
        }
    });
    for (const auto& b : row_box) {
        umin = std::min(umin, b[0]);
        umax = std::max(umax, b[1]);
        vmin = std::min(vmin, b[2]);
        vmax = std::max(vmax, b[3]);
    }
    if (!(umax >= umin)) {  // no surface: an empty map, everything visible
        m_w = m_h = 1;
        m_depth.assign(1, kInf);
        return;
    }
    // Square texels; one texel of margin on every side.
    const double ext = std::max({umax - umin, vmax - vmin, 1e-3});
    m_texel = ext / std::max(1, st.map_size - 2);
    m_w = std::clamp(int(std::ceil((umax - umin) / m_texel)) + 2, 1, st.map_size);
    m_h = std::clamp(int(std::ceil((vmax - vmin) / m_texel)) + 2, 1, st.map_size);
    m_u0 = float(umin - m_texel);
    m_v0 = float(vmin - m_texel);
    m_inv_texel = float(1.0 / m_texel);
    for (Vertex& vx : vert) {
        if (!vx.ok) continue;
        vx.u = (vx.u - m_u0) * m_inv_texel;
        vx.v = (vx.v - m_v0) * m_inv_texel;
    }
    // Cleared in parallel bands (first touch spread over the threads).
    m_depth.resize(std::size_t(m_w) * std::size_t(m_h));
    imaging::parallel_ranges(m_h, ctx, [&](int y0, int y1) {
        std::fill(m_depth.begin() + std::ptrdiff_t(y0) * m_w, m_depth.begin() + std::ptrdiff_t(y1) * m_w, kInf);
    });

    // Triangles: id = 2 (cell index) + half. A triangle is kept when its three vertices have
    // a surface and the camera does not see it edge-on; its bias comes from its depth slope.
    const int cw = gw - 1, ch = gh - 1;
    if (cw <= 0 || ch <= 0) return;
    const int bands = (m_h + kBandRows - 1) / kBandRows;
    const float texel = float(m_texel);
    auto corners = [&](std::uint32_t id, int& i0, int& i1, int& i2) {
        const int cell = int(id >> 1), ci = cell % cw, cj = cell / cw;
        const int v00 = cj * gw + ci, v10 = v00 + 1, v01 = v00 + gw, v11 = v01 + 1;
        if ((id & 1) == 0) {
            i0 = v00, i1 = v10, i2 = v01;
        } else {
            i0 = v10, i1 = v11, i2 = v01;
        }
    };
    std::vector<float> tri_bias(std::size_t(cw) * std::size_t(ch) * 2, -1.0f);  // < 0: not drawn
    std::vector<std::vector<std::vector<std::uint32_t>>> bins(static_cast<std::size_t>(kChunks));
    const float edge_cos2 = float(st.edge_cos * st.edge_cos);
    imaging::parallel_ranges(kChunks, ctx, [&](int k0, int k1) {
        for (int k = k0; k < k1; ++k) {
            auto& chunk = bins[std::size_t(k)];
            chunk.assign(std::size_t(bands), {});
            const int r0 = int(std::int64_t(ch) * k / kChunks), r1 = int(std::int64_t(ch) * (k + 1) / kChunks);
            for (int cj = r0; cj < r1; ++cj)
                for (int ci = 0; ci < cw; ++ci)
                    for (std::uint32_t half = 0; half < 2; ++half) {
                        const std::uint32_t id = 2u * std::uint32_t(cj * cw + ci) + half;
                        int i0, i1, i2;
                        corners(id, i0, i1, i2);
                        const Vertex &a = vert[std::size_t(i0)], &b = vert[std::size_t(i1)], &c = vert[std::size_t(i2)];
                        if (!a.ok || !b.ok || !c.ok) continue;
                        const glm::vec3 pa = world[std::size_t(i0)], pb = world[std::size_t(i1)], pc = world[std::size_t(i2)];
                        // Edge-on test, squared: (n.v)^2 < cos^2 |n|^2 |v|^2.
                        const glm::vec3 n = glm::cross(pb - pa, pc - pa), view = pa + pb + pc;
                        const float nv = glm::dot(n, view), nl2 = glm::dot(n, n) * glm::dot(view, view);
                        if (!(nl2 > 0.0f) || nv * nv < edge_cos2 * nl2) continue;
                        // Depth slope per texel: the plane z(u, v) through the three vertices.
                        const float area = (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
                        if (std::fabs(area) < 1e-9f) continue;  // edge-on from the sun: covers nothing
                        const float dzdu = ((b.z - a.z) * (c.v - a.v) - (c.z - a.z) * (b.v - a.v)) / area;
                        const float dzdv = ((c.z - a.z) * (b.u - a.u) - (b.z - a.z) * (c.u - a.u)) / area;
                        const float slope = std::max(std::fabs(dzdu), std::fabs(dzdv)) / texel;
                        tri_bias[id] = texel * float(st.bias_texels + std::min(st.slope_bias * slope, st.max_slope_bias));
                        const float vlo = std::min({a.v, b.v, c.v}) - 0.5f, vhi = std::max({a.v, b.v, c.v}) - 0.5f;
                        const int blo = std::clamp(int(std::floor(vlo)) / kBandRows, 0, bands - 1);
                        const int bhi = std::clamp(int(std::ceil(vhi)) / kBandRows, 0, bands - 1);
                        for (int bnd = blo; bnd <= bhi; ++bnd) chunk[std::size_t(bnd)].push_back(id);
                    }
        }
    });
    imaging::parallel_ranges(bands, ctx, [&](int b0, int b1) {
        for (int bnd = b0; bnd < b1; ++bnd) {
            const int y0 = bnd * kBandRows, y1 = std::min(m_h, y0 + kBandRows);
            for (const auto& chunk : bins)
                for (std::uint32_t id : chunk[std::size_t(bnd)]) {
                    int i0, i1, i2;
                    corners(id, i0, i1, i2);
                    raster_triangle(vert[std::size_t(i0)], vert[std::size_t(i1)], vert[std::size_t(i2)], tri_bias[id], y0,
                                    y1, m_w, m_depth.data());
                }
        }
    });
    for (float b : tri_bias) m_triangles += b >= 0.0f ? 1 : 0;
}


// Bilinear percentage-closer comparison at texel coordinates (u, v): the four texels around
// the point, each 1 when z is at most its depth (or it lies outside the map).
float ShadowMap::compare_bilinear(float u, float v, float z, float dzdu, float dzdv) const {
    const float fu = u - 0.5f, fv = v - 0.5f;
    const float iu = std::floor(fu), iv = std::floor(fv);
    const float tu = fu - iu, tv = fv - iv;
    const int x0 = int(iu), y0 = int(iv);
    // The receiver's plane at texel (x, y)'s centre.
    auto lit = [&](int x, int y) -> float {
        if (x < 0 || y < 0 || x >= m_w || y >= m_h) return 1.0f;
        const float zt = z + dzdu * (float(x) + 0.5f - u) + dzdv * (float(y) + 0.5f - v);
        return zt <= m_depth[std::size_t(y) * std::size_t(m_w) + std::size_t(x)] ? 1.0f : 0.0f;
    };
    const float top = lit(x0, y0) + tu * (lit(x0 + 1, y0) - lit(x0, y0));
    const float bot = lit(x0, y0 + 1) + tu * (lit(x0 + 1, y0 + 1) - lit(x0, y0 + 1));
    return top + tv * (bot - top);
}

// Depth slope of the receiver's plane, metres of depth per texel: n.(du a + dv b - dz s) = 0.
void ShadowMap::plane_slope(const float* n, float& dzdu, float& dzdv) const {
    dzdu = dzdv = 0.0f;
    if (!n) return;
    const float na = n[0] * m_a[0] + n[1] * m_a[1] + n[2] * m_a[2];
    const float nb = n[0] * m_b[0] + n[1] * m_b[1] + n[2] * m_b[2];
    const float ns = n[0] * m_s[0] + n[1] * m_s[1] + n[2] * m_s[2];
    const float texel = float(m_texel), limit = 20.0f * texel;
    if (std::fabs(ns) > 1e-6f) {
        dzdu = std::clamp(na / ns * texel, -limit, limit);
        dzdv = std::clamp(nb / ns * texel, -limit, limit);
    }
}

float ShadowMap::visibility_taps(const float p[3], const float* n) const {
    if (m_depth.empty()) return 1.0f;
    float u, v, z;
    to_map(p, u, v, z);
    float dzdu, dzdv;
    plane_slope(n, dzdu, dzdv);
    const int r = m_pcf;
    float sum = 0.0f;
    for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx)
            sum += compare_bilinear(u + float(dx), v + float(dy), z + dzdu * float(dx) + dzdv * float(dy), dzdu, dzdv);
    return sum / float((2 * r + 1) * (2 * r + 1));
}

float ShadowMap::visibility(const float p[3], const float* n) const {
    if (m_depth.empty()) return 1.0f;
    float u, v, z;
    to_map(p, u, v, z);
    const int r = m_pcf;
    if (u < -float(r) - 1.0f || v < -float(r) - 1.0f || u > float(m_w + r + 1) || v > float(m_h + r + 1)) return 1.0f;
    float dzdu, dzdv;
    plane_slope(n, dzdu, dzdv);
    // The (2 r + 1)^2 bilinear taps one texel apart read the (2 r + 2)^2 texels around the
    // point; each texel's comparison (against the receiver plane at its centre) is the same in
    // every tap that reads it, so the sum is those comparisons with separable tent weights:
    // column x0 - r + i gets (1 - tu) from the tap whose left texel it is and tu from the one
    // whose right texel it is.
    const float fu = u - 0.5f, fv = v - 0.5f;
    const float iu = std::floor(fu), iv = std::floor(fv);
    const float tu = fu - iu, tv = fv - iv;
    const int x0 = int(iu) - r, y0 = int(iv) - r, taps = 2 * r + 2;
    float wx[8], wy[8];
    for (int i = 0; i < taps; ++i) {
        wx[i] = (i < taps - 1 ? 1.0f - tu : 0.0f) + (i > 0 ? tu : 0.0f);
        wy[i] = (i < taps - 1 ? 1.0f - tv : 0.0f) + (i > 0 ? tv : 0.0f);
    }
    float sum = 0.0f;
    for (int j = 0; j < taps; ++j) {
        const int y = y0 + j;
        float row = 0.0f;
        const float zrow = z + dzdv * (float(y) + 0.5f - v);
        if (y < 0 || y >= m_h) {
            for (int i = 0; i < taps; ++i) row += wx[i];
        } else {
            const float* d = &m_depth[std::size_t(y) * std::size_t(m_w)];
            for (int i = 0; i < taps; ++i) {
                const int x = x0 + i;
                const float zt = zrow + dzdu * (float(x) + 0.5f - u);
                row += (x < 0 || x >= m_w || zt <= d[x]) ? wx[i] : 0.0f;
            }
        }
        sum += wy[j] * row;
    }
    return sum / float((2 * r + 1) * (2 * r + 1));
}

ImageF ShadowMap::image() const {
    ImageF out(m_w, m_h, 1, 0.0f);
    for (int y = 0; y < m_h; ++y)
        for (int x = 0; x < m_w; ++x) out.at(x, y, 0) = m_depth[std::size_t(y) * std::size_t(m_w) + std::size_t(x)];
    return out;
}

}  // namespace sunshift::lighting
