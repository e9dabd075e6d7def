// Gauss-Legendre quadrature on [0, 1] shared by the element routines (private header).
#pragma once

#include <array>

namespace cmfm::detail {

/// 5-point Gauss-Legendre rule mapped to [0, 1]: exact for polynomials of degree <= 9.
struct GaussPoint {
  double xi, weight;
};
inline const std::array<GaussPoint, 5>& gauss5() {
  static const std::array<GaussPoint, 5> rule = [] {
    const double x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                         0.9061798459386640};
    const double w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                         0.2369268850561891};
    std::array<GaussPoint, 5> points{};
    for (int i = 0; i < 5; ++i)
      points[i] = {0.5 * (x[i] + 1.0), 0.5 * w[i]};
    return points;
  }();
  return rule;
}

}  // namespace cmfm::detail
