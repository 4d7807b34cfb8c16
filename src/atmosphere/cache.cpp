// LUT cache files (see include/sunshift/atmosphere/cache.h).
#include <sunshift/atmosphere/cache.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <OpenImageIO/imageio.h>

#include "io/atomic_file.h"

namespace sunshift::atmosphere {
namespace {

// FNV-1a over 64-bit words (two floats at a time; a trailing float alone), then mixed.
std::uint64_t fnv1a(std::uint64_t h, const LargeFloatVector& data) {
    const std::size_t n = data.size();
    for (std::size_t i = 0; i + 1 < n; i += 2) {
        std::uint64_t word;
        std::memcpy(&word, &data[i], sizeof word);
        h = (h ^ word) * 0x100000001b3ULL;
        h ^= h >> 29;
    }
    if (n % 2 == 1) {
        std::uint32_t last;
        std::memcpy(&last, &data[n - 1], sizeof last);
        h = (h ^ last) * 0x100000001b3ULL;
    }
    return h;
}

std::uint64_t checksum(const AtmosphereLuts& l) {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    h = fnv1a(h, l.transmittance);
    h = fnv1a(h, l.scattering);
    h = fnv1a(h, l.single_mie);
    return fnv1a(h, l.irradiance);
}

std::string hex(std::uint64_t v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
    return buf;
}

struct Shapes {
    int tw, th, sw, sh, iw, ih;
};
Shapes shapes(const AtmosphereSettings& s) {
    return {s.transmittance_width, s.transmittance_height, s.scattering_nu * s.scattering_mu_s,
            s.scattering_mu * s.scattering_r, s.irradiance_width, s.irradiance_height};
}

std::vector<std::string> channel_names(int n) {
    std::vector<std::string> names;
    for (int c = 0; c < n; ++c) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "v%02d", c % 100);
        names.push_back(buf);
    }
    return names;
}

}  // namespace

std::string cache_path(const std::string& dir, const AtmosphereSettings& settings) {
    return (std::filesystem::path(dir) / ("atmosphere-" + hex(settings_hash(settings)) + ".exr"))
        .string();
}

Status save_luts(const std::string& path, const AtmosphereLuts& l) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path parent = fs::path(path).parent_path();
    if (!parent.empty()) fs::create_directories(parent, ec);
    if (ec) return Status::io_error(path + ": cannot create the cache folder: " + ec.message());
    const Shapes sh = shapes(l.settings);
    constexpr int kParts = 4;
    OIIO::ImageSpec specs[kParts] = {
        OIIO::ImageSpec(sh.tw, sh.th, kBands, OIIO::TypeDesc::FLOAT),
        OIIO::ImageSpec(sh.sw, sh.sh, 3, OIIO::TypeDesc::FLOAT),
        OIIO::ImageSpec(sh.sw, sh.sh, 3, OIIO::TypeDesc::FLOAT),
        OIIO::ImageSpec(sh.iw, sh.ih, 3, OIIO::TypeDesc::FLOAT),
    };
    const char* names[kParts] = {"transmittance", "scattering", "single_mie", "irradiance"};
    // Every part of a multi-part EXR must share one display window.
    const int full_w = std::max({sh.tw, sh.sw, sh.iw}), full_h = std::max({sh.th, sh.sh, sh.ih});
    for (int i = 0; i < kParts; ++i) {
        // OpenEXR stores channels sorted by name: zero-padded names keep our order.
        specs[i].channelnames = channel_names(specs[i].nchannels);
        specs[i].alpha_channel = -1;
        specs[i].full_x = specs[i].full_y = 0;
        specs[i].full_width = full_w;
        specs[i].full_height = full_h;
        // Uncompressed: the tables are noise-like floats that ZIP barely shrinks, and the
        // cache must load in a few tens of milliseconds.
        specs[i].attribute("compression", "none");
        specs[i].attribute("oiio:subimagename", names[i]);
        specs[i].attribute("sunshift:lut_key", hex(settings_hash(l.settings)));
        specs[i].attribute("sunshift:checksum", hex(checksum(l)));
        specs[i].attribute("sunshift:atmosphere", to_json(l.settings));
    }
    io::detail::AtomicFile file;
    SUNSHIFT_RETURN_IF_ERROR(file.open(path));
    auto out = OIIO::ImageOutput::create("openexr");
    if (!out || !out->supports("multiimage"))
        return Status::internal(path + ": OpenEXR writer without multi-part support");
    const float* data[kParts] = {l.transmittance.data(), l.scattering.data(), l.single_mie.data(),
                                 l.irradiance.data()};
    for (int i = 0; i < kParts; ++i) {
        const bool ok = i == 0 ? out->open(file.temp_path(), kParts, specs)
                               : out->open(file.temp_path(), specs[i], OIIO::ImageOutput::AppendSubimage);
        if (!ok || !out->write_image(OIIO::TypeDesc::FLOAT, data[i]))
            return Status::io_error(path + ": cannot write the LUT cache: " + out->geterror());
    }
    if (!out->close()) return Status::io_error(path + ": cannot write the LUT cache: " + out->geterror());
    return file.commit();
}

