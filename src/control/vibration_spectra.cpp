#include "cmfm/control/vibration_spectra.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <system_error>
#include <utility>

#include "../format.hpp"
#include "../input_file.hpp"
#include "../suggestion.hpp"
#include "cmfm/error.hpp"

namespace cmfm::control {

namespace {

using detail::format_number;

bool is_positive_finite(double value) {
  return std::isfinite(value) && value > 0.0;
}

bool is_non_negative_finite(double value) {
  return std::isfinite(value) && value >= 0.0;
}

// The integral over [a, b] (f0 <= a <= b <= f1) of the segment from (f0, p0) to (f1, p1): a power law
// when both values are positive, linear in f when one is zero.
double segment_integral(double f0, double p0, double f1, double p1, double a, double b) {
  if (!(b > a) || (p0 == 0.0 && p1 == 0.0))
    return 0.0;
  if (p0 == 0.0 || p1 == 0.0) {
    const double slope = (p1 - p0) / (f1 - f0);
    return 0.5 * ((p0 + slope * (a - f0)) + (p0 + slope * (b - f0))) * (b - a);
  }
  // int_a^b p0 (f / f0)^k df = p0 (a / f0)^k a ((b / a)^m - 1) / m with m = k + 1, written with
  // expm1 so that m -> 0 (S ~ 1 / f, the integral a logarithm) loses no digits.
  const double k = std::log(p1 / p0) / std::log(f1 / f0);
  const double m = k + 1.0;
  const double log_ratio = std::log(b / a);
  const double y = m * log_ratio;
  const double factor = std::abs(y) < 1e-8 ? log_ratio * (1.0 + 0.5 * y) : std::expm1(y) / m;
  return p0 * std::pow(a / f0, k) * a * factor;
}

double segment_value(double f0, double p0, double f1, double p1, double f) {
  if (p0 == 0.0 && p1 == 0.0)
    return 0.0;
  if (p0 == 0.0 || p1 == 0.0)
    return p0 + (p1 - p0) * (f - f0) / (f1 - f0);
  const double k = std::log(p1 / p0) / std::log(f1 / f0);
  return p0 * std::pow(f / f0, k);
}

std::string psd_where(const std::string& name) {
  return "PSD '" + name + "'";
}

// ---- vibration criteria ---------------------------------------------------------------------

enum class CriterionShape { constant_velocity, iso_vertical };

struct Criterion {
  const char* name;
  double velocity_rms;  // [m/s], one-third-octave band RMS where the velocity is constant
  CriterionShape shape;
};

constexpr Criterion kCriteria[] = {
    {"VC-A", 50e-6, CriterionShape::constant_velocity},
    {"VC-B", 25e-6, CriterionShape::constant_velocity},
    {"VC-C", 12.5e-6, CriterionShape::constant_velocity},
    {"VC-D", 6.25e-6, CriterionShape::constant_velocity},
    {"VC-E", 3.12e-6, CriterionShape::constant_velocity},
    {"operating-theatre", 100e-6, CriterionShape::iso_vertical},
    {"residential-day", 200e-6, CriterionShape::iso_vertical},
    {"office", 400e-6, CriterionShape::iso_vertical},
    {"workshop", 800e-6, CriterionShape::iso_vertical},
};

constexpr std::size_t kMaxPsdFileBytes = 64u << 20;  // docs/control-format.md

constexpr double kCriterionMinHz = 1.0;
constexpr double kCriterionMaxHz = 80.0;

// Lower case, with '_' and ' ' as '-'.
std::string normalised_name(const std::string& name) {
  std::string out;
  for (char c : name) {
    const unsigned char u = static_cast<unsigned char>(c);
    out += (c == '_' || c == ' ') ? '-' : static_cast<char>(std::tolower(u));
  }
  return out;
}

// ---- CSV ------------------------------------------------------------------------------------

struct Cell {
  std::string text;  // without surrounding blanks
  int column;        // 1-based column of the text (of the cell's start when it is empty)
  int start_column;  // 1-based column just after the preceding comma (1 for the first cell)
};

bool is_blank(char c) {
  return c == ' ' || c == '\t';
}

std::vector<Cell> split_cells(const std::string& line) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string::npos ? line.size() : comma;
    std::size_t first = start, last = end;
    while (first < last && is_blank(line[first]))
      ++first;
    while (last > first && is_blank(line[last - 1]))
      --last;
    cells.push_back({line.substr(first, last - first), static_cast<int>((first < last ? first : start) + 1),
                     static_cast<int>(start + 1)});
    if (comma == std::string::npos)
      break;
    start = comma + 1;
  }
  return cells;
}

