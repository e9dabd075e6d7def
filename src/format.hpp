// Private: numbers in messages.
#pragma once

#include <sstream>
#include <string>

namespace cmfm::detail {

/// `value` with `digits` significant digits, as iostreams print it ("0.006", "1e+08"): the form
/// of every number in a cmfm error or warning message.
inline std::string format_number(double value, int digits = 6) {
  std::ostringstream out;
  out.precision(digits);
  out << value;
  return out.str();
}

}  // namespace cmfm::detail
