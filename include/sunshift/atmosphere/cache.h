// The on-disk LUT cache: one EXR file per atmosphere, named by the hash of every setting.
//
// File: <dir>/atmosphere-<16 hex digits of settings_hash>.exr, uncompressed float samples,
// four parts: "transmittance" (width x height, 16 band channels), "scattering" and
// "single_mie" (nu * mu_s columns x mu * r rows, RGB: Bruneton's 3D packing of the 4D table)
// and "irradiance" (RGB). Attributes hold the key, the settings JSON, and an FNV-1a checksum of all
// samples. A file whose key, sizes or checksum do not match, or that cannot be read, is never
// used: the LUTs are recomputed and the file rewritten. Writes are atomic (temporary file +
// rename), so processes filling one shared cache never see each other's partial files, and a
// lock file per entry makes the first of them compute it while the others wait (io/file_lock.h).
#pragma once

#include <string>

#include <sunshift/atmosphere/luts.h>

namespace sunshift::atmosphere {

struct CacheSettings {
    std::string dir;     ///< cache folder; empty = no cache
    bool read = true;    ///< use a valid cached file
    bool write = true;   ///< store freshly computed LUTs
    /// Longest wait for another process computing the same file (io/cache_fill.h); after it
    /// this process computes on its own.
    double lock_timeout_s = 1800;
};

/// Path of the cache file for `settings` in `dir`.
std::string cache_path(const std::string& dir, const AtmosphereSettings& settings);

/// Load and verify a cache file; bad_input (with the reason) when it is missing, stale,
/// truncated or corrupt.
Status load_luts(const std::string& path, const AtmosphereSettings& settings, AtmosphereLuts& out);
/// Write `luts` to `path` atomically (creating its folder).
Status save_luts(const std::string& path, const AtmosphereLuts& luts);

/// What get_luts did.
struct CacheOutcome {
    bool loaded = false;    ///< taken from the cache
    bool waited = false;    ///< waited for another process filling the same file
    bool computed = false;  ///< precomputed now
    bool saved = false;     ///< written to the cache
    std::string path;       ///< the cache file (empty without a cache)
};

/// The LUTs for `settings`: from the cache when a valid file exists, else computed (and
/// saved). A rejected cache file is reported as a warning through ctx. Processes sharing the
/// folder fill each file once: a miss takes the file's lock and looks again before computing
/// (io/cache_fill.h), so the other tasks of a farm job wait and load it.
Status get_luts(AtmosphereLuts& out, const AtmosphereSettings& settings, const CacheSettings& cache,
                const ExecContext& ctx, const ProgressFn& progress = {},
                CacheOutcome* outcome = nullptr);

}  // namespace sunshift::atmosphere
