// Completeness checks of JPEG and PNG byte streams, made before decoding.
//
// JPEG (ITU T.81 marker syntax, annex B):
// A JPEG file is a sequence of markers 0xFF xx. SOI (D8) opens it and EOI (D9) closes it.
// Most markers carry a segment whose first two bytes give its length (including themselves).
// After SOS (DA) comes entropy-coded data, in which a literal 0xFF is stuffed as FF 00 and
// restart markers RST0..7 (D0..D7) may appear; any other marker ends the scan (progressive
// files have several scans). Fill bytes 0xFF may precede any marker.
//
// PNG (ISO/IEC 15948, section 5): an 8-byte signature, then chunks of a 4-byte big-endian
// length, a 4-byte type, the data and a 4-byte CRC, the last chunk being IEND.
#include "input.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <vector>

namespace sunshift::io::detail {

namespace {
std::vector<std::uint8_t> read_all(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(f)),
                                     std::istreambuf_iterator<char>());
}
}  // namespace

bool jpeg_stream_complete(const std::string& path) {
    const std::vector<std::uint8_t> b = read_all(path);
    const std::size_t n = b.size();
    if (n < 4 || b[0] != 0xFF || b[1] != 0xD8) return false;
    std::size_t i = 2;
    bool in_scan = false;
    while (i < n) {
        if (in_scan) {
            // Scan entropy-coded data for the next real marker.
            if (b[i] != 0xFF) {
                ++i;
                continue;
            }
            if (i + 1 >= n) return false;
            const std::uint8_t m = b[i + 1];
            if (m == 0x00 || (m >= 0xD0 && m <= 0xD7) || m == 0xFF) {
                i += (m == 0xFF) ? 1 : 2;
                continue;
            }
            in_scan = false;  // a marker: handled below
        }
        if (b[i] != 0xFF) return false;  // garbage where a marker must be
        while (i < n && b[i] == 0xFF) ++i;  // fill bytes
        if (i >= n) return false;
        const std::uint8_t m = b[i++];
        if (m == 0xD9) return true;  // EOI
        if (m == 0x01 || (m >= 0xD0 && m <= 0xD7)) continue;  // standalone markers
        if (i + 2 > n) return false;
        const std::size_t len = (std::size_t(b[i]) << 8) | b[i + 1];
        if (len < 2 || i + len > n) return false;
        i += len;
        if (m == 0xDA) in_scan = true;
    }
    return false;
}

bool png_stream_complete(const std::string& path) {
    const std::vector<std::uint8_t> b = read_all(path);
    static const std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    if (b.size() < 8 || !std::equal(kSignature, kSignature + 8, b.begin())) return false;
    std::size_t i = 8;
    while (i + 12 <= b.size()) {
        const std::size_t len = (std::size_t(b[i]) << 24) | (std::size_t(b[i + 1]) << 16) |
                                (std::size_t(b[i + 2]) << 8) | b[i + 3];
        const bool iend = b[i + 4] == 'I' && b[i + 5] == 'E' && b[i + 6] == 'N' && b[i + 7] == 'D';
        if (len > b.size() - i - 12) return false;  // chunk runs past the end of the file
        i += 12 + len;
        if (iend) return true;
    }
    return false;
}

}  // namespace sunshift::io::detail
