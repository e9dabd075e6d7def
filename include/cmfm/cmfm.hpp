// cmfm/cmfm.hpp: the whole public API.
#pragma once

#include "cmfm/assembly.hpp"
#include "cmfm/dof_map.hpp"
#include "cmfm/elements.hpp"
#include "cmfm/error.hpp"
#include "cmfm/material.hpp"
#include "cmfm/matrix_market.hpp"
#include "cmfm/modal.hpp"
#include "cmfm/model.hpp"
#include "cmfm/model_file.hpp"
#include "cmfm/progress.hpp"
#include "cmfm/section.hpp"
#include "cmfm/transducers.hpp"
#include "cmfm/tube_path.hpp"
