// cmfm/control/vibration_spectra.hpp: vibration spectra (one-sided acceleration PSDs), the generic
// vibration criteria as PSDs, and measured PSDs from CSV files.
//
// Units: frequency [Hz], acceleration PSD [(m/s^2)^2/Hz] (one-sided: the mean square is the integral
// over f > 0), mean square [(m/s^2)^2], RMS [m/s^2], velocity [m/s].
//
// Interpolation between breakpoints (f_i, S_i), i = 0 .. n-1:
//   S_i > 0 and S_i+1 > 0:  a power law (a straight line in log-log),
//                           S(f) = S_i (f / f_i)^k with k = ln(S_i+1 / S_i) / ln(f_i+1 / f_i);
//   either of them is 0:    linear in f (S_i + (S_i+1 - S_i) (f - f_i) / (f_i+1 - f_i)), since a
//                           power law cannot reach zero; both 0 gives a zero segment.
//   outside [f_0, f_n-1]:   0.
// Integrals over a band are the exact integrals of this piecewise function (no quadrature), so a
// PSD given as straight log-log segments (every vibration criterion below) integrates exactly.
//
// The generic vibration criteria
// ------------------------------
// Each criterion is a one-third-octave band RMS velocity v(f) [m/s]. In a one-third-octave band
// centred on f, of width B(f) = (2^(1/6) - 2^(-1/6)) f = 0.2316 f, a flat velocity PSD v^2 / B gives
// the band RMS v; the acceleration PSD is then
//   S(f) = (2 pi f)^2 v(f)^2 / B(f)                                  [(m/s^2)^2/Hz]
// (acceleration_psd_of_third_octave_velocity). Where v is constant, S grows in proportion to f.
//
// What is implemented (the numbers are those of the sources below; the curves are defined over
// 1 to 80 Hz, the range of the one-third-octave bands 1 ... 80 Hz of ISO 2631-2):
//   name                 band RMS velocity v   shape
//   "VC-A"                50    um/s          v constant from 1 to 80 Hz
//   "VC-B"                25    um/s          v constant from 1 to 80 Hz
//   "VC-C"                12.5  um/s          v constant from 1 to 80 Hz
//   "VC-D"                 6.25 um/s          v constant from 1 to 80 Hz
//   "VC-E"                 3.12 um/s          v constant from 1 to 80 Hz
//   "operating-theatre"  100    um/s          v constant from 8 to 80 Hz, ISO shape below 8 Hz
//   "residential-day"    200    um/s          ISO base curve x 2, as above
//   "office"             400    um/s          ISO base curve x 4, as above
//   "workshop"           800    um/s          ISO base curve x 8, as above
// - The velocities are those of C. G. Gordon, "Generic criteria for vibration-sensitive
//   equipment", Proc. SPIE 1619 (1991), Table 1 (2000, 1000, 500, 250, 125 uin/s for VC-A ... VC-E;
//   32000, 16000, 8000, 4000 uin/s for workshop, office, residential day, operating theatre), the
//   reference [23] of the thesis' Fig. 3.10 and 6.10.
// - VC-A ... VC-E are constant velocity over 1 to 80 Hz: the form of H. Amick, M. Gendreau, T. Busch,
//   C. Gordon, "Evolving criteria for research facilities: vibration", Proc. SPIE 5933 (2005), and of
//   IEST-RP-CC012. Gordon's 1991 form gave VC-A and VC-B a constant-acceleration segment
//   (260 ug and 130 ug) between 4 and 8 Hz, i.e. higher allowed velocity there; it is not
//   implemented.
// - The ISO curves (Gordon's "ISO guidelines for people in buildings") are the vertical (z-axis)
//   base curve of ISO 2631-2:1989 scaled by its multiplying factors 1, 2, 4, 8: constant velocity
//   from 8 to 80 Hz (0.005 m/s^2 / (2 pi 8 Hz) = 99.5 um/s, rounded to 100 um/s as Gordon does),
//   constant acceleration from 4 to 8 Hz (a = 2 pi 8 Hz x v) and acceleration growing as f^(-1/2)
//   from 4 down to 1 Hz (a(1 Hz) = 2 a(4 Hz); the base curve's 0.01 m/s^2 at 1 Hz). ISO 2631-2:2003
//   no longer gives these curves.
// - ISO 2631-2:1989 gives 2 to 4 for residential areas by day; Gordon (and this file) uses 2.
// - The papers' full text was not at hand when this was written: the numbers follow their widely
//   reproduced tables (a consistency check: 260 ug and 130 ug are 2 pi 8 Hz x 50 and 25 um/s).
// - The ASML norm of the thesis' Fig. 6.10 (its reference [55]) is not public and not included.
// Above 80 Hz the sources define nothing; vibration_criterion can extend the constant-velocity part
// to a higher frequency on request (the thesis' figures draw the curves up to 1000 Hz), which is an
// extrapolation, not part of the criteria. It can also draw the ISO curves as constant velocity
// down to 1 Hz (VibrationCriterionOptions), should a figure need them as straight lines.
//
// Failure modes: every function validates its arguments and throws cmfm::InputError saying what is
// wrong and what to do; read_psd_csv reports "path:line:column" (1-based) for every rejection.
#pragma once

#include <string>
#include <vector>

