// Internal: the tileable noise primitives the cloud textures are built from (noise.cpp),
// exposed for the tests. Each evaluates whole rows of an n-texel period, texel x at
// coordinate (x + 0.5) n_cells / n in lattice (or cell) units.
#pragma once

#include <cstdint>
#include <vector>

namespace sunshift::clouds::detail {

/// Inverted Worley F1, w = 1 - min(F1, 1), F1 the distance (in cell units) from the texel to
/// the nearest feature point of a jittered grid of `cells` cells per period (one point per
/// cell, uniform in it, from a counter-based hash of (seed, tag, cell)). Exact: the 3 x 3 x 3
/// cells around the texel are searched four texels at a time (SIMD over x); a texel whose
/// nearest point there is farther than 1 cell may have a nearer one two cells away (every
/// cell outside the block is at least 1 cell away, every cell outside the 5 x 5 x 5 block at
/// least 2 > sqrt 3, the farthest its own cell's point can be), and searches the 5 x 5 x 5
/// block instead.
class Worley3 {
public:
    /// `n` texels per period (a multiple of 4), `cells` per period (a power of two <= n).
    Worley3(int n, int cells, std::uint64_t seed, std::uint32_t tag);
    /// Row (y, z): n values in [0, 1].
    void row(int y, int z, float* out) const;
    /// One texel by the plain 5 x 5 x 5 search (the reference of the tests).
    float reference(int x, int y, int z) const;
    int cells() const { return m_cells; }

private:
    const float* point(int i, int j, int k) const;  // wrapped cell -> its point, in cell units within the cell
    int m_n, m_cells;
    float m_scale;              // cells per texel
    std::vector<float> m_jit;   // cells^3 x 3 jitters in [0, 1)
};

/// Improved Perlin noise (quintic fade, the 12 cube-edge gradients picked by a hash of the
/// wrapped lattice point), `cells` lattice cells per period; values in about [-1, 1].
class Perlin3 {
public:
    Perlin3(int n, int cells, std::uint64_t seed, std::uint32_t tag);
    void row(int y, int z, float* out) const;

private:
    int m_n, m_cells;
    float m_scale;
    std::vector<std::uint8_t> m_grad;  // cells^3 gradient indices in [0, 12)
};

/// 2D Perlin noise on 16 unit gradients, tileable with `cells` per period.
class Perlin2 {
public:
    Perlin2(int n, int cells, std::uint64_t seed, std::uint32_t tag);
    void row(int y, float* out) const;

private:
    int m_n, m_cells;
    float m_scale;
    std::vector<std::uint8_t> m_grad;  // cells^2 gradient indices in [0, 16)
};

}  // namespace sunshift::clouds::detail
