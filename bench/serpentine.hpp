// The benchmarks' serpentine tube: a 6 mm x 0.5 mm steel tube meandering in the x-y plane in
// legs of 0.1 m joined by 10 mm bends, elements of at most 3 mm (8 per bend), water at 1 bar,
// both ends on the casing. About 300 DOFs per leg.
#pragma once

#include <ostream>
#include <string>

namespace bench {

/// Writes the model with `legs` legs. `tube_keys` is inserted among the tube's keys (indented
/// by four spaces, e.g. "    points: {...}\n"), `sections` after the tube (top-level keys).
inline void write_serpentine(std::ostream& out, int legs, const std::string& tube_keys = "",
                             const std::string& sections = "") {
  out << "cmfm_model: 1\nparameters: {leg: 0.1, pitch: 0.025, R: 0.01, h: 3e-3}\n"
         "materials: {steel: {E: 193e9, nu: 0.3, density: 8000}}\n"
         "sections: {tube: {outer_diameter: 6e-3, wall: 0.5e-3}}\n"
         "fluids: {water: {density: 998, pressure: 1e5}}\n"
         "tubes:\n  meander:\n    section: tube\n    material: steel\n    fluid: water\n"
         "    bend_radius: R\n    max_element_length: h\n    elements_per_bend: 8\n"
         "    ends: {inlet: casing, outlet: casing}\n"
      << tube_keys << "    path:\n";
  for (int i = 0; i <= legs; ++i) {
    const bool up = i % 2 == 0;
    out << "      - [" << i << "*pitch, " << (up ? "0" : "leg") << ", 0]\n";
    out << "      - [" << i << "*pitch, " << (up ? "leg" : "0") << ", 0]\n";
  }
  out << sections;
}

}  // namespace bench
