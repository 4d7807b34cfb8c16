// The cloud-noise cache file (include/sunshift/clouds/noise.h): a 64-byte header and the
// three textures' bytes, under the atmosphere cache's rules (key in the name and the header,
// checksum of the payload, atomic write).
#include <sunshift/clouds/noise.h>

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

#include <sunshift/core/rng.h>
#include <sunshift/io/atomic_file.h>
#include <sunshift/io/cache_fill.h>

namespace sunshift::clouds {
namespace {

// Bump when the generator changes what it makes: the key changes and old files are ignored.
constexpr std::uint32_t kGeneratorVersion = 1;
constexpr char kMagic[8] = {'S', 'S', 'N', 'O', 'I', 'S', 'E', '1'};

struct Header {
    char magic[8];
    std::uint32_t version, shape_size, detail_size, curl_size;
    std::uint64_t key, checksum, payload_bytes;
    std::uint8_t pad[16];
};
static_assert(sizeof(Header) == 64);

// FNV-1a-style mix over 64-bit words in four interleaved lanes (four independent multiply
// chains: the checksum is part of every warm load), the tail bytes folded in last.
std::uint64_t checksum_bytes(std::uint64_t h, const std::uint8_t* data, std::size_t n) {
    std::uint64_t lane[4] = {h, h ^ 0x9e3779b97f4a7c15ULL, h ^ 0xbf58476d1ce4e5b9ULL, h ^ 0x94d049bb133111ebULL};
    const auto mix = [](std::uint64_t x, std::uint64_t word) {
        x = (x ^ word) * 0x100000001b3ULL;
        return x ^ (x >> 29);
    };
    std::size_t i = 0;
    for (; i + 32 <= n; i += 32) {
        std::uint64_t v[4];
        std::memcpy(v, data + i, sizeof v);
        for (int k = 0; k < 4; ++k) lane[k] = mix(lane[k], v[k]);
    }
    h = mix(mix(mix(lane[0], lane[1]), lane[2]), lane[3]);
    for (; i < n; ++i) h = mix(h, data[i]);
    return h;
}

std::uint64_t checksum(const NoiseTextures& t) {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    h = checksum_bytes(h, t.shape.data(), t.shape.size());
    h = checksum_bytes(h, t.detail.data(), t.detail.size());
    return checksum_bytes(h, t.curl.data(), t.curl.size());
}

std::size_t payload(const NoiseSettings& s) {
    const std::size_t n = std::size_t(s.shape_size), m = std::size_t(s.detail_size), k = std::size_t(s.curl_size);
    return n * n * n * 4 + m * m * m * 3 + k * k * 3;
}

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

std::uint64_t noise_key(const NoiseSettings& s) {
    std::uint64_t h = mix64(s.seed ^ 0x6e6f697365ULL);
    for (std::uint64_t v : {std::uint64_t(kGeneratorVersion), std::uint64_t(s.shape_size), std::uint64_t(s.detail_size),
                            std::uint64_t(s.curl_size)})
        h = mix64(h ^ v);
    return h;
}

std::string noise_cache_path(const std::string& dir, const NoiseSettings& s) {
    char name[64];
    std::snprintf(name, sizeof name, "cloud-noise-%016" PRIx64 ".bin", noise_key(s));
    return (std::filesystem::path(dir) / name).string();
}

Status save_noise(const std::string& path, const NoiseTextures& t) {
    const std::filesystem::path folder = std::filesystem::path(path).parent_path();
    std::error_code ec;
    if (!folder.empty()) std::filesystem::create_directories(folder, ec);
    io::AtomicFile file;
    SUNSHIFT_RETURN_IF_ERROR(file.open(path));
    Header h{};
    std::memcpy(h.magic, kMagic, sizeof kMagic);
    h.version = kGeneratorVersion;
    h.shape_size = std::uint32_t(t.settings.shape_size);
    h.detail_size = std::uint32_t(t.settings.detail_size);
    h.curl_size = std::uint32_t(t.settings.curl_size);
    h.key = noise_key(t.settings);
    h.checksum = checksum(t);
    h.payload_bytes = payload(t.settings);
    {
        std::unique_ptr<std::FILE, FileCloser> f(std::fopen(file.temp_path().c_str(), "wb"));
        if (!f) return Status::io_error(path + ": cannot write the cloud-noise cache");
        bool ok = std::fwrite(&h, sizeof h, 1, f.get()) == 1;
        ok = ok && std::fwrite(t.shape.data(), 1, t.shape.size(), f.get()) == t.shape.size();
        ok = ok && std::fwrite(t.detail.data(), 1, t.detail.size(), f.get()) == t.detail.size();
        ok = ok && std::fwrite(t.curl.data(), 1, t.curl.size(), f.get()) == t.curl.size();
        ok = ok && std::fflush(f.get()) == 0;
        if (!ok) return Status::io_error(path + ": cannot write the cloud-noise cache");
    }
    return file.commit();
}

Status load_noise(const std::string& path, const NoiseSettings& s, NoiseTextures& out) {
    SUNSHIFT_RETURN_IF_ERROR(validate(s));
    std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
    if (!f) return Status::bad_input(path + ": no cloud-noise cache file");
    Header h{};
    if (std::fread(&h, sizeof h, 1, f.get()) != 1 || std::memcmp(h.magic, kMagic, sizeof kMagic) != 0)
        return Status::bad_input(path + ": not a cloud-noise cache file");
    if (h.key != noise_key(s) || h.version != kGeneratorVersion)
        return Status::bad_input(path + ": cloud-noise cache made for other settings or another version");
    if (h.shape_size != std::uint32_t(s.shape_size) || h.detail_size != std::uint32_t(s.detail_size) ||
        h.curl_size != std::uint32_t(s.curl_size) || h.payload_bytes != payload(s))
        return Status::bad_input(path + ": cloud-noise cache sizes do not match");
    NoiseTextures t;
    t.settings = s;
    t.shape.resize(std::size_t(s.shape_size) * s.shape_size * s.shape_size * 4);
    t.detail.resize(std::size_t(s.detail_size) * s.detail_size * s.detail_size * 3);
    t.curl.resize(std::size_t(s.curl_size) * s.curl_size * 3);
    bool ok = std::fread(t.shape.data(), 1, t.shape.size(), f.get()) == t.shape.size();
    ok = ok && std::fread(t.detail.data(), 1, t.detail.size(), f.get()) == t.detail.size();
    ok = ok && std::fread(t.curl.data(), 1, t.curl.size(), f.get()) == t.curl.size();
    if (!ok) return Status::bad_input(path + ": cloud-noise cache truncated");
    if (std::fgetc(f.get()) != EOF) return Status::bad_input(path + ": cloud-noise cache has trailing bytes");
    if (checksum(t) != h.checksum) return Status::bad_input(path + ": cloud-noise cache checksum mismatch (corrupt file)");
    out = std::move(t);
    return Status::ok();
}

Status get_noise(NoiseTextures& out, const NoiseSettings& s, const std::string& dir, bool read, bool write,
                 const ExecContext& ctx, NoiseCacheOutcome* outcome) {
    SUNSHIFT_RETURN_IF_ERROR(validate(s));
    NoiseCacheOutcome local;
    NoiseCacheOutcome& o = outcome ? *outcome : local;
    o = NoiseCacheOutcome{};
    if (!dir.empty()) o.path = noise_cache_path(dir, s);
    io::CacheFillSettings fill;
    fill.read = read;
    fill.write = write;
    io::CacheFillOutcome f;
    SUNSHIFT_RETURN_IF_ERROR(io::fill_cache_entry(
        o.path, fill, ctx, [&] { return load_noise(o.path, s, out); }, [&] { return generate_noise(out, s, ctx); },
        [&] { return save_noise(o.path, out); }, f));
    o.loaded = f.loaded;
    o.waited = f.waited;
    o.generated = f.computed;
    o.saved = f.saved;
    return Status::ok();
}

}  // namespace sunshift::clouds
