// Least-squares fit of a quadratic surface c(u, v) = sum_i a_i b_i(u, v), with the six
// terms b = (1, u, v, u^2, uv, v^2), to samples of three channels at once: a smooth
// background under something brighter or darker (the sky under a sun's halo, clear sky
// under clouds). Samples are added in the caller's order (a fixed order gives a
// deterministic fit); the normal equations are summed in double.
#pragma once

namespace sunshift {

class QuadraticFit3 {
public:
    static void basis(double u, double v, double b[6]) {
        b[0] = 1.0, b[1] = u, b[2] = v, b[3] = u * u, b[4] = u * v, b[5] = v * v;
    }
    void add(double u, double v, const float c[3], double weight = 1.0) {
        double b[6];
        basis(u, v, b);
        for (int i = 0; i < 6; ++i) {
            for (int k = 0; k < 6; ++k) m_ata[6 * i + k] += weight * b[i] * b[k];
            for (int ch = 0; ch < 3; ++ch) m_atb[3 * i + ch] += weight * b[i] * c[ch];
        }
        m_weight += weight;
    }
    double weight() const { return m_weight; }
    /// Solve the normal equations; false when they are singular (then eval gives 0).
    bool solve();
    bool solved() const { return m_solved; }
    void eval(double u, double v, double out[3]) const {
        double b[6];
        basis(u, v, b);
        for (int ch = 0; ch < 3; ++ch) {
            double s = 0.0;
            for (int i = 0; i < 6; ++i) s += m_coef[3 * i + ch] * b[i];
            out[ch] = s;
        }
    }

private:
    double m_ata[36] = {0}, m_atb[18] = {0}, m_coef[18] = {0}, m_weight = 0.0;
    bool m_solved = false;
};

}  // namespace sunshift
