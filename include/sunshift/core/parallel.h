// The tiled executor: every per-pixel loop of sunshift runs through parallel_tiles().
//
// A domain (Roi) is cut into square tiles of ExecContext::tile_size() pixels, numbered in row
// order. The cut depends only on the domain and the tile size, never on the thread count, and
// each tile is handed to exactly one call of the kernel, which writes only its tile's pixels.
// So a kernel whose pixels are pure functions of their inputs (and of counter-based random
// numbers, rng.h) gives the same bits for any number of threads.
//
// Reductions (sums, moments, histograms) use deterministic_reduce(): per-tile partials on a
// FIXED reduction grid of kReduceTileSize pixels, combined in tile-index order on one thread.
// The grid is independent of the user's --tile-size too, so a mean is bit-identical for every
// thread count and tile size. Accumulate partials in double.
#pragma once

#include <vector>

#include <sunshift/core/exec.h>
#include <sunshift/core/function_ref.h>
#include <sunshift/core/roi.h>

namespace sunshift {

/// One tile of a TileGrid: its pixels and its row-order index.
struct Tile {
    Roi roi;
    int index = 0;
};

/// The row-order cut of a domain into tiles of `tile_size` (the last row/column may be
/// smaller).
class TileGrid {
public:
    TileGrid(const Roi& domain, int tile_size);
    int size() const { return m_cols * m_rows; }
    int cols() const { return m_cols; }
    int rows() const { return m_rows; }
    Tile tile(int index) const;

private:
    Roi m_domain;
    int m_tile_size;
    int m_cols;
    int m_rows;
};

/// Edge of the reduction grid used by deterministic_reduce (fixed; see the file comment).
inline constexpr int kReduceTileSize = 64;

/// Call `kernel` once for every tile of `grid`, in parallel inside ctx's arena. Exceptions
/// thrown by the kernel propagate to the caller.
void parallel_tiles(const TileGrid& grid, const ExecContext& ctx,
                    FunctionRef<void(const Tile&)> kernel);

/// Same, on the grid of `domain` cut at ctx.tile_size().
void parallel_tiles(const Roi& domain, const ExecContext& ctx,
                    FunctionRef<void(const Tile&)> kernel);

/// Deterministic map-reduce over `domain`: `map(const Roi&) -> T` computes one tile's
/// partial, `combine(T, T) -> T` folds them in tile order starting from `identity`.
template <class T, class MapFn, class CombineFn>
T deterministic_reduce(const Roi& domain, const ExecContext& ctx, T identity, MapFn&& map,
                       CombineFn&& combine) {
    const TileGrid grid(domain, kReduceTileSize);
    std::vector<T> partial(std::size_t(grid.size()), identity);
    parallel_tiles(grid, ctx, [&](const Tile& t) { partial[std::size_t(t.index)] = map(t.roi); });
    T acc = identity;
    for (const T& p : partial) acc = combine(acc, p);
    return acc;
}

}  // namespace sunshift
