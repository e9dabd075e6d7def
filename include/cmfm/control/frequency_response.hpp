// cmfm/control/frequency_response.hpp: G(x) = C (x I - A)^-1 B + D of one model at many
// frequencies, from one decomposition of A.
//
// Two kernels, chosen by the size of the model and the number of frequencies asked for:
// - Hessenberg (Laub 1981) with one step of iterative refinement: O(n^3) once, O(n^2 m) per
//   frequency, stable entry by entry (a 1e-10 m tube state on a 1e9 kg casing keeps its digits).
//   For small models (n < 64), for few frequencies, and for a defective or nearly defective A.
// - Modal: the eigendecomposition A = V Lambda V^-1, O(n^3) once and O(n m) per frequency (per
//   entry O(n)), kept when every eigenvalue is well conditioned (s_k = |v_k| |w_k| <= 1e6): then
//   it is as accurate as a backward-stable solve. For large models at many frequencies (the
//   refined grids of an evaluation). Where the modal sum's rounding bound exceeds 1e-6 of a value
//   (terms that cancel), the value is taken from the Hessenberg solve instead (see channel()).
// A is balanced first (exact powers of two) in both. The poles come with the decomposition.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "cmfm/control/lti.hpp"

namespace cmfm::control {

class FrequencyResponse {
 public:
  /// `evaluations` for a grid whose size is not known yet but large (an evaluation's grid refined
  /// at every resonance, a margin search over decades).
  static constexpr std::size_t kManyFrequencies = std::numeric_limits<std::size_t>::max();

  /// Decomposes `model` (validated) for about `evaluations` frequencies. Throws InputError for an
  /// invalid model.
  FrequencyResponse(const StateSpaceModel& model, std::size_t evaluations);
  ~FrequencyResponse();
  FrequencyResponse(FrequencyResponse&&) noexcept;
  FrequencyResponse& operator=(FrequencyResponse&&) noexcept;

  /// G at f [Hz] (outputs x inputs), at s = i 2 pi f or z = exp(i 2 pi f T). Not finite on a pole.
  Eigen::MatrixXcd at(double frequency_hz) const;
  /// One entry G(output, input) at f [Hz], at the cost of one column.
  std::complex<double> at(double frequency_hz, Eigen::Index output, Eigen::Index input) const;

  /// G(output, input) at each frequency [Hz]. Values far below the modal sum's round-off (eps
  /// times the size of its terms above 1e-1 of the value: deep in a stop band) are returned as that
  /// sum, about eps of the channel's larger values, except in [precise_from_hz, precise_to_hz],
  /// where every value is as at() computes it (the refined Hessenberg solve, O(n^2) each).
  Eigen::VectorXcd channel(const std::vector<double>& frequencies_hz, Eigen::Index output, Eigen::Index input,
                           double precise_from_hz = 0.0, double precise_to_hz = 0.0) const;

  /// The eigenvalues of A (as poles() gives them), from the decomposition where it has them.
  const Eigen::VectorXcd& poles() const;

  /// Whether the modal kernel is in use (else Hessenberg, or a static gain).
  bool is_modal() const;

  class Kernel;

 private:
  StateSpaceModel model_;
  std::unique_ptr<Kernel> kernel_;
  mutable std::optional<Eigen::VectorXcd> poles_;
};

}  // namespace cmfm::control
