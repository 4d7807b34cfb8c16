// Counter-based random numbers: every random value is a hash of where it is used.
//
// There is no RNG state shared between pixels, threads or stages. A stream is keyed by
// (seed, stage, x, y, sample, frame); the k-th number of the stream is mix64(key + k * phi),
// where mix64 is the SplitMix64 finaliser (Steele, Lea & Flood 2014), a bijection on 64 bits
// with full avalanche, and phi = 2^64 / golden ratio. So the value drawn for a pixel does not
// depend on the order in which tiles run, which makes stochastic stages deterministic for any
// thread count and tile size.
#pragma once

#include <cstdint>

namespace sunshift {

/// Which stage draws the numbers; part of the key so that stages never share a stream.
/// Values are stable across versions (changing one changes every golden image of its stage).
enum class StageId : std::uint32_t {
    test = 0,
    output_dither = 1,     ///< TPDF dither before 8-bit quantisation (io)
    cloud_mask_noise = 2,  ///< soft cloud mask boundary noise (analysis)
    clouds = 3,            ///< cloud ray-march jitter
    shafts = 4,            ///< light-shaft ray-march jitter
    cloud_noise = 5,       ///< cloud noise textures: Worley feature points, Perlin gradients
};

/// SplitMix64 finaliser: a bijective 64-bit mixer.
constexpr std::uint64_t mix64(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/// Hash of the full key. Each field is folded in through mix64 so that nearby keys
/// (neighbouring pixels, consecutive samples) give unrelated streams.
constexpr std::uint64_t hash_key(std::uint64_t seed, StageId stage, std::int32_t x,
                                 std::int32_t y, std::uint32_t sample, std::uint32_t frame) {
    std::uint64_t h = mix64(seed + 0x9e3779b97f4a7c15ULL);
    h = mix64(h ^ static_cast<std::uint64_t>(stage));
    h = mix64(h ^ (std::uint64_t(std::uint32_t(x)) | (std::uint64_t(std::uint32_t(y)) << 32)));
    h = mix64(h ^ (std::uint64_t(sample) | (std::uint64_t(frame) << 32)));
    return h;
}

/// A short stream of numbers for one key. Cheap to create: make one per pixel and sample.
class Rng {
public:
    explicit constexpr Rng(std::uint64_t key) : m_state(key) {}

    constexpr std::uint64_t next_u64() {
        m_state += 0x9e3779b97f4a7c15ULL;
        return mix64(m_state);
    }
    /// Uniform in [0, 1) with 24 random bits (every float of that grid equally likely).
    constexpr float uniform() { return float(next_u64() >> 40) * 0x1.0p-24f; }
    /// Uniform in [0, 1) with 53 random bits.
    constexpr double uniform_double() { return double(next_u64() >> 11) * 0x1.0p-53; }

private:
    std::uint64_t m_state;
};

/// The stream for (seed, stage, pixel (x, y), sample, frame).
constexpr Rng rng_for(std::uint64_t seed, StageId stage, int x, int y, std::uint32_t sample = 0,
                      std::uint32_t frame = 0) {
    return Rng(hash_key(seed, stage, x, y, sample, frame));
}

}  // namespace sunshift
