// The FxLMS per-sample kernel (see fxlms_kernel.hpp). This file is compiled twice: with
// CMFM_FXLMS_KERNEL_ISA=fxlms_portable for any CPU (two lanes, no FMA contraction: the same result
// on every platform), and on x86-64 with CMFM_FXLMS_KERNEL_ISA=fxlms_avx2_fma and -mavx2 -mfma
// (four lanes in one AVX register, fused multiply-adds). It includes no Eigen header: Eigen picks
// its SIMD code by compiler flags, and two instantiations of one inline Eigen function compiled
// with different flags would violate the one-definition rule.
//
// Lanes are GCC/Clang vector extensions. At 10 kHz with a handful of weights the loop and index
// overhead of run-time sizes costs as much as the arithmetic, so each stage is a template on its
// sizes, fully unrolled, picked once by fxlms_bind (N of order up to 8, basis filters of order up
// to 4 in up to 4 vectors per bank half, up to 4 actuators, 3 references and 3 error sensors);
// other sizes run the same code with run-time loops. The common shapes go one step further: one
// function for the whole sample (Fused), with everything in registers.
#include <array>
#include <cstring>
#include <tuple>

#include "fxlms_kernel.hpp"

#ifndef CMFM_FXLMS_KERNEL_ISA
#error "compile fxlms_kernel.cpp with -DCMFM_FXLMS_KERNEL_ISA=fxlms_portable or fxlms_avx2_fma"
#endif

