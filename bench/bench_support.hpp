// Shared by the benchmarks: the serpentine tube model and a stopwatch.
//
// The serpentine: a 6 mm x 0.5 mm steel tube meandering in the x-y plane in legs of 0.1 m joined
// by 10 mm bends, elements of at most 3 mm (8 per bend), water at 1 bar, both ends on the casing.
// About 300 DOFs per leg.
#pragma once

#include <chrono>
#include <ostream>
#include <sstream>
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

/// The serpentine with two displacement sensors s1, s2 (z, relative to the casing) on the
/// middle leg and every fourth bend clamped to the casing (a support frame), so that the long
/// meander keeps its lowest frequencies well above zero.
inline void write_supported_serpentine(std::ostream& out, int legs) {
  std::ostringstream points, attach;
  const std::string middle = std::to_string(legs / 2) + " * (leg + (pi/2 - 2) * R)";
  points << "    points: {a: {arc_length: " << middle << " + 0.3 * leg}, b: {arc_length: " << middle
         << " + 0.7 * leg}";
  attach << "casing:\n  attach: [";
  for (int corner = 4; corner < 2 * legs; corner += 4) {
    points << ", c" << corner << ": {corner: " << corner << "}";
    attach << (corner > 4 ? ", " : "") << "meander.c" << corner;
  }
  points << "}\n";
  attach << "]\nsensors:\n  s1: {relative: [meander.a, casing], direction: [0, 0, 1]}\n"
            "  s2: {relative: [meander.b, casing], direction: [0, 0, 1]}\n";
  write_serpentine(out, legs, points.str(), attach.str());
}

/// Seconds since `start` on the steady clock.
inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace bench
