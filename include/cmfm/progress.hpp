// cmfm/progress.hpp: progress reports of long steps (assembly, eigensolves) for a front end.
#pragma once

#include <functional>

namespace cmfm {

/// Called from long steps with the step's name, the work done and the total work (in the step's
/// own units: elements, solves). total is 0 when it is not known in advance, as for the solves
/// of an iterative eigensolver. Calls come from the calling thread, often; a front end should
/// throttle its drawing. An exception thrown from it aborts the step.
using ProgressCallback = std::function<void(const char* step, double done, double total)>;

}  // namespace cmfm