namespace cmfm::detail::CMFM_FXLMS_KERNEL_ISA {

namespace {

typedef double Lanes __attribute__((vector_size(kLanes * sizeof(double))));

// Unaligned loads and stores (the arrays are doubles; memcpy is the defined way to reinterpret them
// and compiles to one vector move).
inline __attribute__((always_inline)) Lanes load(const double* source) {
  Lanes value;
  std::memcpy(&value, source, sizeof value);
  return value;
}

inline __attribute__((always_inline)) void store(double* target, Lanes value) {
  std::memcpy(target, &value, sizeof value);
}

// The same value in every lane (one broadcast; Lanes{} + value would add -0.0 + 0.0).
inline __attribute__((always_inline)) Lanes broadcast(double value) {
  Lanes out;
  for (std::size_t l = 0; l < kLanes; ++l)
    out[l] = value;
  return out;
}

// A lane vector from kLanes values (an initialiser: assigning lane by lane makes GCC build the
// vector on the stack).
template <class Vector = Lanes>  // a template, so that the other branch is discarded
inline __attribute__((always_inline)) Vector lanes_of(const double* values) {
  if constexpr (kLanes == 4)
    return Vector{values[0], values[1], values[2], values[3]};
  else
    return Vector{values[0], values[1]};
}

// terms[First] + ... + terms[First + Count - 1] as a balanced tree (unrolled: a loop over the
// levels is not).
template <std::size_t First, std::size_t Count>
inline __attribute__((always_inline)) Lanes tree_sum(const Lanes* terms) {
  if constexpr (Count == 1) {
    return terms[First];
  } else {
    constexpr std::size_t kHalf = Count / 2;
    return tree_sum<First, kHalf>(terms) + tree_sum<First + kHalf, Count - kHalf>(terms);
  }
}

// The sum of the lanes in every lane, as the tree (v_0 + v_2) + (v_1 + v_3) (each lane the same
// value: + is commutative in IEEE arithmetic); sum_of takes lane 0.
template <class Vector>  // a template, so that the other branch is discarded
inline __attribute__((always_inline)) Vector sum_in_every_lane(Vector value) {
  if constexpr (kLanes == 4) {
    const Vector pairs = value + __builtin_shufflevector(value, value, 2, 3, 0, 1);
    return pairs + __builtin_shufflevector(pairs, pairs, 1, 0, 3, 2);
  } else {
    return value + __builtin_shufflevector(value, value, 1, 0);
  }
}

template <class Vector>
inline __attribute__((always_inline)) double sum_of(Vector value) {
  if constexpr (kLanes == 4)
    return (value[0] + value[2]) + (value[1] + value[3]);
  else
    return value[0] + value[1];
}

// Size Fixed >= 0 if given, else (-1) the run-time value.
template <int Fixed>
inline __attribute__((always_inline)) std::size_t size_of(std::size_t at_run_time) {
  return Fixed >= 0 ? static_cast<std::size_t>(Fixed) : at_run_time;
}

// One sample of a lane vector of filters of order n in direct form II transposed:
// y = b_0 u + s_0, s_(q-1) = s_q + b_q u - a_q y, s_(n-1) = b_n u - a_n y; coefficient q of the
// lanes at b + lanes q, a + lanes q.
template <int Order>
inline __attribute__((always_inline)) Lanes filter(std::size_t order_at_run_time, const double* b,
                                                   const double* a, double* state, Lanes u) {
  const std::size_t n = size_of<Order>(order_at_run_time);
  if (n == 0)
    return load(b) * u;
  const Lanes y = load(b) * u + load(state);
  for (std::size_t q = 1; q < n; ++q)
    store(state + kLanes * (q - 1),
          load(state + kLanes * q) + load(b + kLanes * q) * u - load(a + kLanes * q) * y);
  store(state + kLanes * (n - 1), load(b + kLanes * n) * u - load(a + kLanes * n) * y);
  return y;
}

// N on one lane vector: `sections` sections of order n in series, section s's coefficients at
// b, a + lanes (n + 1) s and its states at state + lanes n s.
template <int Order>
inline __attribute__((always_inline)) Lanes cascade(std::size_t order_at_run_time, std::size_t sections,
                                                    const double* b, const double* a, double* state,
                                                    Lanes u) {
  const std::size_t n = size_of<Order>(order_at_run_time);
  for (std::size_t section = 0; section < sections; ++section)
    u = filter<Order>(n, b + kLanes * (n + 1) * section, a + kLanes * (n + 1) * section,
                      state + kLanes * n * section, u);
  return u;
}

// N on the channels [r; e] (bank_inputs[0 .. lanes V)), into bank_inputs[lanes V .. 2 lanes V),
// section by section. (Local copies of the pointers throughout: for the compiler, the stores
// through double* could otherwise change them.)
template <int Order, int Vectors>
void error_bank(const FxlmsKernelData& data) {
  const std::size_t n = size_of<Order>(data.error_order), vectors = size_of<Vectors>(data.channel_vectors);
  const std::size_t sections = data.error_sections;
  const double *b = data.error_numerator, *a = data.error_denominator;
  double *in = data.bank_inputs, *out = data.bank_inputs + kLanes * vectors, *state = data.error_state;
  for (std::size_t v = 0; v < vectors; ++v, in += kLanes, out += kLanes, state += kLanes * n * sections) {
    // Built from scalar loads: a vector load of the scalar stores just made would stall on store
    // forwarding.
    Lanes u;
    for (std::size_t l = 0; l < kLanes; ++l)
      u[l] = in[l];
    store(out, cascade<Order>(n, sections, b, a, state, u));
  }
}

// x = F r (vectors 0 .. R-1) and N x = F (N r) (vectors R .. 2R-1) into bank_outputs; returns
// sum (N x)^2.
template <int Order, int Raw>
double basis_bank(const FxlmsKernelData& data) {
  const std::size_t n = size_of<Order>(data.basis_order), raw = size_of<Raw>(data.raw_vectors);
  const double *in = data.bank_inputs, *b = data.bank_numerator, *a = data.bank_denominator;
  const std::size_t* input = data.bank_input;
  double *state = data.bank_state, *out = data.bank_outputs;
  Lanes power = {};
  for (std::size_t v = 0; v < 2 * raw; ++v) {
    const Lanes y = filter<Order>(n, b, a, state, broadcast(in[input[v]]));
    store(out, y);
    if (v >= raw)
      power += y * y;
    b += kLanes * (n + 1);
    a += kLanes * (n + 1);
    state += kLanes * n;
    out += kLanes;
  }
  return sum_of(power);
}

// The lane sums of Count (at most lanes) vectors as one vector, lane j the sum of vectors[j]: a
// transposition by shuffles, about as cheap as one horizontal sum. One specialisation per lane
// count, each with its own vector type.
template <std::size_t LaneCount>
struct LaneSums;

template <>
struct LaneSums<4> {
  typedef double Vector __attribute__((vector_size(4 * sizeof(double))));
  template <std::size_t Count>
  static Vector of(const Vector* vectors) {
    const auto at = [&](std::size_t j) { return j < Count ? vectors[j] : Vector{}; };
    const Vector c0 = at(0), c1 = at(1), c2 = at(2), c3 = at(3);
    // [c0_0 + c0_1, c1_0 + c1_1, c0_2 + c0_3, c1_2 + c1_3] and the same for c2, c3.
    const Vector low =
        __builtin_shufflevector(c0, c1, 0, 4, 2, 6) + __builtin_shufflevector(c0, c1, 1, 5, 3, 7);
    const Vector high =
        __builtin_shufflevector(c2, c3, 0, 4, 2, 6) + __builtin_shufflevector(c2, c3, 1, 5, 3, 7);
    return __builtin_shufflevector(low, high, 0, 1, 4, 5) + __builtin_shufflevector(low, high, 2, 3, 6, 7);
  }
};

template <>
struct LaneSums<2> {
  typedef double Vector __attribute__((vector_size(2 * sizeof(double))));
  template <std::size_t Count>
  static Vector of(const Vector* vectors) {
    const Vector c0 = vectors[0], c1 = Count > 1 ? vectors[1] : Vector{};
    return __builtin_shufflevector(c0, c1, 0, 2) + __builtin_shufflevector(c0, c1, 1, 3);
  }
};

// f_j = sum over lanes of w_j x and (adapting) w_j -= g_j N x with g_j = step sum_k Shat_jk e'_k,
// for J (Actuators) rows of R (Raw) vectors; writes the commands, returns their sum and |w(n+1)|^2.
// With J fixed (at most kLanes) the rows are unrolled and the J lane sums taken at once.
template <int Raw, int Actuators>
FxlmsWeightsResult weights_kernel(const FxlmsKernelData& data, double step, double* commands) {
  constexpr std::size_t kRows = Actuators > 0 ? static_cast<std::size_t>(Actuators) : 1;
  const std::size_t raw = size_of<Raw>(data.raw_vectors), actuators = size_of<Actuators>(data.actuators);
  const std::size_t n_err = data.error_sensors;
  const double* filtered_errors = data.bank_inputs + kLanes * data.channel_vectors + data.references;
  const double *x = data.bank_outputs, *filtered_x = data.bank_outputs + kLanes * raw;
  const double* shat = data.secondary_path_estimate;
  const bool adapt = data.adapt;
  double* weights = data.weights;
  Lanes norm2 = {};
  FxlmsWeightsResult result;
  // Rows first .. first + kRows - 1 at a time (all of them when J is fixed).
  for (std::size_t first = 0; first < actuators; first += kRows) {
    double g[kRows] = {};
#pragma GCC unroll 4
    for (std::size_t j = 0; j < kRows; ++j) {
      for (std::size_t k = 0; k < n_err; ++k)
        g[j] += shat[k * actuators + first + j] * filtered_errors[k];
      g[j] *= step;
    }
    Lanes command[kRows];
#pragma GCC unroll 4
    for (std::size_t j = 0; j < kRows; ++j) {
      double* row = weights + kLanes * raw * (first + j);
      command[j] = Lanes{};
      for (std::size_t v = 0; v < raw; ++v) {
        const Lanes old = load(row + kLanes * v);
        command[j] += old * load(x + kLanes * v);
        if (adapt) {
          const Lanes updated = old - g[j] * load(filtered_x + kLanes * v);
          store(row + kLanes * v, updated);
          norm2 += updated * updated;
        }
      }
    }
    if constexpr (Actuators > 0 && kRows <= kLanes) {
      const Lanes sums = LaneSums<kLanes>::of<kRows>(command);
      for (std::size_t j = 0; j < kRows; ++j)
        commands[j] = sums[j];
      result.command_sum = sum_of(sums);
    } else {
      for (std::size_t j = 0; j < kRows; ++j) {
        commands[first + j] = sum_of(command[j]);
        result.command_sum += commands[first + j];
      }
    }
  }
  result.weight_norm2 = sum_of(norm2);
  return result;
}

// One sample for I (References) and K (Errors): the input sum first (not finite: nothing is
// touched), the channels, the three stages.
template <int References, int Errors>
bool step_sized(const FxlmsKernelData& data, const double* references, const double* errors,
                double* commands) {
  const std::size_t n_ref = size_of<References>(data.references), n_err = size_of<Errors>(data.error_sensors);
  double input_sum = 0.0;
  for (std::size_t i = 0; i < n_ref; ++i)
    input_sum += references[i];
  for (std::size_t k = 0; k < n_err; ++k)
    input_sum += errors[k];
  if (!(input_sum - input_sum == 0.0))  // inf or NaN
    return false;
  double* channels = data.bank_inputs;
  for (std::size_t i = 0; i < n_ref; ++i)
    channels[i] = references[i];
  for (std::size_t k = 0; k < n_err; ++k)
    channels[n_ref + k] = errors[k];
  data.error_bank(data);
  const double power = data.basis_bank(data);
  // mu(n); frozen weights: not used.
  const double step = data.adapt ? data.step_size / (data.regularisation + data.shat_norm2 * power) : 0.0;
  const FxlmsWeightsResult result = data.weights_update(data, step, commands);
  return result.command_sum - result.command_sum == 0.0 &&
         (!data.adapt || result.weight_norm2 <= data.weight_limit2);
}

// The whole sample in one function for the common shapes (see FusedShapesOf): the same recursion as
// step_sized and its stages, but with every size and the bank's wiring fixed at compile time, so
// that the channels, N r, N e, x, N x and the commands stay in registers, a basis
// filter's input is a register broadcast, there are no calls between the stages, and the chains
// from the inputs to mu(n) and |w(n+1)|^2 are short (sums as trees, the commands before the
// division). VectorsOf...: the vectors of each reference's basis filters in the bank half
// (ceil(L_i / lanes)); R is their sum.
template <int NSections, int NOrder, int BasisOrder, int Actuators, int Errors, int... VectorsOf>
struct Fused {
  static constexpr std::size_t kReferences = sizeof...(VectorsOf);
  static constexpr std::size_t kRaw = (0 + ... + static_cast<std::size_t>(VectorsOf));
  static constexpr std::size_t kChannels = kReferences + Errors;
  static constexpr std::size_t kVectors = (kChannels + kLanes - 1) / kLanes;
  static constexpr std::size_t kCoefficients = kLanes * (BasisOrder + 1), kStates = kLanes * BasisOrder;
  // The reference whose input raw vector v filters.
  static constexpr std::array<std::size_t, kRaw> kInputOf = [] {
    std::array<std::size_t, kRaw> out{};
    const std::size_t counts[] = {static_cast<std::size_t>(VectorsOf)...};
    std::size_t v = 0;
    for (std::size_t i = 0; i < kReferences; ++i)
      for (std::size_t c = 0; c < counts[i]; ++c)
        out[v++] = i;
    return out;
  }();