enum class ParseResult { ok, not_a_number, out_of_range };

ParseResult parse_number(const std::string& text, double& value) {
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (first != last && *first == '+' && last - first > 1 && first[1] != '-' && first[1] != '+')
    ++first;
  if (first == last)
    return ParseResult::not_a_number;
  const auto [end, error] = std::from_chars(first, last, value, std::chars_format::general);
  if (end != last)
    return ParseResult::not_a_number;
  if (error == std::errc::result_out_of_range)
    return ParseResult::out_of_range;
  return error == std::errc() ? ParseResult::ok : ParseResult::not_a_number;
}

class CsvReader {
 public:
  explicit CsvReader(std::string path) : path_(std::move(path)) {}

  std::string at(int line, int column) const {
    return path_ + ":" + std::to_string(line) + ":" + std::to_string(column);
  }
  [[noreturn]] void fail(int line, int column, const std::string& problem, const std::string& fix) const {
    throw InputError(at(line, column), problem, fix);
  }

  // The number in `cell`, or an InputError naming what it is.
  double number(const Cell& cell, int line, const std::string& what) const {
    double value = 0.0;
    switch (parse_number(cell.text, value)) {
      case ParseResult::ok:
        return value;
      case ParseResult::out_of_range:
        fail(line, cell.column, "the " + what + " '" + cell.text + "' is out of the range of a double",
             "give a finite number");
      case ParseResult::not_a_number:
        break;
    }
    fail(line, cell.column,
         cell.text.empty() ? "the " + what + " cell is empty"
                           : "the " + what + " '" + cell.text + "' is not a number",
         "give two numbers per row: frequency [Hz], PSD [(m/s^2)^2/Hz]");
  }

  void check_cell_count(const std::vector<Cell>& cells, int line, const std::string& raw_line,
                        const std::string& what) const {
    if (cells.size() == 2)
      return;
    const std::string problem = "the " + what + " has " + std::to_string(cells.size()) + " cell" +
                                (cells.size() == 1 ? "" : "s") + ", not 2";
    const std::string fix =
        what == "header" ? "give two column names (e.g. frequency_hz,psd) or no header"
                         : "give two comma-separated numbers per row: frequency [Hz], PSD [(m/s^2)^2/Hz]";
    const int column = cells.size() > 2 ? cells[2].start_column : static_cast<int>(raw_line.size()) + 1;
    fail(line, column, problem, fix);
  }

