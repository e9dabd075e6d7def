// cmfm/control/control.hpp: the control library (no finite-element headers): LTI systems, control
// blocks, named systems and loops, lumped and modal plants, FxLMS, vibration spectra, metrics and
// the evaluation of isolation strategies.
#pragma once

#include "cmfm/control/blocks.hpp"
#include "cmfm/control/evaluation.hpp"
#include "cmfm/control/frequency_response.hpp"
#include "cmfm/control/fxlms.hpp"
#include "cmfm/control/loops.hpp"
#include "cmfm/control/lti.hpp"
#include "cmfm/control/lumped.hpp"
#include "cmfm/control/metrics.hpp"
#include "cmfm/control/state_space_file.hpp"
#include "cmfm/control/vibration_spectra.hpp"
