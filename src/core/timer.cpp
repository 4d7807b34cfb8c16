// StageTimings table formatting.
#include <sunshift/core/timer.h>

#include <algorithm>
#include <cstdio>

namespace sunshift {

void StageTimings::add(const std::string& stage, double ms) {
    for (auto& [name, value] : m_entries) {
        if (name == stage) {
            value += ms;
            return;
        }
    }
    m_entries.emplace_back(stage, ms);
}

double StageTimings::total_ms() const {
    double total = 0.0;
    for (const auto& e : m_entries) total += e.second;
    return total;
}

std::string StageTimings::table() const {
    std::size_t width = 5;  // "Total"
    for (const auto& e : m_entries) width = std::max(width, e.first.size());
    std::string out;
    char line[256];
    std::snprintf(line, sizeof line, "%-*s  %10s\n", int(width), "Operation", "Time (ms)");
    out += line;
    for (const auto& [name, ms] : m_entries) {
        std::snprintf(line, sizeof line, "%-*s  %10.2f\n", int(width), name.c_str(), ms);
        out += line;
    }
    std::snprintf(line, sizeof line, "%-*s  %10.2f\n", int(width), "Total", total_ms());
    out += line;
    return out;
}

}  // namespace sunshift