  AccelerationPsd read(const std::string& name) {
    namespace fs = std::filesystem;
    std::error_code error;
    if (!fs::exists(path_, error)) {
      fail(1, 1, "the PSD file does not exist" + (error ? " (" + error.message() + ")" : std::string()),
           "check the path");
    }
    // Regular files only, opened without blocking (a FIFO), up to 64 MiB (a device such as
    // /dev/zero, or a huge file, would read without end).
    const std::string text = detail::read_input_file(path_, kMaxPsdFileBytes, "the PSD file");

    std::vector<double> frequencies, psd;
    int line_number = 0, previous_line = 0;
    bool seen_content = false;
    for (std::size_t begin = 0; begin < text.size();) {
      const std::size_t end = std::min(text.find('\n', begin), text.size());
      std::string line = text.substr(begin, end - begin);
      begin = end + 1;
      ++line_number;
      if (line_number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0)
        line.erase(0, 3);
      if (!line.empty() && line.back() == '\r')
        line.pop_back();
      const std::size_t hash = line.find('#');
      if (hash != std::string::npos)
        line.erase(hash);
      if (std::all_of(line.begin(), line.end(), [](char c) { return is_blank(c); }))
        continue;
      const std::vector<Cell> cells = split_cells(line);

      if (!seen_content) {
        seen_content = true;
        const bool any_number = std::any_of(cells.begin(), cells.end(), [](const Cell& cell) {
          double ignored = 0.0;
          return parse_number(cell.text, ignored) != ParseResult::not_a_number;
        });
        if (!any_number) {
          check_cell_count(cells, line_number, line, "header");
          continue;
        }
      }

      check_cell_count(cells, line_number, line, "row");
      const double frequency = number(cells[0], line_number, "frequency");
      const double value = number(cells[1], line_number, "PSD");
      if (!is_positive_finite(frequency)) {
        fail(line_number, cells[0].column, "the frequency " + cells[0].text + " Hz is not > 0 and finite",
             "give positive frequencies [Hz]");
      }
      if (!frequencies.empty() && !(frequency > frequencies.back())) {
        fail(line_number, cells[0].column,
             "the frequency " + cells[0].text + " Hz is not greater than the " +
                 format_number(frequencies.back()) + " Hz of line " + std::to_string(previous_line),
             "sort the rows by strictly increasing frequency and remove duplicates");
      }
      if (!is_non_negative_finite(value)) {
        fail(line_number, cells[1].column, "the PSD " + cells[1].text + " is not >= 0 and finite",
             "give PSD values >= 0 [(m/s^2)^2/Hz]");
      }
      frequencies.push_back(frequency);
      psd.push_back(value);
      previous_line = line_number;
    }
    if (frequencies.size() < 2) {
      fail(std::max(line_number, 1), 1,
           "the PSD file has " + std::to_string(frequencies.size()) + " data row" +
               (frequencies.size() == 1 ? "" : "s") + "; a PSD needs at least 2",
           "give at least two rows: frequency [Hz], PSD [(m/s^2)^2/Hz]");
    }
    const std::string psd_name = name.empty() ? fs::path(path_).stem().string() : name;
    return AccelerationPsd(psd_name, std::move(frequencies), std::move(psd));
  }

 private:
  std::string path_;
};

}  // namespace

double third_octave_relative_bandwidth() {
  return std::pow(2.0, 1.0 / 6.0) - std::pow(2.0, -1.0 / 6.0);
}

double acceleration_psd_of_third_octave_velocity(double velocity_rms, double frequency_hz) {
  if (!is_non_negative_finite(velocity_rms)) {
    throw InputError("one-third-octave velocity",
                     "the velocity " + format_number(velocity_rms) + " m/s is not >= 0 and finite",
                     "give the band RMS velocity [m/s]");
  }
  if (!is_positive_finite(frequency_hz)) {
    throw InputError("one-third-octave velocity",
                     "the band centre " + format_number(frequency_hz) + " Hz is not > 0 and finite",
                     "give a positive frequency [Hz]");
  }
  const double omega = 2 * M_PI * frequency_hz;
  return omega * omega * velocity_rms * velocity_rms / (third_octave_relative_bandwidth() * frequency_hz);
}