  static bool matches(const FxlmsKernelData& data) {
    if (data.error_sections != NSections || data.error_order != NOrder || data.basis_order != BasisOrder ||
        data.raw_vectors != kRaw || data.actuators != Actuators || data.references != kReferences ||
        data.error_sensors != Errors || data.channel_vectors != kVectors) {
      return false;
    }
    for (std::size_t v = 0; v < kRaw; ++v) {
      if (data.bank_input[v] != kInputOf[v] || data.bank_input[kRaw + v] != kInputOf[v] + kLanes * kVectors)
        return false;
    }
    return true;
  }

  static bool run(const FxlmsKernelData& data, const double* references, const double* errors,
                  double* commands) {
    // The channels [r; e]; x - x is zero in every lane exactly when x is finite.
    Lanes channels[kVectors], finite = {};
    for (std::size_t v = 0; v < kVectors; ++v) {
      double values[kLanes];
      for (std::size_t l = 0; l < kLanes; ++l) {
        const std::size_t c = v * kLanes + l;
        values[l] = c < kReferences ? references[c] : c < kChannels ? errors[c - kReferences] : 0.0;
      }
      channels[v] = lanes_of(values);
      finite += channels[v] - channels[v];
    }
    if (!(sum_of(finite) == 0.0))  // nothing is touched
      return false;
    Lanes filtered[kVectors];  // N r, N e
    for (std::size_t v = 0; v < kVectors; ++v)
      filtered[v] = cascade<NOrder>(NOrder, NSections, data.error_numerator, data.error_denominator,
                                    data.error_state + kLanes * NOrder * NSections * v, channels[v]);
    Lanes x[kRaw], filtered_x[kRaw];
    const double *b = data.bank_numerator, *a = data.bank_denominator;
    double* state = data.bank_state;
    for (std::size_t v = 0; v < kRaw; ++v) {
      const std::size_t i = kInputOf[v], w = kRaw + v;
      x[v] = filter<BasisOrder>(BasisOrder, b + kCoefficients * v, a + kCoefficients * v, state + kStates * v,
                                broadcast(channels[i / kLanes][i % kLanes]));
      filtered_x[v] = filter<BasisOrder>(BasisOrder, b + kCoefficients * w, a + kCoefficients * w,
                                         state + kStates * w, broadcast(filtered[i / kLanes][i % kLanes]));
    }
    // The commands from w(n).
    double* weights = data.weights;
    Lanes command[Actuators];
    for (std::size_t j = 0; j < Actuators; ++j) {
      command[j] = Lanes{};
      for (std::size_t v = 0; v < kRaw; ++v)
        command[j] += load(weights + kLanes * (kRaw * j + v)) * x[v];
    }
    // f - f: zero in every lane exactly when the commands are finite; added to |w(n+1)|^2 below, so
    // that one sum and one comparison check both.
    Lanes finite_commands = {};
    if constexpr (Actuators <= kLanes) {
      const Lanes sums = LaneSums<kLanes>::template of<Actuators>(command);
      for (std::size_t j = 0; j < Actuators; ++j)
        commands[j] = sums[j];
      finite_commands = sums - sums;
    } else {
      for (std::size_t j = 0; j < Actuators; ++j) {
        const Lanes sums = sum_in_every_lane(command[j]);
        commands[j] = sums[0];
        finite_commands += sums - sums;
      }
    }
    if (!data.adapt)
      return sum_of(finite_commands) == 0.0;
    // mu(n) in every lane, then w(n+1) = w(n) - mu(n) (sum_k Shat_jk e'_k) N x.
    Lanes power = {};
    for (std::size_t v = 0; v < kRaw; ++v)
      power += filtered_x[v] * filtered_x[v];
    const Lanes total_power = sum_in_every_lane(power);
    const Lanes step = broadcast(data.step_size) /
                       (broadcast(data.regularisation) + broadcast(data.shat_norm2) * total_power);
    // |w(n+1)|^2 = sum_j |w_j - mu(n) c_j N x|^2 = A - 2 mu(n) B + mu(n)^2 C with A = |w(n)|^2,
    // B = sum_j c_j w_j . N x and C = P sum_j c_j^2 (P = |N x|^2, c_j = sum_k Shat_jk e'_k): A, B
    // and C do not wait for the division, so only two multiply-adds follow it. The expansion
    // rounds differently from the sum of the squares by ~1e-16 A, nothing against a divergence
    // limit; a non-finite w(n+1) makes it non-finite too. (f - f: + 0 when the commands are
    // finite.)
    constexpr std::size_t kTerms = Actuators * kRaw + 1;
    Lanes squares[kTerms], projections[Actuators];
    const double* shat = data.secondary_path_estimate;
    double gradient[Actuators], gradient_norm2 = 0.0;
    for (std::size_t j = 0; j < Actuators; ++j) {
      gradient[j] = 0.0;  // c_j
      for (std::size_t k = 0; k < Errors; ++k) {
        const std::size_t c = kReferences + k;
        gradient[j] += shat[k * Actuators + j] * filtered[c / kLanes][c % kLanes];
      }
      gradient_norm2 += gradient[j] * gradient[j];
      projections[j] = Lanes{};
      for (std::size_t v = 0; v < kRaw; ++v) {
        // Loaded again (an L1 hit, folded into the multiply): fewer registers live across the
        // division.
        const Lanes w = load(weights + kLanes * (kRaw * j + v));
        squares[kRaw * j + v] = w * w;
        projections[j] += w * filtered_x[v];
      }
      projections[j] *= gradient[j];
    }
    squares[kTerms - 1] = finite_commands;
    const Lanes both[2] = {tree_sum<0, kTerms>(squares), tree_sum<0, Actuators>(projections)};
    const Lanes sums = LaneSums<kLanes>::template of<2>(both);  // A, B (one transposed sum)
    const double old_norm2 = sums[0], projection = sums[1], step_norm2 = total_power[0] * gradient_norm2;
    for (std::size_t j = 0; j < Actuators; ++j) {
      const Lanes g = step * gradient[j];
      for (std::size_t v = 0; v < kRaw; ++v)
        store(weights + kLanes * (kRaw * j + v), load(weights + kLanes * (kRaw * j + v)) - g * filtered_x[v]);
    }
    const double mu = step[0];
    return old_norm2 + mu * (mu * step_norm2 - 2.0 * projection) <= data.weight_limit2;
  }
};

// The instantiation for each size: Table<Stage, 0, ..., Max>::pick(size) gives Stage<size>, or
// Stage<-1> (run-time size) above Max.
template <template <int> class Stage, int... Sizes>
struct Table {
  using Function = decltype(&Stage<-1>::run);
  static Function pick(std::size_t size) {
    constexpr Function functions[] = {&Stage<Sizes>::run...};
    return size < sizeof...(Sizes) ? functions[size] : &Stage<-1>::run;
  }
};

template <int Vectors>
struct ErrorBank {
  template <int Order>
  struct Of {
    static void run(const FxlmsKernelData& data) { error_bank<Order, Vectors>(data); }
  };
};

template <int Raw>
struct BasisBank {
  template <int Order>
  struct Of {
    static double run(const FxlmsKernelData& data) { return basis_bank<Order, Raw>(data); }
  };
};

template <int Raw>
struct Weights {
  template <int Actuators>
  struct Of {
    static FxlmsWeightsResult run(const FxlmsKernelData& data, double step, double* commands) {
      return weights_kernel<Raw, Actuators>(data, step, commands);
    }
  };
};

template <int References>
struct Step {
  template <int Errors>
  struct Of {
    static bool run(const FxlmsKernelData& data, const double* references, const double* errors,
                    double* commands) {
      return step_sized<References, Errors>(data, references, errors, commands);
    }
  };
};

// N of order 0..8 (band-passes are of even order) on one channel vector or any number.
void (*pick_error_bank(std::size_t order, std::size_t vectors))(const FxlmsKernelData&) {
  if (vectors == 1)
    return Table<ErrorBank<1>::Of, 0, 1, 2, 3, 4, 5, 6, 7, 8>::pick(order);
  return Table<ErrorBank<-1>::Of, 0, 1, 2, 3, 4, 5, 6, 7, 8>::pick(order);
}

// Basis orders 0..4 with 1..4 vectors per half of the bank.
double (*pick_basis_bank(std::size_t order, std::size_t raw))(const FxlmsKernelData&) {
  switch (raw) {
    // clang-format off
    case 1: return Table<BasisBank<1>::Of, 0, 1, 2, 3, 4>::pick(order);
    case 2: return Table<BasisBank<2>::Of, 0, 1, 2, 3, 4>::pick(order);
    case 3: return Table<BasisBank<3>::Of, 0, 1, 2, 3, 4>::pick(order);
    case 4: return Table<BasisBank<4>::Of, 0, 1, 2, 3, 4>::pick(order);
    default: return Table<BasisBank<-1>::Of, 0, 1, 2, 3, 4>::pick(order);
      // clang-format on
  }
}

// 1..4 actuators with 1..4 vectors of weights per actuator.
FxlmsWeightsResult (*pick_weights(std::size_t raw, std::size_t actuators))(const FxlmsKernelData&, double,
                                                                           double*) {
  switch (raw) {
    // clang-format off
    case 1: return Table<Weights<1>::Of, 0, 1, 2, 3, 4>::pick(actuators);
    case 2: return Table<Weights<2>::Of, 0, 1, 2, 3, 4>::pick(actuators);
    case 3: return Table<Weights<3>::Of, 0, 1, 2, 3, 4>::pick(actuators);
    case 4: return Table<Weights<4>::Of, 0, 1, 2, 3, 4>::pick(actuators);
    default: return Table<Weights<-1>::Of, 0, 1, 2, 3, 4>::pick(actuators);
      // clang-format on
  }
}

// Up to 3 references and 3 error sensors.
bool (*pick_step(std::size_t references, std::size_t errors))(const FxlmsKernelData&, const double*,
                                                              const double*, double*) {
  switch (references) {
    // clang-format off
    case 1: return Table<Step<1>::Of, 0, 1, 2, 3>::pick(errors);
    case 2: return Table<Step<2>::Of, 0, 1, 2, 3>::pick(errors);
    case 3: return Table<Step<3>::Of, 0, 1, 2, 3>::pick(errors);
    default: return Table<Step<-1>::Of, 0, 1, 2, 3>::pick(errors);
      // clang-format on
  }
}

// The fused shapes: N of order 2, 4, 6 or 8 in one section (the band-passes of order 1 to 4) or
// 2 to 5 second-order sections (butterworth_band_pass_sections of order 2 to 5), the bank of
// order 2 (the bases of Eq. 4.17 and 4.30), and
//  - SISO (I = J = K = 1) with up to 2 lane vectors of basis filters;
//  - the thesis' yz case of §4.3.2.1 (I = 2, J = 3, K = 1) with one lane vector per reference
//    (four lanes: 3 + 2 filters) or two and one (two lanes).
// Other shapes run step_sized and its stages.
template <int NSections, int NOrder>
using FusedShapesOf =
    std::tuple<Fused<NSections, NOrder, 2, 1, 1, 1>, Fused<NSections, NOrder, 2, 1, 1, 2>,
               Fused<NSections, NOrder, 2, 3, 1, 1, 1>, Fused<NSections, NOrder, 2, 3, 1, 2, 1>>;

template <class... Shapes>
auto pick_fused(const FxlmsKernelData& data, std::tuple<Shapes...>) {
  decltype(&std::tuple_element_t<0, std::tuple<Shapes...>>::run) chosen = nullptr;
  ((chosen = chosen == nullptr && Shapes::matches(data) ? &Shapes::run : chosen), ...);
  return chosen;
}

}  // namespace

void fxlms_bind(FxlmsKernelData& data) {
  data.error_bank = pick_error_bank(data.error_order, data.channel_vectors);
  data.basis_bank = pick_basis_bank(data.basis_order, data.raw_vectors);
  data.weights_update = pick_weights(data.raw_vectors, data.actuators);
  data.step = pick_step(data.references, data.error_sensors);
  const auto fused =
      pick_fused(data, std::tuple_cat(FusedShapesOf<1, 2>{}, FusedShapesOf<1, 4>{}, FusedShapesOf<1, 6>{},
                                      FusedShapesOf<1, 8>{}, FusedShapesOf<2, 2>{}, FusedShapesOf<3, 2>{},
                                      FusedShapesOf<4, 2>{}, FusedShapesOf<5, 2>{}));
  if (fused != nullptr)
    data.step = fused;
}

}  // namespace cmfm::detail::CMFM_FXLMS_KERNEL_ISA