namespace cmfm::control {

/// 2^(1/6) - 2^(-1/6) = 0.23156...: the width of a one-third-octave band divided by its centre
/// frequency (base-2 bands, edges f 2^(-1/6) and f 2^(1/6)).
double third_octave_relative_bandwidth();

/// (2 pi f)^2 v^2 / (third_octave_relative_bandwidth() f) [(m/s^2)^2/Hz]: the flat acceleration PSD
/// that gives the RMS velocity v [m/s] in the one-third-octave band centred on f [Hz]. Throws
/// InputError for v not >= 0 and finite or f not > 0 and finite.
double acceleration_psd_of_third_octave_velocity(double velocity_rms, double frequency_hz);

/// A one-sided acceleration PSD [(m/s^2)^2/Hz] given by breakpoints (see the file comment for the
/// interpolation): zero outside [min_frequency_hz(), max_frequency_hz()].
class AccelerationPsd {
 public:
  /// Throws InputError (naming the PSD and the breakpoint) for fewer than 2 breakpoints, lists of
  /// different lengths, a frequency not > 0 and finite, frequencies not strictly increasing, or a
  /// PSD value not >= 0 and finite.
  AccelerationPsd(std::string name, std::vector<double> frequencies_hz, std::vector<double> psd);

  const std::string& name() const { return name_; }
  const std::vector<double>& frequencies_hz() const { return frequencies_hz_; }
  /// The PSD at the breakpoints [(m/s^2)^2/Hz].
  const std::vector<double>& psd() const { return psd_; }
  double min_frequency_hz() const { return frequencies_hz_.front(); }
  double max_frequency_hz() const { return frequencies_hz_.back(); }

  /// S(f) [(m/s^2)^2/Hz]; 0 outside the breakpoints. Throws InputError for a non-finite f.
  double value(double frequency_hz) const;
  /// value() at each frequency.
  std::vector<double> values(const std::vector<double>& frequencies_hz) const;

  /// The exact integral of S over [f_lo, f_hi] [(m/s^2)^2] (the part outside the breakpoints adds
  /// nothing). Throws InputError for a non-finite bound or f_lo > f_hi.
  double mean_square(double min_frequency_hz, double max_frequency_hz) const;
  /// Over the whole PSD.
  double mean_square() const;
  /// sqrt(mean_square(f_lo, f_hi)) [m/s^2].
  double rms(double min_frequency_hz, double max_frequency_hz) const;
  double rms() const;

 private:
  std::string name_;
  std::vector<double> frequencies_hz_, psd_;
};

/// The PSD `level` [(m/s^2)^2/Hz] between f_lo and f_hi [Hz] and 0 elsewhere; its RMS is
/// sqrt(level (f_hi - f_lo)). Throws InputError for level not >= 0 and finite or not 0 < f_lo < f_hi
/// (finite).
AccelerationPsd flat_psd(double level, double min_frequency_hz, double max_frequency_hz,
                         std::string name = "flat");

/// The names vibration_criterion accepts, in the order of the file comment's table:
/// VC-A, VC-B, VC-C, VC-D, VC-E, operating-theatre, residential-day, office, workshop.
std::vector<std::string> vibration_criterion_names();

/// How vibration_criterion draws a criterion beyond its definition.
struct VibrationCriterionOptions {
  /// The upper end [Hz], >= 80. Above 80 Hz the constant-velocity part is extended: an
  /// extrapolation (the thesis' figures draw the criteria to 1000 Hz).
  double max_frequency_hz = 80.0;
  /// false: the ISO curves are constant velocity down to 1 Hz as well (straight lines like the VC
  /// curves) instead of following the ISO 2631-2 vertical shape below 8 Hz. VC curves are unchanged.
  bool iso_shape_below_8_hz = true;
};

/// The criterion `name` (see the file comment) as an acceleration PSD from 1 Hz to
/// options.max_frequency_hz. Names match ignoring case, with '_' or ' ' for '-' ("vc_a",
/// "Residential day"); the PSD is named with the canonical name. Throws InputError for an unknown
/// name (listing the valid ones) or max_frequency_hz not >= 80 and finite.
AccelerationPsd vibration_criterion(const std::string& name, const VibrationCriterionOptions& options = {});

/// A measured PSD from a CSV file:
///   # comments (from '#' to the end of a line) and blank lines anywhere
///   frequency_hz,psd          <- optional header: the first content line, when none of its cells
///   1.0,2.5e-6                   is a number; it must have 2 cells
///   2.0,3.1e-6                <- data: frequency [Hz], PSD [(m/s^2)^2/Hz], comma-separated
/// Cells may have surrounding spaces or tabs; lines may end in CRLF; a UTF-8 byte-order mark is
/// skipped. The PSD is named `name`, or the file's stem when `name` is empty. Throws InputError with
/// where = "path:line:column" for: a file that cannot be read (line 1, column 1), a row without
/// exactly 2 cells (the column where the extra cell starts, or the end of the row when one is
/// missing), a cell that is not a number, a frequency not > 0 and finite or not greater than the
/// previous one, a PSD not >= 0 and finite, and fewer than 2 data rows (at the last line).
AccelerationPsd read_psd_csv(const std::string& path, const std::string& name = "");

}  // namespace cmfm::control
