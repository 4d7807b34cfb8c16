// ExecContext: how a stage may run (threads, tile size, seed) and where it reports messages.
//
// The CLI builds one ExecContext from ExecSettings and passes it down by const reference.
// It owns a TBB task arena sized to `threads`, so a render that was asked for 2 threads uses 2
// even on a 64-core node. The library never prints: warnings go to the context's log sink.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <sunshift/core/status.h>

namespace sunshift {

/// Execution settings shared by every stage.
struct ExecSettings {
    int threads = 0;         ///< worker threads; 0 = all cores. Range [0, 1024].
    int tile_size = 64;      ///< edge of the square tiles of the per-pixel executor. [8, 4096]
    std::uint64_t seed = 0;  ///< root of every counter-based random number (see rng.h)
};

/// Check ranges of ExecSettings; invalid_argument names the field.
Status validate(const ExecSettings& settings);

enum class LogLevel { debug, info, warning };
using LogFn = std::function<void(LogLevel, const std::string&)>;

/// Cancellation of long work, e.g. the editor's full-resolution refine that the next drag of
/// the sun stops at once. Copies share one state; cancel() may be called from any thread.
/// Work run through an ExecContext carrying the token (ExecContext::with_cancel) stops
/// spawning TBB tasks as soon as it is cancelled (TBB task-group cancellation), the tiled
/// executor skips the tiles not yet started, and the stage that notices returns
/// Status::cancelled: its outputs are then incomplete and must be thrown away.
class CancelToken {
public:
    CancelToken();
    void cancel() const;
    bool cancelled() const;

    struct State;  // src/core/exec.cpp
    const std::shared_ptr<State>& state() const { return m_state; }

private:
    std::shared_ptr<State> m_state;
};

class ExecContext {
public:
    /// All cores, 64-pixel tiles, seed 0, messages dropped.
    ExecContext();
    /// Settings must have passed validate(); `log` may be empty (messages are dropped).
    explicit ExecContext(const ExecSettings& settings, LogFn log = {});

    const ExecSettings& settings() const { return m_settings; }
    int threads() const { return m_threads; }  ///< resolved count, >= 1
    int tile_size() const { return m_settings.tile_size; }
    std::uint64_t seed() const { return m_settings.seed; }

    void log(LogLevel level, const std::string& message) const;
    void warn(const std::string& message) const { log(LogLevel::warning, message); }

    /// Run `fn` inside this context's task arena (so nested TBB work uses only its threads).
    /// With a cancel token, inside a task group bound to the token's TBB context.
    void run(const std::function<void()>& fn) const;

    /// The same context (settings, arena, log) whose work `token` can cancel.
    ExecContext with_cancel(const CancelToken& token) const;
    /// Whether this context's token was cancelled (false without one).
    bool cancelled() const;

    class Arena;  // wraps tbb::task_arena (src/core/exec.cpp)

private:
    ExecSettings m_settings;
    int m_threads = 1;
    std::shared_ptr<Arena> m_arena;
    LogFn m_log;
    std::shared_ptr<CancelToken::State> m_cancel;
};

/// Number of hardware threads available to this process (>= 1).
int hardware_threads();

}  // namespace sunshift
