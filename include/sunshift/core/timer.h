// StageTimings: wall-clock time of each pipeline stage, for the CLI's --timings table.
#pragma once

#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace sunshift {

class StageTimings {
public:
    /// Record `ms` milliseconds for `stage` (a stage recorded twice accumulates).
    void add(const std::string& stage, double ms);
    const std::vector<std::pair<std::string, double>>& entries() const { return m_entries; }
    double total_ms() const;
    /// A two-column table "stage  time (ms)" with a total line, as the paper's table 1.
    std::string table() const;

private:
    std::vector<std::pair<std::string, double>> m_entries;
};

/// Times a scope and adds it to a StageTimings (if not null) when it ends.
class ScopedTimer {
public:
    ScopedTimer(StageTimings* timings, std::string stage)
        : m_timings(timings), m_stage(std::move(stage)), m_start(std::chrono::steady_clock::now()) {}
    ~ScopedTimer() {
        if (m_timings) {
            const auto end = std::chrono::steady_clock::now();
            m_timings->add(m_stage, std::chrono::duration<double, std::milli>(end - m_start).count());
        }
    }
    ScopedTimer(const ScopedTimer&) = delete;
    ScopedTimer& operator=(const ScopedTimer&) = delete;

private:
    StageTimings* m_timings;
    std::string m_stage;
    std::chrono::steady_clock::time_point m_start;
};

}  // namespace sunshift
