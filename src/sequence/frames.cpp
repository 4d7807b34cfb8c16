// Frame selection and file names of a sequence (include/sunshift/sequence/frames.h).
#include <sunshift/sequence/frames.h>

#include <cstdio>
#include <cstdlib>

namespace sunshift::sequence {
namespace {

bool parse_int(const std::string& s, int& out) {
    if (s.empty() || s.size() > 9) return false;
    for (char c : s)
        if (c < '0' || c > '9') return false;
    out = std::atoi(s.c_str());
    return true;
}

}  // namespace

Status parse_frame_range(const std::string& text, FrameRange& out) {
    const auto bad = [&] {
        return Status::invalid_argument("--frames '" + text + "': want N, A-B or A-B:STEP (frames >= 0, A <= B)");
    };
    FrameRange r;
    std::string body = text;
    const std::size_t colon = text.find(':');
    if (colon != std::string::npos) {
        if (!parse_int(text.substr(colon + 1), r.step) || r.step < 1) return bad();
        body = text.substr(0, colon);
    }
    const std::size_t dash = body.find('-');
    if (dash == std::string::npos) {
        if (!parse_int(body, r.first) || colon != std::string::npos) return bad();
        r.last = r.first;
    } else if (!parse_int(body.substr(0, dash), r.first) || !parse_int(body.substr(dash + 1), r.last) ||
               r.last < r.first) {
        return bad();
    }
    out = r;
    return Status::ok();
}

std::vector<int> frames_of(const FrameRange& r) {
    std::vector<int> f;
    for (int n = r.first; n <= r.last; n += r.step) f.push_back(n);
    return f;
}

Status chunk_of(const std::vector<int>& frames, int k, int n, std::vector<int>& out) {
    if (n < 1 || k < 1 || k > n)
        return Status::invalid_argument("--chunk K/N needs 1 <= K <= N, got " + std::to_string(k) + "/" +
                                        std::to_string(n));
    // Chunk k holds frames [start, start + size): size = q + (k <= r), start = (k-1) q + min(k-1, r).
    const int total = int(frames.size()), q = total / n, r = total % n;
    const int size = q + (k <= r ? 1 : 0), start = (k - 1) * q + std::min(k - 1, r);
    out.assign(frames.begin() + start, frames.begin() + start + size);
    return Status::ok();
}

std::vector<int> array_task_frames(const std::vector<int>& frames, int task_id, int step) {
    std::vector<int> out;
    for (int f : frames)
        if (f >= task_id && f <= task_id + std::max(1, step) - 1) out.push_back(f);
    return out;
}

Status frame_path(const std::string& pattern, int frame, std::string& out) {
    const std::size_t hash = pattern.find('#');
    const std::size_t pct = pattern.find('%');
    if (hash != std::string::npos && pct == std::string::npos) {
        std::size_t end = hash;
        while (end < pattern.size() && pattern[end] == '#') ++end;
        if (pattern.find('#', end) != std::string::npos)
            return Status::invalid_argument("output pattern '" + pattern + "' has more than one run of #");
        char num[32];
        std::snprintf(num, sizeof num, "%0*d", int(end - hash), frame);
        out = pattern.substr(0, hash) + num + pattern.substr(end);
        return Status::ok();
    }
    if (pct != std::string::npos && hash == std::string::npos) {
        // One %d or %0Nd and no other conversion.
        std::size_t i = pct + 1;
        int width = 0;
        bool zero = false;
        if (i < pattern.size() && pattern[i] == '0') {
            zero = true;
            ++i;
        }
        while (i < pattern.size() && pattern[i] >= '0' && pattern[i] <= '9') width = width * 10 + (pattern[i++] - '0');
        if (i >= pattern.size() || pattern[i] != 'd' || width > 12 || pattern.find('%', i) != std::string::npos)
            return Status::invalid_argument("output pattern '" + pattern + "': want one %d or %0Nd (or a run of #)");
        char num[32];
        std::snprintf(num, sizeof num, zero ? "%0*d" : "%*d", width, frame);
        out = pattern.substr(0, pct) + num + pattern.substr(i + 1);
        return Status::ok();
    }
    return Status::invalid_argument("output pattern '" + pattern +
                                    "' needs the frame number: a run of # (frame.####.png) or %04d");
}

}  // namespace sunshift::sequence