AccelerationPsd::AccelerationPsd(std::string name, std::vector<double> frequencies_hz,
                                 std::vector<double> psd)
    : name_(std::move(name)), frequencies_hz_(std::move(frequencies_hz)), psd_(std::move(psd)) {
  const std::string where = psd_where(name_);
  if (frequencies_hz_.size() != psd_.size()) {
    throw InputError(where,
                     std::to_string(frequencies_hz_.size()) + " frequencies but " +
                         std::to_string(psd_.size()) + " PSD values",
                     "give one PSD value per frequency");
  }
  if (frequencies_hz_.size() < 2) {
    throw InputError(where, std::to_string(frequencies_hz_.size()) + " breakpoints; a PSD needs at least 2",
                     "give the PSD at two or more frequencies");
  }
  for (std::size_t i = 0; i < frequencies_hz_.size(); ++i) {
    const std::string point = "breakpoint " + std::to_string(i + 1);
    if (!is_positive_finite(frequencies_hz_[i])) {
      throw InputError(
          where, point + ": the frequency " + format_number(frequencies_hz_[i]) + " Hz is not > 0 and finite",
          "give positive frequencies [Hz]");
    }
    if (i > 0 && !(frequencies_hz_[i] > frequencies_hz_[i - 1])) {
      throw InputError(where,
                       point + ": the frequency " + format_number(frequencies_hz_[i]) +
                           " Hz is not greater than the previous one, " +
                           format_number(frequencies_hz_[i - 1]) + " Hz",
                       "give strictly increasing frequencies");
    }
    if (!is_non_negative_finite(psd_[i])) {
      throw InputError(where, point + ": the PSD " + format_number(psd_[i]) + " is not >= 0 and finite",
                       "give PSD values >= 0 [(m/s^2)^2/Hz]");
    }
  }
}

double AccelerationPsd::value(double frequency_hz) const {
  if (!std::isfinite(frequency_hz)) {
    throw InputError(psd_where(name_), "the frequency " + format_number(frequency_hz) + " Hz is not finite",
                     "give a finite frequency [Hz]");
  }
  if (frequency_hz < frequencies_hz_.front() || frequency_hz > frequencies_hz_.back())
    return 0.0;
  if (frequency_hz == frequencies_hz_.back())
    return psd_.back();
  const std::size_t i = static_cast<std::size_t>(
      std::upper_bound(frequencies_hz_.begin(), frequencies_hz_.end(), frequency_hz) -
      frequencies_hz_.begin() - 1);
  return segment_value(frequencies_hz_[i], psd_[i], frequencies_hz_[i + 1], psd_[i + 1], frequency_hz);
}

std::vector<double> AccelerationPsd::values(const std::vector<double>& frequencies_hz) const {
  std::vector<double> out;
  out.reserve(frequencies_hz.size());
  for (double f : frequencies_hz)
    out.push_back(value(f));
  return out;
}

double AccelerationPsd::mean_square(double min_frequency_hz, double max_frequency_hz) const {
  if (!(std::isfinite(min_frequency_hz) && std::isfinite(max_frequency_hz))) {
    throw InputError(psd_where(name_),
                     "the band [" + format_number(min_frequency_hz) + ", " + format_number(max_frequency_hz) +
                         "] Hz has a bound that is not finite",
                     "give finite band edges [Hz]");
  }
  if (min_frequency_hz > max_frequency_hz) {
    throw InputError(psd_where(name_),
                     "the band [" + format_number(min_frequency_hz) + ", " + format_number(max_frequency_hz) +
                         "] Hz has its lower edge above the upper one",
                     "give the lower edge first");
  }
  const double a = std::max(min_frequency_hz, frequencies_hz_.front());
  const double b = std::min(max_frequency_hz, frequencies_hz_.back());
  double total = 0.0;
  for (std::size_t i = 0; i + 1 < frequencies_hz_.size(); ++i) {
    const double lo = std::max(a, frequencies_hz_[i]);
    const double hi = std::min(b, frequencies_hz_[i + 1]);
    if (hi > lo)
      total += segment_integral(frequencies_hz_[i], psd_[i], frequencies_hz_[i + 1], psd_[i + 1], lo, hi);
  }
  return total;
}

double AccelerationPsd::mean_square() const {
  return mean_square(frequencies_hz_.front(), frequencies_hz_.back());
}

double AccelerationPsd::rms(double min_frequency_hz, double max_frequency_hz) const {
  return std::sqrt(mean_square(min_frequency_hz, max_frequency_hz));
}

double AccelerationPsd::rms() const {
  return std::sqrt(mean_square());
}