Status load_luts(const std::string& path, const AtmosphereSettings& settings, AtmosphereLuts& out) {
    if (!std::filesystem::exists(path)) return Status::bad_input(path + ": not in the cache");
    auto in = OIIO::ImageInput::open(path);
    if (!in) return Status::bad_input(path + ": unreadable cache file (" + OIIO::geterror() + ")");
    const Shapes sh = shapes(settings);
    const std::string key = hex(settings_hash(settings));
    AtmosphereLuts l;
    l.settings = settings;
    l.model = make_model(settings);
    constexpr int kParts = 4;
    const int want[kParts][3] = {{sh.tw, sh.th, kBands}, {sh.sw, sh.sh, 3}, {sh.sw, sh.sh, 3}, {sh.iw, sh.ih, 3}};
    LargeFloatVector* parts[kParts] = {&l.transmittance, &l.scattering, &l.single_mie, &l.irradiance};
    std::string stored_sum;
    for (int i = 0; i < kParts; ++i) {
        if (!in->seek_subimage(i, 0)) return Status::bad_input(path + ": cache file lacks part " + std::to_string(i));
        const OIIO::ImageSpec& spec = in->spec();
        if (spec.get_string_attribute("sunshift:lut_key") != key)
            return Status::bad_input(path + ": cache key does not match the settings");
        if (spec.width != want[i][0] || spec.height != want[i][1] || spec.nchannels != want[i][2] ||
            spec.channelnames != channel_names(want[i][2]))
            return Status::bad_input(path + ": cache table sizes do not match the settings");
        stored_sum = spec.get_string_attribute("sunshift:checksum");
        parts[i]->resize(std::size_t(spec.width) * spec.height * spec.nchannels);
        if (!in->read_image(i, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, parts[i]->data()) ||
            in->has_error())
            return Status::bad_input(path + ": corrupt cache file (" + in->geterror() + ")");
    }
    in->close();
    if (hex(checksum(l)) != stored_sum)
        return Status::bad_input(path + ": cache checksum mismatch (corrupt file)");
    out = std::move(l);
    return Status::ok();
}

Status get_luts(AtmosphereLuts& out, const AtmosphereSettings& settings, const CacheSettings& cache,
                const ExecContext& ctx, const ProgressFn& progress, CacheOutcome* outcome) {
    SUNSHIFT_RETURN_IF_ERROR(validate(settings));
    CacheOutcome local;
    CacheOutcome& o = outcome ? *outcome : local;
    o = CacheOutcome{};
    if (!cache.dir.empty()) o.path = cache_path(cache.dir, settings);
    if (!o.path.empty() && cache.read) {
        const Status s = load_luts(o.path, settings, out);
        if (s.is_ok()) {
            o.loaded = true;
            return Status::ok();
        }
        if (std::filesystem::exists(o.path)) ctx.warn(s.message() + "; recomputing");
    }
    SUNSHIFT_RETURN_IF_ERROR(build_luts(out, settings, ctx, progress));
    o.computed = true;
    if (!o.path.empty() && cache.write) {
        const Status s = save_luts(o.path, out);
        if (s.is_ok())
            o.saved = true;
        else
            ctx.warn(s.message() + " (continuing without the cache)");
    }
    return Status::ok();
}

}  // namespace sunshift::atmosphere
