// cmfm/control/control.hpp: the control library (LTI systems; no finite-element headers).
#pragma once

#include "cmfm/control/lti.hpp"