AccelerationPsd flat_psd(double level, double min_frequency_hz, double max_frequency_hz, std::string name) {
  if (!is_non_negative_finite(level)) {
    throw InputError(psd_where(name), "the level " + format_number(level) + " is not >= 0 and finite",
                     "give the PSD level [(m/s^2)^2/Hz]");
  }
  if (!(is_positive_finite(min_frequency_hz) && std::isfinite(max_frequency_hz) &&
        min_frequency_hz < max_frequency_hz)) {
    throw InputError(psd_where(name),
                     "the band [" + format_number(min_frequency_hz) + ", " + format_number(max_frequency_hz) +
                         "] Hz is not 0 < f_lo < f_hi (finite)",
                     "give finite band edges with 0 < f_lo < f_hi [Hz]");
  }
  return AccelerationPsd(std::move(name), {min_frequency_hz, max_frequency_hz}, {level, level});
}

std::vector<std::string> vibration_criterion_names() {
  std::vector<std::string> names;
  for (const Criterion& criterion : kCriteria)
    names.emplace_back(criterion.name);
  return names;
}

AccelerationPsd vibration_criterion(const std::string& name, const VibrationCriterionOptions& options) {
  const double max_frequency_hz = options.max_frequency_hz;
  const Criterion* found = nullptr;
  for (const Criterion& criterion : kCriteria) {
    if (normalised_name(criterion.name) == normalised_name(name))
      found = &criterion;
  }
  if (!found) {
    std::vector<std::string> normalised;
    for (const std::string& valid : vibration_criterion_names())
      normalised.push_back(normalised_name(valid));
    const std::string nearest = detail::suggestion(normalised_name(name), normalised);
    std::string hint;
    for (const std::string& valid : vibration_criterion_names()) {
      if (!nearest.empty() && normalised_name(valid) == nearest)
        hint = " (did you mean '" + valid + "'?)";
    }
    throw InputError("vibration criterion", "unknown vibration criterion '" + name + "'" + hint,
                     "use one of: " + detail::join(vibration_criterion_names()));
  }
  if (!(std::isfinite(max_frequency_hz) && max_frequency_hz >= kCriterionMaxHz)) {
    throw InputError(
        "vibration criterion '" + std::string(found->name) + "'",
        "the upper frequency " + format_number(max_frequency_hz) + " Hz is not >= 80 Hz and finite",
        "give 80 Hz (the criteria's defined range is 1 to 80 Hz) or more to extend the "
        "constant-velocity part; use mean_square(f_lo, f_hi) for a narrower band");
  }
  const double v = found->velocity_rms;
  std::vector<double> frequencies, psd;
  auto add = [&](double f, double value) {
    frequencies.push_back(f);
    psd.push_back(value);
  };
  if (found->shape == CriterionShape::constant_velocity || !options.iso_shape_below_8_hz) {
    add(kCriterionMinHz, acceleration_psd_of_third_octave_velocity(v, kCriterionMinHz));
  } else {
    // ISO 2631-2:1989 vertical shape: band RMS acceleration a8 = 2 pi 8 Hz v from 4 to 8 Hz,
    // a8 (f / 4 Hz)^(-1/2) from 1 to 4 Hz; S = a^2 / (b f) with b the relative bandwidth.
    const double a8 = 2 * M_PI * 8.0 * v;
    const double b = third_octave_relative_bandwidth();
    add(1.0, 4.0 * a8 * a8 / (b * 1.0));
    add(4.0, a8 * a8 / (b * 4.0));
    add(8.0, acceleration_psd_of_third_octave_velocity(v, 8.0));
  }
  add(kCriterionMaxHz, acceleration_psd_of_third_octave_velocity(v, kCriterionMaxHz));
  if (max_frequency_hz > kCriterionMaxHz)
    add(max_frequency_hz, acceleration_psd_of_third_octave_velocity(v, max_frequency_hz));
  return AccelerationPsd(found->name, std::move(frequencies), std::move(psd));
}

AccelerationPsd read_psd_csv(const std::string& path, const std::string& name) {
  return CsvReader(path).read(name);
}

}  // namespace cmfm::control
