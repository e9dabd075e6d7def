// Private to the library: the input checks of the model's parts (Material, Fluid, Section, Model).
#pragma once

#include <cmath>
#include <string>

#include "../format.hpp"
#include "cmfm/error.hpp"
#include "cmfm/model/model.hpp"

namespace cmfm::detail {

// Throws unless value is finite and > 0 (or >= 0 when zero_allowed).
inline void require_positive(double value, const std::string& where, const std::string& what,
                             const std::string& unit, bool zero_allowed = false, const Entity& entity = {}) {
  const bool ok = std::isfinite(value) && (zero_allowed ? value >= 0 : value > 0);
  if (!ok) {
    throw InputError(
        where,
        what + " is " + detail::format_number(value) + " " + unit + " but must be " +
            (zero_allowed ? "zero or positive" : "positive") + " and finite",
        "give a " + std::string(zero_allowed ? "non-negative" : "positive") + " value in SI units", entity);
  }
}

inline void require_finite(const Vector3& v, const std::string& where, const std::string& what,
                           const Entity& entity = {}) {
  if (!v.allFinite())
    throw InputError(where, what + " has a non-finite component", "give finite coordinates in metres",
                     entity);
}

}  // namespace cmfm::detail
