// ExecContext and the tiled executor (TBB task arena + parallel_for over tile indices).
#include <sunshift/core/exec.h>
#include <sunshift/core/parallel.h>

#include <algorithm>
#include <atomic>
#include <string>
#include <thread>

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

namespace sunshift {

class ExecContext::Arena {
public:
    explicit Arena(int threads) : arena(threads) {}
    tbb::task_arena arena;
};

// The token's TBB context is isolated: it is the root of the work run under it, and cancelling
// it cancels every algorithm started inside (their default contexts are bound to it), never
// the caller's.
struct CancelToken::State {
    tbb::task_group_context context{tbb::task_group_context::isolated};
    std::atomic<bool> flag{false};
};

CancelToken::CancelToken() : m_state(std::make_shared<State>()) {}

void CancelToken::cancel() const {
    m_state->flag.store(true, std::memory_order_release);
    m_state->context.cancel_group_execution();
}

bool CancelToken::cancelled() const { return m_state->flag.load(std::memory_order_acquire); }

int hardware_threads() {
    const int n = tbb::info::default_concurrency();
    return std::max(1, n);
}

Status validate(const ExecSettings& s) {
    if (s.threads < 0 || s.threads > 1024)
        return Status::invalid_argument("threads must be in [0, 1024] (0 = all cores), got " +
                                        std::to_string(s.threads));
    if (s.tile_size < 8 || s.tile_size > 4096)
        return Status::invalid_argument("tile size must be in [8, 4096] pixels, got " +
                                        std::to_string(s.tile_size));
    return Status::ok();
}

ExecContext::ExecContext() : ExecContext(ExecSettings{}) {}

ExecContext::ExecContext(const ExecSettings& settings, LogFn log)
    : m_settings(settings), m_log(std::move(log)) {
    m_threads = settings.threads > 0 ? settings.threads : hardware_threads();
    m_settings.tile_size = std::clamp(settings.tile_size, 8, 4096);
    if (m_threads > 1) m_arena = std::make_shared<Arena>(m_threads);
}

void ExecContext::log(LogLevel level, const std::string& message) const {
    if (m_log) m_log(level, message);
}

void ExecContext::run(const std::function<void()>& fn) const {
    if (m_cancel) {
        if (cancelled()) return;
        const auto in_group = [&] {
            tbb::task_group group(m_cancel->context);
            group.run_and_wait(fn);
        };
        if (m_arena)
            m_arena->arena.execute(in_group);
        else
            fn();  // one thread: no arena (a task group would take every core); tiles check the flag
        return;
    }
    if (m_arena)
        m_arena->arena.execute(fn);
    else
        fn();
}

ExecContext ExecContext::with_cancel(const CancelToken& token) const {
    ExecContext c = *this;
    c.m_cancel = token.state();
    return c;
}

bool ExecContext::cancelled() const { return m_cancel && m_cancel->flag.load(std::memory_order_acquire); }

TileGrid::TileGrid(const Roi& domain, int tile_size)
    : m_domain(domain), m_tile_size(std::max(1, tile_size)) {
    m_cols = domain.empty() ? 0 : (domain.width() + m_tile_size - 1) / m_tile_size;
    m_rows = domain.empty() ? 0 : (domain.height() + m_tile_size - 1) / m_tile_size;
}

Tile TileGrid::tile(int index) const {
    const int tx = index % m_cols, ty = index / m_cols;
    Tile t;
    t.index = index;
    t.roi.x0 = m_domain.x0 + tx * m_tile_size;
    t.roi.y0 = m_domain.y0 + ty * m_tile_size;
    t.roi.x1 = std::min(t.roi.x0 + m_tile_size, m_domain.x1);
    t.roi.y1 = std::min(t.roi.y0 + m_tile_size, m_domain.y1);
    return t;
}

// Tiles are distributed one at a time (grain 1, simple_partitioner) so that TBB's work
// stealing balances uneven tiles (sky vs. foreground); which thread runs a tile never
// affects its pixels.
void parallel_tiles(const TileGrid& grid, const ExecContext& ctx,
                    FunctionRef<void(const Tile&)> kernel) {
    const int n = grid.size();
    if (n == 0) return;
    if (n == 1 || ctx.threads() == 1) {
        for (int i = 0; i < n && !ctx.cancelled(); ++i) kernel(grid.tile(i));
        return;
    }
    ctx.run([&] {
        tbb::parallel_for(
            tbb::blocked_range<int>(0, n, 1),
            [&](const tbb::blocked_range<int>& r) {
                for (int i = r.begin(); i != r.end(); ++i)
                    if (!ctx.cancelled()) kernel(grid.tile(i));
            },
            tbb::simple_partitioner());
    });
}

void parallel_tiles(const Roi& domain, const ExecContext& ctx,
                    FunctionRef<void(const Tile&)> kernel) {
    parallel_tiles(TileGrid(domain, ctx.tile_size()), ctx, kernel);
}

}  // namespace sunshift
