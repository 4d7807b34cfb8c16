// LUT cache files (see include/sunshift/atmosphere/cache.h).
#include <sunshift/atmosphere/cache.h>

#include <algorithm>
#include <bit>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputPart.h>
#include <OpenEXR/ImfMultiPartInputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenImageIO/imageio.h>

#include <Iex.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <sunshift/io/atomic_file.h>
#include <sunshift/io/cache_fill.h>

namespace sunshift::atmosphere {
namespace {

// FNV-1a-style hash over 64-bit words in four interleaved lanes (word i feeds lane i % 4),
// the lanes folded together at the end; a trailing odd float is folded in last. Four
// independent multiply chains run about four times faster than one (the checksum is
// part of every warm load); it only has to catch corruption, not resist attacks.
std::uint64_t fnv1a(std::uint64_t h, const LargeFloatVector& data) {
    const std::size_t n = data.size(), words = n / 2;
    std::uint64_t lane[4] = {h, h ^ 0x9e3779b97f4a7c15ULL, h ^ 0xbf58476d1ce4e5b9ULL,
                             h ^ 0x94d049bb133111ebULL};
    const auto mix = [](std::uint64_t x, std::uint64_t word) {
        x = (x ^ word) * 0x100000001b3ULL;
        return x ^ (x >> 29);
    };
    std::size_t w = 0;
    for (; w + 4 <= words; w += 4) {
        std::uint64_t v[4];
        std::memcpy(v, &data[2 * w], sizeof v);
        for (int k = 0; k < 4; ++k) lane[k] = mix(lane[k], v[k]);
    }
    for (; w < words; ++w) {
        std::uint64_t v;
        std::memcpy(&v, &data[2 * w], sizeof v);
        lane[w % 4] = mix(lane[w % 4], v);
    }
    h = mix(mix(mix(lane[0], lane[1]), lane[2]), lane[3]);
    if (n % 2 == 1) {
        std::uint32_t last;
        std::memcpy(&last, &data[n - 1], sizeof last);
        h = mix(h, last);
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

// A read-only memory map of a whole file as an OpenEXR input stream. OpenEXR reads an
// uncompressed scanline file one line per chunk; through its default stream that is a seek
// and a read system call per line (about 12 000 for the default tables, half the load time).
// Mapped, a line is a pointer into the page cache.
class MappedStream final : public Imf::IStream {
public:
    explicit MappedStream(const std::string& path) : Imf::IStream(path.c_str()) {
        const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) throw Iex::InputExc("cannot open");
        struct stat st {};
        if (::fstat(fd, &st) != 0 || st.st_size <= 0) {
            ::close(fd);
            throw Iex::InputExc("cannot stat, or empty");
        }
        m_size = std::uint64_t(st.st_size);
        void* p = ::mmap(nullptr, m_size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
        ::close(fd);
        if (p == MAP_FAILED) throw Iex::InputExc("cannot map");
        m_data = static_cast<char*>(p);
    }
    ~MappedStream() override { ::munmap(m_data, m_size); }
    bool isMemoryMapped() const override { return true; }
    bool read(char c[], int n) override {
        std::memcpy(c, take(n), std::size_t(n));
        return m_pos < m_size;
    }
    char* readMemoryMapped(int n) override { return take(n); }
    std::uint64_t tellg() override { return m_pos; }
    void seekg(std::uint64_t pos) override { m_pos = pos; }

private:
    char* take(int n) {
        if (n < 0 || m_pos > m_size || std::uint64_t(n) > m_size - m_pos)
            throw Iex::InputExc("unexpected end of file");
        char* p = m_data + m_pos;
        m_pos += std::uint64_t(n);
        return p;
    }
    char* m_data = nullptr;
    std::uint64_t m_size = 0, m_pos = 0;
};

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
    io::AtomicFile file;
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
    // Read through OpenEXR directly, straight into our arrays: OIIO's generic path converts
    // per scanline through its own buffers and read the 26 MB of the default tables at about
    // 140 MB/s; a frame buffer aimed at our storage is a plain copy of the uncompressed lines.
    const Shapes sh = shapes(settings);
    const std::string key = hex(settings_hash(settings));
    AtmosphereLuts l;
    l.settings = settings;
    l.model = make_model(settings);
    constexpr int kParts = 4;
    const int want[kParts][3] = {{sh.tw, sh.th, kBands}, {sh.sw, sh.sh, 3}, {sh.sw, sh.sh, 3}, {sh.iw, sh.ih, 3}};
    LargeFloatVector* parts[kParts] = {&l.transmittance, &l.scattering, &l.single_mie, &l.irradiance};
    std::string stored_sum;
    try {
        // One thread: the parts are uncompressed, so decoding is a copy and a pool only adds
        // hand-offs.
        MappedStream stream(path);
        Imf::MultiPartInputFile file(stream, 1);
        if (file.parts() != kParts) return Status::bad_input(path + ": cache file does not have 4 parts");
        for (int i = 0; i < kParts; ++i) {
            const Imf::Header& header = file.header(i);
            const auto* key_attr = header.findTypedAttribute<Imf::StringAttribute>("sunshift:lut_key");
            const auto* sum_attr = header.findTypedAttribute<Imf::StringAttribute>("sunshift:checksum");
            if (!key_attr || key_attr->value() != key || !sum_attr)
                return Status::bad_input(path + ": cache key does not match the settings");
            const Imath::Box2i dw = header.dataWindow();
            const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
            const int nch = want[i][2];
            const std::vector<std::string> names = channel_names(nch);
            int found = 0;
            for (auto c = header.channels().begin(); c != header.channels().end(); ++c, ++found)
                if (found >= nch || names[found] != c.name() || c.channel().type != Imf::FLOAT)
                    return Status::bad_input(path + ": cache table sizes do not match the settings");
            if (w != want[i][0] || h != want[i][1] || found != nch)
                return Status::bad_input(path + ": cache table sizes do not match the settings");
            stored_sum = sum_attr->value();
            parts[i]->resize(std::size_t(w) * h * nch);
            // Slices address pixel (x, y) at base + x * xStride + y * yStride, data window
            // origin included.
            char* base = reinterpret_cast<char*>(parts[i]->data());
            const std::size_t xs = sizeof(float) * nch, ys = xs * w;
            base -= dw.min.x * std::ptrdiff_t(xs) + dw.min.y * std::ptrdiff_t(ys);
            Imf::InputPart part(file, i);
            if (header.compression() == Imf::NO_COMPRESSION && std::endian::native == std::endian::little) {
                // Our own files: each chunk is one scanline stored channel by channel
                // (little-endian floats). Interleave it straight into the table; OpenEXR's
                // generic strided copy was a third of the load time.
                const std::size_t line_bytes = std::size_t(w) * nch * sizeof(float);
                float* dst = parts[i]->data();
                for (int y = dw.min.y; y <= dw.max.y; ++y, dst += std::size_t(w) * nch) {
                    const char* raw = nullptr;
                    int raw_size = 0;
                    part.rawPixelData(y, raw, raw_size);
                    if (raw_size < 0 || std::size_t(raw_size) != line_bytes)
                        return Status::bad_input(path + ": corrupt cache file (bad scanline size)");
                    for (int c = 0; c < nch; ++c) {
                        const char* src = raw + std::size_t(c) * w * sizeof(float);
                        for (int x = 0; x < w; ++x)
                            std::memcpy(dst + std::size_t(x) * nch + c, src + std::size_t(x) * sizeof(float), sizeof(float));
                    }
                }
            } else {
                Imf::FrameBuffer fb;
                for (int c = 0; c < nch; ++c)
                    fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys));
                part.setFrameBuffer(fb);
                part.readPixels(dw.min.y, dw.max.y);
            }
        }
    } catch (const std::exception& e) {
        return Status::bad_input(path + ": corrupt cache file (" + e.what() + ")");
    }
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
    io::CacheFillSettings fill;
    fill.read = cache.read;
    fill.write = cache.write;
    fill.lock_timeout_s = cache.lock_timeout_s;
    io::CacheFillOutcome f;
    SUNSHIFT_RETURN_IF_ERROR(io::fill_cache_entry(
        o.path, fill, ctx, [&] { return load_luts(o.path, settings, out); },
        [&] { return build_luts(out, settings, ctx, progress); }, [&] { return save_luts(o.path, out); }, f));
    o.loaded = f.loaded;
    o.waited = f.waited;
    o.computed = f.computed;
    o.saved = f.saved;
    return Status::ok();
}

}  // namespace sunshift::atmosphere
