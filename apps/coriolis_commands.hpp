// cmfm coriolis and cmfm sweep: the quadratic eigenproblem, the sensors' phase difference and
// sweeps over mass flow and fluid density (issue 4; docs/cli.md).
#pragma once

#include <optional>
#include <string>

#include "cli_support.hpp"
#include "shape_commands.hpp"

namespace cli {

struct CoriolisArgs {
  std::string mode = "1";             ///< the actuation mode: a 1-based index, drive or near:HZ
  std::string sensors;                ///< "s1,s2": two outputs of the model
  std::optional<double> flow;         ///< default: the operating point
  std::optional<int> count;           ///< complex modes listed (default 6, or fewer if the model has fewer)
  std::string method = "projection";  ///< projection | sparse | both
  std::string reduced_directory;      ///< write the reduced matrices here (MatrixMarket + JSON)
  BasisArgs basis;
};

struct SweepArgs {
  std::string flow_range;     ///< "A:B:N" [kg/s]
  std::string density_range;  ///< "A:B:N" [kg/m^3]
  std::string fluid;          ///< the fluid whose density is swept (default: every fluid)
  std::optional<int> count;   ///< modes followed (default 6, or fewer if the model has fewer)
  std::string mode;  ///< with sensors: also the phase difference of this mode (index, drive, near:HZ)
  std::string sensors;
  std::string csv;  ///< write the steps as CSV (one row per mode per step)
  BasisArgs basis;
};

int run_coriolis(const Common& common, const CoriolisArgs& args);
int run_sweep(const Common& common, const SweepArgs& args);

}  // namespace cli
