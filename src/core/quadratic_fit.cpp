// The 6 x 6 normal equations of QuadraticFit3, three right-hand sides at once.
#include <sunshift/core/quadratic_fit.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace sunshift {

// Gaussian elimination with partial pivoting on A X = B (A symmetric positive semidefinite,
// row-major 6 x 6; B and X row-major 6 x 3), after a ridge of 1e-9 of the mean diagonal (a
// fit whose samples lie on a line is then still defined). False when A is singular even so.
bool QuadraticFit3::solve() {
    double a[36], b[18];
    std::copy(m_ata, m_ata + 36, a);
    std::copy(m_atb, m_atb + 18, b);
    double trace = 0.0;
    for (int i = 0; i < 6; ++i) trace += a[7 * i];
    m_solved = false;
    std::fill(m_coef, m_coef + 18, 0.0);
    if (!(trace > 0.0)) return false;
    for (int i = 0; i < 6; ++i) a[7 * i] += 1e-9 * trace / 6.0;
    for (int col = 0; col < 6; ++col) {
        int piv = col;
        for (int r = col + 1; r < 6; ++r)
            if (std::fabs(a[6 * r + col]) > std::fabs(a[6 * piv + col])) piv = r;
        if (std::fabs(a[6 * piv + col]) < 1e-300) return false;
        if (piv != col) {
            for (int k = 0; k < 6; ++k) std::swap(a[6 * col + k], a[6 * piv + k]);
            for (int k = 0; k < 3; ++k) std::swap(b[3 * col + k], b[3 * piv + k]);
        }
        for (int r = col + 1; r < 6; ++r) {
            const double f = a[6 * r + col] / a[6 * col + col];
            for (int k = col; k < 6; ++k) a[6 * r + k] -= f * a[6 * col + k];
            for (int k = 0; k < 3; ++k) b[3 * r + k] -= f * b[3 * col + k];
        }
    }
    for (int r = 5; r >= 0; --r)
        for (int k = 0; k < 3; ++k) {
            double v = b[3 * r + k];
            for (int j = r + 1; j < 6; ++j) v -= a[6 * r + j] * m_coef[3 * j + k];
            m_coef[3 * r + k] = v / a[6 * r + r];
        }
    m_solved = true;
    return true;
}

}  // namespace sunshift
