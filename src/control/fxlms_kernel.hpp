// fxlms_kernel.hpp (private): the per-sample arithmetic of FxlmsController::step, compiled once
// portably (two lanes: SSE2 or NEON registers) and, on x86-64, once more for AVX2 + FMA (four
// lanes) from src/control/fxlms_kernel.cpp; the controller picks one at construction
// (FxlmsOptions::kernel) and lays out the arrays for its lane count.
//
// Lane vectors of `lanes` doubles, without per-filter branches:
//  - N in direct form II transposed (section by section when it is a cascade) once per reference
//    and error sensor, on the channels
//    [r_0 .. r_(I-1), e_0 .. e_(K-1)] `lanes` at a time (the same coefficients in every lane);
//  - the basis filters in direct form II transposed, reference i's L_i filters in ceil(L_i / lanes)
//    vectors (filter l in lane l % lanes of its l / lanes-th vector) with the same input in every
//    lane, padded with zero filters and to the highest basis order with zero coefficients (exact:
//    extra powers of z^-1 with zero coefficients). The R vectors run twice: on r_i (giving x_il)
//    and on N r_i (giving N x_il: the filters commute, so N runs once per reference and not once
//    per basis filter), 2 R vectors in all;
//  - the weights of actuator j in R vectors laid out like x (zero in the padding lanes, where x and
//    N x are zero too): f_j = sum over lanes of w_j x, and w_j -= g_j N x with
//    g_j = mu(n) sum_k Shat_jk e'_k.
// Lane-major arrays: vector v, coefficient or state q, lane l at (v (n + 1) + q) lanes + l
// (coefficients) or (v n + q) lanes + l (states); N's coefficients repeated in every lane.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace cmfm::detail {

/// What the staged weights update returns.
struct FxlmsWeightsResult {
  double command_sum = 0.0;   ///< of the commands
  double weight_norm2 = 0.0;  ///< |w(n+1)|^2 (0 with frozen weights)
};

struct FxlmsKernelData {
  std::size_t lanes = 0;  // of the kernel
  std::size_t references = 0, error_sensors = 0, actuators = 0;
  // N: error_sections sections in cascade, each of error_order (lower orders padded with zero
  // coefficients: exact), section s's error_order + 1 coefficients (monic denominator) at
  // s (error_order + 1) lanes, each in every lane; the states of channel vector v's section s at
  // (v error_sections + s) error_order lanes.
  std::size_t error_sections = 1, error_order = 0, channel_vectors = 0;
  const double* error_numerator = nullptr;
  const double* error_denominator = nullptr;
  double* error_state = nullptr;
  // The basis bank: 2 R vectors of order basis_order (R = raw_vectors); vector v reads
  // bank_inputs[bank_input[v]].
  std::size_t basis_order = 0, raw_vectors = 0;
  const double* bank_numerator = nullptr;
  const double* bank_denominator = nullptr;
  const std::size_t* bank_input = nullptr;
  double* bank_state = nullptr;
  double* weights = nullptr;                        // J x R x lanes
  const double* secondary_path_estimate = nullptr;  // Shat, column-major J x K
  double shat_norm2 = 0.0;                          // ||Shat||_F^2
  double step_size = 0.0, regularisation = 0.0;     // mu, eps
  double weight_limit2 = 0.0;                       // the largest |w(n+1)|^2
  bool adapt = true;                                // false: frozen weights, not touched
  // Scratch: bank_inputs = [channels; N channels] (2 x channel_vectors x lanes), bank_outputs =
  // [x; N x] (2 R x lanes).
  double* bank_inputs = nullptr;
  double* bank_outputs = nullptr;
  // The stages for these sizes and the whole sample, set by fxlms_bind of the kernel that runs.
  void (*error_bank)(const FxlmsKernelData&) = nullptr;
  double (*basis_bank)(const FxlmsKernelData&) = nullptr;  // returns sum (N x)^2
  // Writes the commands and (adapting) updates the weights.
  FxlmsWeightsResult (*weights_update)(const FxlmsKernelData&, double step, double* commands) = nullptr;
  // One sample; false when it failed: a non-finite input (then nothing was touched), a non-finite
  // command, or (adapting) |w(n+1)|^2 above weight_limit2 or not finite.
  bool (*step)(const FxlmsKernelData&, const double* references, const double* errors,
               double* commands) = nullptr;
};

/// Each kernel's lane count, and its fxlms_bind, which sets the stage pointers of `data` (sizes
/// set) to its own code: a fused whole-sample function for the common shapes, else the staged
/// one. Then data.step runs one sample: commands f_j = sum_il w_ijl(n) x_il(n) and (when adapting)
/// w_ijl(n+1) = w_ijl(n) - mu(n) sum_k Shat_jk (N x_il) e'_k with
/// mu(n) = mu / (eps + ||Shat||_F^2 sum_il (N x_il)^2) (that is mu / (eps + sum_ijkl x'_ijkl^2)).
namespace fxlms_portable {
constexpr std::size_t kLanes = 2;
void fxlms_bind(FxlmsKernelData& data);
}  // namespace fxlms_portable
#ifdef CMFM_FXLMS_AVX2_KERNEL
namespace fxlms_avx2_fma {
constexpr std::size_t kLanes = 4;
void fxlms_bind(FxlmsKernelData& data);
}  // namespace fxlms_avx2_fma
#endif

/// Cache-line aligned storage: a lane vector never straddles two cache lines.
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlignment{64};
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t count) { return static_cast<T*>(::operator new(count * sizeof(T), kAlignment)); }
  void deallocate(T* pointer, std::size_t) { ::operator delete(pointer, kAlignment); }
  bool operator==(const CacheLineAllocator&) const { return true; }
  bool operator!=(const CacheLineAllocator&) const { return false; }
};
using AlignedDoubles = std::vector<double, CacheLineAllocator<double>>;

/// The controller's arrays (FxlmsController's pimpl) and the kernel data that points into them; a
/// copy points into its own arrays.
struct FxlmsKernelState {
  struct Arrays {
    AlignedDoubles error_numerator, error_denominator, error_state;
    AlignedDoubles bank_numerator, bank_denominator, bank_state;
    std::vector<std::size_t> bank_input;
    std::vector<std::size_t> basis_lane;  // basis filter m (= L_0 + ... + L_(i-1) + l): its lane in x
    AlignedDoubles weights, secondary_path_estimate;
    AlignedDoubles bank_inputs, bank_outputs;
  };
  Arrays arrays;
  FxlmsKernelData data;

  FxlmsKernelState() = default;
  FxlmsKernelState(const FxlmsKernelState& other) : arrays(other.arrays), data(other.data) { point(); }
  FxlmsKernelState& operator=(const FxlmsKernelState&) = delete;

  /// data's pointers to the arrays (after they are sized).
  void point() {
    data.error_numerator = arrays.error_numerator.data();
    data.error_denominator = arrays.error_denominator.data();
    data.error_state = arrays.error_state.data();
    data.bank_numerator = arrays.bank_numerator.data();
    data.bank_denominator = arrays.bank_denominator.data();
    data.bank_input = arrays.bank_input.data();
    data.bank_state = arrays.bank_state.data();
    data.weights = arrays.weights.data();
    data.secondary_path_estimate = arrays.secondary_path_estimate.data();
    data.bank_inputs = arrays.bank_inputs.data();
    data.bank_outputs = arrays.bank_outputs.data();
  }
};

}  // namespace cmfm::detail
