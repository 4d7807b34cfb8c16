// Vegetation test of the analysis stage (sky mask, sky extension): green foliage is never sky.
#pragma once

namespace sunshift::analysis::detail {

/// Vegetation: green above both red and blue by 5 % (display or linear values alike; the
/// sky and grey cloud never are, foliage nearly always is). T is float or double.
template <class T> inline bool is_green(T r, T g, T b) {
    return g > T(1.05) * r && g > T(1.05) * b;
}

}  // namespace sunshift::analysis::detail
