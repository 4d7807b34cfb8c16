// Cloud noise textures (after Schneider 2015/2016, "The real-time volumetric cloudscapes of
// Horizon Zero Dawn"): tileable 3D and 2D noise from which the cloud density is built.
//
//  - shape, N^3 RGBA (N = 128): R is Perlin-Worley, a Perlin FBM remapped so that its floor
//    is a Worley FBM, R = W + P (1 - W) (billows of the Worley cells, joined by the Perlin
//    field); G, B, A are Worley FBMs at increasing base frequencies, used to erode R.
//  - detail, M^3 RGB (M = 32): Worley FBMs at three base frequencies, eroding cloud edges.
//  - curl, K^2 RGB (K = 128): the curl of a tileable 2D Perlin FBM potential psi in R, G
//    (a divergence-free flow that makes edges wispy), and psi itself in B (the weather noise
//    of procedural coverage).
//
// Every texture tiles: its lattice and cell hashes are taken modulo the period, so texel
// N - 1 continues into texel 0 on every axis. Values are 8-bit unsigned normalised, as
// game engines store them; sampling interpolates in float. Generation is a pure function of
// the seed (counter-based hashes, rng.h): the same bits for any thread count.
//
// Worley noise here is F1, the distance to the nearest feature point of a jittered cell
// grid (one point per cell, anywhere in it), searched over every cell that can hold a
// nearer point (the 3 x 3 x 3 block around the texel's cell): the square cells of
// generators that search only the texel's own cell do not appear. Perlin noise is improved
// Perlin (Perlin 2002) with the 12 cube-edge gradients and the quintic fade.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <sunshift/core/allocator.h>
#include <sunshift/core/exec.h>
#include <sunshift/core/status.h>

namespace sunshift::clouds {

/// What the noise textures are made from (every field is part of the cache key).
struct NoiseSettings {
    std::uint64_t seed = 1;
    int shape_size = 128;   ///< N, a power of two in [32, 256]
    int detail_size = 32;   ///< M, a power of two in [16, 128]
    int curl_size = 128;    ///< K, a power of two in [32, 512]
};

Status validate(const NoiseSettings& settings);

/// The three textures, x fastest, then y, then z; channels interleaved.
struct NoiseTextures {
    NoiseSettings settings;
    std::vector<std::uint8_t, LargeAllocator<std::uint8_t>> shape;   ///< N^3 x 4
    std::vector<std::uint8_t, LargeAllocator<std::uint8_t>> detail;  ///< M^3 x 3
    std::vector<std::uint8_t> curl;                                  ///< K^2 x 3
    bool empty() const { return shape.empty(); }
};

/// Textures without structure (every shape channel 1, no detail, no curl; 32^3, 16^3, 32^2):
/// the density is the height profile times the coverage alone. The photo's own clouds are lit
/// in this slab (their structure is the photo's), and the tests use it for closed forms.
NoiseTextures structureless_noise();

/// Generate every texture (TBB inside ctx's arena, SIMD over texels).
Status generate_noise(NoiseTextures& out, const NoiseSettings& settings, const ExecContext& ctx);

/// Hash of the settings and of the generator's version (the cache key).
std::uint64_t noise_key(const NoiseSettings& settings);

/// The cache file for `settings` in `dir`: <dir>/cloud-noise-<16 hex digits of the key>.bin,
/// beside the atmosphere tables. Layout: a 64-byte header (magic "SSNOISE1", format
/// version, key, the three sizes, an FNV-1a-style checksum of the payload) then the shape,
/// detail and curl bytes. A file whose magic, key, sizes, length or checksum do not match is
/// never used; writes are atomic (temporary file + rename), as for the atmosphere cache.
std::string noise_cache_path(const std::string& dir, const NoiseSettings& settings);
Status save_noise(const std::string& path, const NoiseTextures& noise);
/// bad_input with the reason when the file is missing, stale, truncated or corrupt.
Status load_noise(const std::string& path, const NoiseSettings& settings, NoiseTextures& out);

/// What get_noise did.
struct NoiseCacheOutcome {
    bool loaded = false, waited = false, generated = false, saved = false;
    std::string path;
};

/// The textures for `settings`: from `cache_dir` when a valid file is there, else generated
/// (and saved when `write`). An empty cache_dir means no cache. A rejected file is a warning.
/// Filled once for all processes sharing the folder, as the atmosphere cache (io/cache_fill.h).
Status get_noise(NoiseTextures& out, const NoiseSettings& settings, const std::string& cache_dir, bool read,
                 bool write, const ExecContext& ctx, NoiseCacheOutcome* outcome = nullptr);

}  // namespace sunshift::clouds
