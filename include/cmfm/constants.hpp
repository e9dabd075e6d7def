// cmfm/constants.hpp: mathematical constants for the public headers (M_PI is POSIX, not C++17,
// and not defined by every compiler in strict mode).
#pragma once

namespace cmfm {

/// pi to the precision of a double.
inline constexpr double pi = 3.141592653589793238462643383279502884;

}  // namespace cmfm
