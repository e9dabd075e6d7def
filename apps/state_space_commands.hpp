// cmfm statespace, cmfm frf and cmfm percussion: reduced state-space models, frequency responses
// and the percussion point (issue 5).
#pragma once

#include <optional>
#include <string>

#include "cli_support.hpp"

namespace cli {

/// The reduced model every command of this file builds.
struct ReductionArgs {
  int modes = 20;      ///< undamped modes in the basis
  int correction = 0;  ///< static-correction vectors K^-1 C1 v_i for the first N modes
  std::string
      damping;  ///< "Q=1000", "zeta=0.005", "rayleigh"; default: the file's modal damping, else rayleigh
  std::optional<double> flow;  ///< default: the operating point
  std::string reference;       ///< "x,y,z" [m]: reference point of the casing accelerations
};

struct StateSpaceArgs {
  ReductionArgs reduction;
  std::string inputs;   ///< "M_act,a0"
  std::string outputs;  ///< "y_act,y_cor"
  bool static_correction = false;
  int coriolis_mode = 0;  ///< 1-based basis vector of the "coriolis" input
  std::string file;       ///< -o: .mat or .json
  std::string matrices;   ///< also the full matrices (MatrixMarket) into this directory
};

struct FrfArgs {
  ReductionArgs reduction;
  std::string input, output;
  std::string frequencies;      ///< "A:B:N" [Hz]
  std::string method = "both";  ///< reduced | full | both
  bool static_correction = false;
  std::string csv;
};

struct PercussionArgs {
  ReductionArgs reduction;
  std::string mode = "1";  ///< a 1-based index, drive or near:HZ
  std::string axis = "x";
  std::string direction = "z";
};

int run_statespace(const Common& common, const StateSpaceArgs& args);
int run_frf(const Common& common, const FrfArgs& args);
int run_percussion(const Common& common, const PercussionArgs& args);

}  // namespace cli
