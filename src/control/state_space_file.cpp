// The state-space file both programs share (docs/state-space-file.md): one schema, written and read
// as JSON and as MATLAB v5 .mat with the same keys.
#include "cmfm/control/state_space_file.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <variant>

#include "../format.hpp"
#include "../input_file.hpp"
#include "../json_rows.hpp"
#include "cmfm/error.hpp"
#include "cmfm/io/atomic_file.hpp"
#include "cmfm/io/mat_file.hpp"

namespace cmfm::control {

namespace {

using json = nlohmann::json;

constexpr const char* kWrittenBy = "give a file written by 'cmfm statespace' or write_state_space";

// The names under which a sample time comes with a state space: python-control's `dt`, MATLAB's
// `Ts`, and spelled out. A plant with one that is not 0 is a discrete-time (z-domain) model.
const std::array<const char*, 5> kSampleTimeNames = {"dt", "Ts", "sample_time", "SampleTime",
                                                     "sample_time_s"};

bool ends_with(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Refuses a discrete-time plant: cmfm-control evaluates s-domain models (its frequency responses
// are C (j w I - A)^-1 B + D, its stability is Re(pole) < 0), and z-plane matrices read as such
// give every strategy as unstable with poles in rad/s that are none.
void refuse_discrete_time(const SourceLocation& where, const std::string& name, double sample_time) {
  if (sample_time == 0.0)
    return;  // python-control's dt = 0: continuous time
  throw InputFileError(where,
                       "the state space has the sample time " + name + " = " +
                           detail::format_number(sample_time) +
                           ": it is a discrete-time (z-domain) model, and cmfm-control evaluates "
                           "continuous-time plants only",
                       "give the continuous-time model: save it before c2d, or convert it back with d2c "
                       "(MATLAB or Octave: d2c(sys, 'zoh')) and save it without '" +
                           name + "'");
}

// Where the key `"key":` of a JSON text is (its opening quote), or 1:1 when it is not there: the
// parsed document keeps no positions (nlohmann 3.11), and a key is the place a reader looks for.
SourceLocation key_location(const std::string& path, const std::string& source, const std::string& key) {
  const std::string quoted = "\"" + key + "\"";
  for (std::size_t at = source.find(quoted); at != std::string::npos; at = source.find(quoted, at + 1)) {
    const std::size_t after = source.find_first_not_of(" \t\r\n", at + quoted.size());
    if (after != std::string::npos && source[after] == ':')
      return detail::position_in(source, at, path);
  }
  return {path, 1, 1};
}

// nlohmann's DOM builder with the position of a failure kept: its parse_error gets the byte
// offset for syntax errors, invalid UTF-8 and numbers out of the range of a double (1e400, which
// json::parse throws as out_of_range, without a position).
class PositionedDomParser {
 public:
  using json = nlohmann::json;
  explicit PositionedDomParser(json& result) : dom_(result, false) {}
  bool null() { return dom_.null(); }
  bool boolean(bool value) { return dom_.boolean(value); }
  bool number_integer(json::number_integer_t value) { return dom_.number_integer(value); }
  bool number_unsigned(json::number_unsigned_t value) { return dom_.number_unsigned(value); }
  bool number_float(json::number_float_t value, const json::string_t& text) {
    return dom_.number_float(value, text);
  }
  bool string(json::string_t& value) { return dom_.string(value); }
  bool binary(json::binary_t& value) { return dom_.binary(value); }
  bool start_object(std::size_t size) { return dom_.start_object(size); }
  bool key(json::string_t& value) { return dom_.key(value); }
  bool end_object() { return dom_.end_object(); }
  bool start_array(std::size_t size) { return dom_.start_array(size); }
  bool end_array() { return dom_.end_array(); }
  bool parse_error(std::size_t position, const std::string& token, const nlohmann::detail::exception& error) {
    // A number out of range (406) is reported after it is read whole: point at its first digit.
    constexpr int kNumberOverflow = 406;
    error_position =
        error.id == kNumberOverflow && position >= token.size() ? position - token.size() + 1 : position;
    // nlohmann quotes the bytes it read last: bytes outside printable ASCII (a stray 0xFF) as \xFF,
    // so that the message itself is valid text.
    for (const char c : std::string(error.what())) {
      const auto byte = static_cast<unsigned char>(c);
      if (byte >= 0x20 && byte < 0x7F) {
        error_message += c;
      } else {
        const char digits[] = "0123456789ABCDEF";
        error_message += std::string("\\x") + digits[byte >> 4] + digits[byte & 15];
      }
    }
    return false;
  }
  std::size_t error_position = 0;  // bytes read when the error was found (1-based: the last one read)
  std::string error_message;

 private:
  nlohmann::detail::json_sax_dom_parser<json> dom_;
};

// The keys of the schema, in the order they are written (docs/state-space-file.md).
namespace key {
constexpr const char* format = "format";
constexpr const char* format_version = "format_version";
constexpr const char* description = "description";
constexpr const char* model = "model";
constexpr const char* state_names = "state_names";
constexpr const char* state_units = "state_units";
constexpr const char* input_names = "input_names";
constexpr const char* input_units = "input_units";
constexpr const char* output_names = "output_names";
constexpr const char* output_units = "output_units";
constexpr const char* mass_flow = "mass_flow_kg_s";
constexpr const char* pressure = "pressure_pa";
constexpr const char* fluid_density = "fluid_density_kg_m3";
constexpr const char* modal_frequencies = "modal_frequencies_hz";
constexpr const char* reference_point = "reference_point_m";
constexpr const char* damping = "damping";
constexpr const char* static_correction = "static_correction";
constexpr const char* stable = "stable";
constexpr const char* stability_checked = "stability_checked";
constexpr const char* eigenvalues_checked = "stability_eigenvalues_checked";
constexpr const char* max_growth_rate = "stability_max_growth_rate_1_s";
constexpr const char* stiffness_positive_definite = "stability_stiffness_positive_definite";
constexpr const char* divergence_outside_basis = "stability_divergence_outside_basis";
constexpr const char* unstable_eigenvalues = "stability_unstable_eigenvalues_rad_s";
}  // namespace key

// One value of the schema, as both formats hold it.
using Value = std::variant<Eigen::MatrixXd, std::string, std::vector<std::string>>;

Eigen::MatrixXd scalar(double value) {
  return Eigen::MatrixXd::Constant(1, 1, value);
}

Eigen::MatrixXd column(const std::vector<double>& values) {
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

// The file as (key, value) pairs in the order of the schema: what both writers write.
std::vector<std::pair<std::string, Value>> entries(const StateSpaceFile& file) {
  const StateSpaceModel& m = file.system.model;
  std::vector<std::pair<std::string, Value>> out{
      {key::format, std::string(kStateSpaceFormat)},
      {key::format_version, scalar(kStateSpaceFormatVersion)},
      {key::description, file.description},
      {key::model, file.model},
      {"A", m.A},
      {"B", m.B},
      {"C", m.C},
      {"D", m.D},
      {key::state_names, file.state_names},
      {key::state_units, file.state_units},
      {key::input_names, file.system.input_names},
      {key::input_units, file.input_units},
      {key::output_names, file.system.output_names},
      {key::output_units, file.output_units},
      {key::mass_flow, scalar(file.mass_flow_kg_s)},
      {key::pressure, scalar(file.pressure_pa)},
      {key::fluid_density, scalar(file.fluid_density_kg_m3)},
      {key::modal_frequencies, column(file.modal_frequencies_hz)},
      {key::reference_point, Eigen::MatrixXd(file.reference_point_m)},
      {key::damping, file.damping},
      {key::static_correction, scalar(file.static_correction)}};
  if (file.stability) {
    const StabilityRecord& s = *file.stability;
    Eigen::MatrixXd unstable(static_cast<Eigen::Index>(s.unstable_eigenvalues.size()), 2);
    for (std::size_t i = 0; i < s.unstable_eigenvalues.size(); ++i)
      unstable.row(static_cast<Eigen::Index>(i)) << s.unstable_eigenvalues[i].real(),
          s.unstable_eigenvalues[i].imag();
    out.insert(out.end(), {{key::stable, scalar(s.stable)},
                           {key::stability_checked, s.checked},
                           {key::eigenvalues_checked, scalar(s.eigenvalues_checked)},
                           {key::max_growth_rate, scalar(s.max_growth_rate_1_s)},
                           {key::stiffness_positive_definite, scalar(s.stiffness_positive_definite)},
                           {key::divergence_outside_basis, scalar(s.divergence_outside_basis)},
                           {key::unstable_eigenvalues, unstable}});
  }
  return out;
}

// The keys whose 1x1 value is a boolean in JSON (true/false) and 0/1 in a .mat file.
bool is_boolean(const std::string& name) {
  return name == key::static_correction || name == key::stable || name == key::stiffness_positive_definite ||
         name == key::divergence_outside_basis;
}

// The keys whose 1x1 value is a number in JSON.
bool is_scalar(const std::string& name) {
  return name == key::mass_flow || name == key::pressure || name == key::fluid_density ||
         name == key::max_growth_rate;
}

// The keys whose value is a list of numbers in JSON (a column in a .mat file), not a matrix.
bool is_vector(const std::string& name) {
  return name == key::modal_frequencies || name == key::reference_point;
}

json document_of(const StateSpaceFile& file) {
  json document = json::object();
  for (const auto& [name, value] : entries(file)) {
    if (const auto* text = std::get_if<std::string>(&value)) {
      document[name] = *text;
    } else if (const auto* list = std::get_if<std::vector<std::string>>(&value)) {
      document[name] = *list;
    } else {
      const auto& matrix = std::get<Eigen::MatrixXd>(value);
      if (is_boolean(name))
        document[name] = matrix(0, 0) != 0.0;
      else if (name == key::format_version || name == key::eigenvalues_checked)
        document[name] = static_cast<long>(matrix(0, 0));
      else if (is_scalar(name))
        document[name] = matrix(0, 0);
      else if (is_vector(name))
        document[name] = std::vector<double>(matrix.data(), matrix.data() + matrix.size());
      else
        document[name] = detail::json_rows(matrix);
    }
  }
  return document;
}

// ---- reading -------------------------------------------------------------------------------------

// A file read into the values of the schema, whichever format: `find` the value of a key (null
// when absent), `where` the place to blame for a key.
struct Source {
  std::function<const Value*(const std::string&)> find;
  std::function<SourceLocation(const std::string&)> where;
  std::function<bool(const std::string&)> skipped;  // there, but of a kind no Value holds
  const char* format;                               // "JSON" or ".mat", for messages
};

[[noreturn]] void refuse(const Source& source, const std::string& name, const std::string& problem,
                         const std::string& fix) {
  throw InputFileError(source.where(name), problem, fix);
}

const Value& required(const Source& source, const std::string& name, const char* what) {
  if (const Value* value = source.find(name))
    return *value;
  if (source.skipped(name))
    refuse(source, name,
           "'" + name + "' in the " + source.format +
               " file is not a real matrix, a string or a list of strings (complex, sparse, a struct or "
               "more than two dimensions)",
           "save it as a real dense matrix (or strings for the names)");
  refuse(source, name, std::string("the state-space file has no ") + what + " '" + name + "'", kWrittenBy);
}

Eigen::MatrixXd matrix_of(const Source& source, const std::string& name) {
  const auto* matrix = std::get_if<Eigen::MatrixXd>(&required(source, name, "matrix"));
  if (!matrix)
    refuse(source, name, "'" + name + "' is not a real matrix",
           "give A, B, C, D as matrices (lists of rows)");
  return *matrix;
}

std::vector<std::string> names_of(const Source& source, const std::string& name, bool needed) {
  if (!needed && !source.find(name) && !source.skipped(name))
    return {};
  const Value& value = required(source, name, "list");
  if (const auto* list = std::get_if<std::vector<std::string>>(&value))
    return *list;
  if (const auto* single = std::get_if<std::string>(&value))
    return {*single};
  // An empty list reads as an empty matrix in both formats.
  if (const auto* matrix = std::get_if<Eigen::MatrixXd>(&value); matrix && matrix->size() == 0)
    return {};
  refuse(source, name, "'" + name + "' is not a list of strings",
         "give the names as strings (a cell in MATLAB)");
}

std::optional<Eigen::MatrixXd> optional_numbers(const Source& source, const std::string& name) {
  const Value* value = source.find(name);
  if (!value && !source.skipped(name))
    return std::nullopt;
  const auto* matrix = value ? std::get_if<Eigen::MatrixXd>(value) : nullptr;
  if (!matrix)
    refuse(source, name, "'" + name + "' is not a number or a list of numbers", "give numbers");
  return *matrix;
}

double optional_scalar(const Source& source, const std::string& name, double otherwise) {
  const std::optional<Eigen::MatrixXd> value = optional_numbers(source, name);
  if (!value)
    return otherwise;
  if (value->size() != 1 || !std::isfinite((*value)(0, 0)))
    refuse(source, name, "'" + name + "' is not one finite number", "give a single finite number");
  return (*value)(0, 0);
}

std::string optional_text(const Source& source, const std::string& name) {
  const Value* value = source.find(name);
  if (!value && !source.skipped(name))
    return "";
  const auto* text = value ? std::get_if<std::string>(value) : nullptr;
  if (!text) {
    // An empty string is an empty matrix in a .mat file.
    if (const auto* matrix = value ? std::get_if<Eigen::MatrixXd>(value) : nullptr;
        matrix && matrix->size() == 0)
      return "";
    refuse(source, name, "'" + name + "' is not a string", "give it as text");
  }
  return *text;
}

void refuse_discrete(const Source& source) {
  for (const char* name : kSampleTimeNames) {
    // A sample time of any other kind (a cell, a struct, sparse, complex, true) is not a
    // continuous system's either: refused as one that is not 0.
    if (source.skipped(name)) {
      refuse(
          source, name,
          std::string("the state space has a sample time '") + name +
              "' that is not a real number (a cell, a struct, sparse or complex): it may be a discrete-time "
              "model, and cmfm-control evaluates continuous-time plants only",
          std::string("save the continuous-time model without '") + name + "' (or with " + name + " = 0)");
    }
    if (const Value* value = source.find(name)) {
      const auto* matrix = std::get_if<Eigen::MatrixXd>(value);
      refuse_discrete_time(source.where(name), name, matrix && matrix->size() == 1 ? (*matrix)(0, 0) : 1.0);
    }
  }
}

std::string size_of(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + " x " + std::to_string(m.cols());
}

StateSpaceFile read_source(const std::string& path, const Source& source) {
  refuse_discrete(source);
  if (const Value* format = source.find(key::format)) {
    const auto* text = std::get_if<std::string>(format);
    if (!text || *text != kStateSpaceFormat)
      refuse(source, key::format, std::string("the file's format is not '") + kStateSpaceFormat + "'",
             "give a state-space file (or leave out 'format')");
  }
  const double version = optional_scalar(source, key::format_version, kStateSpaceFormatVersion);
  if (version != kStateSpaceFormatVersion)
    refuse(source, key::format_version,
           "format_version " + detail::format_number(version) + " is not one this cmfm reads (" +
               std::to_string(kStateSpaceFormatVersion) + ")",
           "write the file with this version of cmfm");
  StateSpaceFile file;
  StateSpaceModel& m = file.system.model;
  m.A = matrix_of(source, "A");
  m.B = matrix_of(source, "B");
  m.C = matrix_of(source, "C");
  m.D = matrix_of(source, "D");
  file.system.input_names = names_of(source, key::input_names, true);
  file.system.output_names = names_of(source, key::output_names, true);
  // A size that does not fit, at the key of the matrix or list that has it (A n x n first; B, C,
  // D and the names against A and each other).
  const Eigen::Index n = m.A.rows();
  const auto inputs = static_cast<Eigen::Index>(file.system.input_names.size());
  const auto outputs = static_cast<Eigen::Index>(file.system.output_names.size());
  if (m.A.cols() != n)
    refuse(source, "A", "A is " + size_of(m.A) + ", not square", "give A as n x n (n states)");
  if (n > 0 && m.B.rows() != n)
    refuse(source, "B", "B is " + size_of(m.B) + " but A has " + std::to_string(n) + " states",
           "give B as n x inputs");
  if (n > 0 && m.C.cols() != n)
    refuse(source, "C", "C is " + size_of(m.C) + " but A has " + std::to_string(n) + " states",
           "give C as outputs x n");
  if (n > 0 && m.B.cols() != inputs)
    refuse(source, key::input_names,
           std::to_string(inputs) + " input names for the " + std::to_string(m.B.cols()) + " columns of B",
           "give one name per input");
  if (n > 0 && m.C.rows() != outputs)
    refuse(source, key::output_names,
           std::to_string(outputs) + " output names for the " + std::to_string(m.C.rows()) + " rows of C",
           "give one name per output");
  if (m.D.size() > 0 && (m.D.rows() != outputs || m.D.cols() != inputs))
    refuse(source, "D",
           "D is " + size_of(m.D) + " but there are " + std::to_string(outputs) + " outputs and " +
               std::to_string(inputs) + " inputs",
           "give D as outputs x inputs");
  // Empty matrices (no states, or no feedthrough) read as 0 x 0: give them their sizes.
  if (n == 0) {
    m.B.resize(0, inputs);
    m.C.resize(outputs, 0);
  }
  if (m.D.size() == 0)
    m.D = Eigen::MatrixXd::Zero(outputs, inputs);

  // The optional metadata: a list given must have one entry per signal or state.
  const auto list = [&](const char* name, Eigen::Index count, const char* of) {
    std::vector<std::string> values = names_of(source, name, false);
    if (values.empty() && !source.find(name))
      return std::vector<std::string>(static_cast<std::size_t>(count));
    if (static_cast<Eigen::Index>(values.size()) != count)
      refuse(source, name,
             "'" + std::string(name) + "' has " + std::to_string(values.size()) + " entries for " +
                 std::to_string(count) + " " + of,
             std::string("give one entry for each of the ") + of + ", or leave it out");
    return values;
  };
  file.state_units = list(key::state_units, n, "states");
  file.input_units = list(key::input_units, inputs, "inputs");
  file.output_units = list(key::output_units, outputs, "outputs");
  file.state_names = list(key::state_names, n, "states");
  for (Eigen::Index i = 0; i < n; ++i)
    if (file.state_names[static_cast<std::size_t>(i)].empty())
      file.state_names[static_cast<std::size_t>(i)] = "x" + std::to_string(i + 1);
  file.mass_flow_kg_s = optional_scalar(source, key::mass_flow, 0.0);
  file.pressure_pa = optional_scalar(source, key::pressure, 0.0);
  file.fluid_density_kg_m3 = optional_scalar(source, key::fluid_density, 0.0);
  if (const auto frequencies = optional_numbers(source, key::modal_frequencies))
    file.modal_frequencies_hz.assign(frequencies->data(), frequencies->data() + frequencies->size());
  if (const auto point = optional_numbers(source, key::reference_point)) {
    if (point->size() != 3 || !point->allFinite())
      refuse(source, key::reference_point, "'reference_point_m' is not three finite numbers",
             "give the point as [x, y, z] in m");
    file.reference_point_m = Eigen::Map<const Eigen::Vector3d>(point->data());
  }
  file.damping = optional_text(source, key::damping);
  file.static_correction = optional_scalar(source, key::static_correction, 0.0) != 0.0;
  file.model = optional_text(source, key::model);
  file.description = optional_text(source, key::description);
  if (source.find(key::stable) || source.skipped(key::stable)) {
    StabilityRecord s;
    s.stable = optional_scalar(source, key::stable, 1.0) != 0.0;
    s.checked = optional_text(source, key::stability_checked);
    s.eigenvalues_checked = static_cast<int>(optional_scalar(source, key::eigenvalues_checked, 0.0));
    s.max_growth_rate_1_s = optional_scalar(source, key::max_growth_rate, 0.0);
    s.stiffness_positive_definite = optional_scalar(source, key::stiffness_positive_definite, 1.0) != 0.0;
    s.divergence_outside_basis = optional_scalar(source, key::divergence_outside_basis, 0.0) != 0.0;
    if (const auto unstable = optional_numbers(source, key::unstable_eigenvalues)) {
      if (unstable->size() > 0 && unstable->cols() != 2)
        refuse(source, key::unstable_eigenvalues,
               "'stability_unstable_eigenvalues_rad_s' is not a list of [re, im]",
               "give one [re, im] pair per eigenvalue");
      for (Eigen::Index i = 0; i < unstable->rows() && unstable->size() > 0; ++i)
        s.unstable_eigenvalues.emplace_back((*unstable)(i, 0), (*unstable)(i, 1));
    }
    file.stability = s;
  }
  try {
    validate(file);
  } catch (const InputError& error) {
    throw InputFileError({path, 1, 1}, error.problem(), error.fix());
  }
  return file;
}

// A JSON value as a Value of the schema: numbers and lists of rows as matrices (a list of numbers
// as a column), strings, lists of strings; booleans as 0/1. Anything else: nullopt (skipped).
std::optional<Value> value_of(const json& value) {
  if (value.is_string())
    return Value(value.get<std::string>());
  if (value.is_boolean())
    return Value(scalar(value.get<bool>()));
  if (value.is_number())
    return Value(scalar(value.get<double>()));
  if (value.is_null())
    return Value(scalar(0.0));  // python-control's dt = null: continuous
  if (!value.is_array())
    return std::nullopt;
  if (value.empty())
    return Value(Eigen::MatrixXd(0, 0));
  if (std::all_of(value.begin(), value.end(), [](const json& item) { return item.is_string(); }))
    return Value(value.get<std::vector<std::string>>());
  if (std::all_of(value.begin(), value.end(), [](const json& item) { return item.is_number(); })) {
    Eigen::MatrixXd out(static_cast<Eigen::Index>(value.size()), 1);
    for (std::size_t i = 0; i < value.size(); ++i)
      out(static_cast<Eigen::Index>(i), 0) = value[i].get<double>();
    return Value(out);
  }
  // A list of rows of numbers, all of one length: a matrix.
  const std::size_t width = value[0].is_array() ? value[0].size() : 0;
  const auto is_row = [&](const json& row) {
    return row.is_array() && row.size() == width &&
           std::all_of(row.begin(), row.end(), [](const json& item) { return item.is_number(); });
  };
  if (width > 0 && std::all_of(value.begin(), value.end(), is_row)) {
    Eigen::MatrixXd out(static_cast<Eigen::Index>(value.size()), static_cast<Eigen::Index>(width));
    for (std::size_t i = 0; i < value.size(); ++i)
      for (std::size_t j = 0; j < width; ++j)
        out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = value[i][j].get<double>();
    return Value(out);
  }
  return std::nullopt;
}

StateSpaceFile read_json(const std::string& path) {
  // Regular files up to 64 MiB: a device (/dev/zero) or a huge file would read without end.
  const std::string text = detail::read_input_text(path, 64u << 20, "the file");
  json document;
  PositionedDomParser parser(document);
  if (!json::sax_parse(text, &parser)) {
    const std::string message = parser.error_message.empty() ? "the parser stopped" : parser.error_message;
    throw InputFileError(
        detail::position_in(text, parser.error_position ? parser.error_position - 1 : 0, path),
        "JSON error: " + message,
        "give a file written by 'cmfm statespace -o model.json' (numbers within the range of a "
        "double, text in UTF-8)");
  }
  if (!document.is_object())
    throw InputFileError({path, 1, 1}, "the state-space file is not a JSON object", kWrittenBy);
  const auto where = [&](const std::string& name) { return key_location(path, text, name); };
  // The matrices A, B, C, D are lists of rows, checked here so that a ragged or non-numeric one is
  // reported as such (value_of would only skip it).
  std::map<std::string, Value> values;
  for (const char* name : {"A", "B", "C", "D"}) {
    if (!document.contains(name) || !document[name].is_array())
      throw InputFileError(where(name),
                           std::string("the state-space file has no matrix '") + name + "' (a list of rows)",
                           kWrittenBy);
    const json& rows = document[name];
    const auto r = static_cast<Eigen::Index>(rows.size());
    const Eigen::Index c = r && rows[0].is_array() ? static_cast<Eigen::Index>(rows[0].size()) : 0;
    Eigen::MatrixXd out(r, c);
    for (Eigen::Index i = 0; i < r; ++i) {
      const json& row = rows[static_cast<std::size_t>(i)];
      if (!row.is_array() || static_cast<Eigen::Index>(row.size()) != c)
        throw InputFileError(where(name),
                             std::string("the matrix '") + name + "' has rows of different lengths (row " +
                                 std::to_string(i + 1) + ")",
                             "give a rectangular matrix as a list of rows");
      for (Eigen::Index j = 0; j < c; ++j) {
        if (!row[static_cast<std::size_t>(j)].is_number())
          throw InputFileError(where(name),
                               std::string("the matrix '") + name +
                                   "' has an entry that is not a number (row " + std::to_string(i + 1) +
                                   ", column " + std::to_string(j + 1) + ")",
                               "give numbers only");
        out(i, j) = row[static_cast<std::size_t>(j)].get<double>();
      }
    }
    values[name] = std::move(out);
  }
  std::map<std::string, bool> skipped;
  for (const auto& [name, value] : document.items()) {
    if (values.count(name))
      continue;
    if (std::optional<Value> read = value_of(value))
      values[name] = std::move(*read);
    else
      skipped[name] = true;
  }
  // A sample time `true` (python-control: discrete, period unspecified) is discrete.
  for (const char* name : kSampleTimeNames)
    if (document.contains(name) && document[name].is_boolean())
      values[name] = scalar(document[name].get<bool>() ? 1.0 : 0.0);
  // Names given as a list with a non-string entry: said as such.
  for (const char* name : {key::input_names, key::output_names, key::state_names, key::state_units,
                           key::input_units, key::output_units}) {
    if (!document.contains(name))
      continue;
    const json& list = document[name];
    if (!list.is_array())
      throw InputFileError(where(name), std::string("'") + name + "' is not a list of strings",
                           "give the names as a list of strings");
    for (const json& entry : list)
      if (!entry.is_string())
        throw InputFileError(where(name), std::string("'") + name + "' has an entry that is not a string",
                             "give the names as strings");
  }
  const Source source{[&](const std::string& name) -> const Value* {
                        const auto at = values.find(name);
                        return at == values.end() ? nullptr : &at->second;
                      },
                      where, [&](const std::string& name) { return skipped.count(name) > 0; }, "JSON"};
  return read_source(path, source);
}

StateSpaceFile read_mat(const std::string& path) {
  std::vector<std::string> skipped;
  std::map<std::string, Value> values;
  for (MatVariable& variable : read_mat_file(path, &skipped))
    values[variable.name] = std::visit([](auto& value) { return Value(std::move(value)); }, variable.value);
  const Source source{[&](const std::string& name) -> const Value* {
                        const auto at = values.find(name);
                        return at == values.end() ? nullptr : &at->second;
                      },
                      [&](const std::string&) {
                        return SourceLocation{path, 1, 1};
                      },
                      [&](const std::string& name) {
                        return std::find(skipped.begin(), skipped.end(), name) != skipped.end();
                      },
                      ".mat"};
  return read_source(path, source);
}

}  // namespace

void validate(const StateSpaceFile& file, const std::string& where) {
  validate(file.system, where);
  const NamedSystem& s = file.system;
  const auto check = [&](const std::vector<std::string>& list, Eigen::Index count, const char* what,
                         const char* of) {
    if (static_cast<Eigen::Index>(list.size()) != count)
      throw InputError(where,
                       std::string("has ") + std::to_string(list.size()) + " " + what + " for " +
                           std::to_string(count) + " " + of,
                       std::string("give one entry of ") + what + " per " + of);
  };
  check(file.state_names, s.model.states(), "state_names", "states");
  check(file.state_units, s.model.states(), "state_units", "states");
  check(file.input_units, s.model.inputs(), "input_units", "inputs");
  check(file.output_units, s.model.outputs(), "output_units", "outputs");
  const bool finite = std::isfinite(file.mass_flow_kg_s) && std::isfinite(file.pressure_pa) &&
                      std::isfinite(file.fluid_density_kg_m3) && file.reference_point_m.allFinite();
  if (!finite)
    throw InputError(where, "has an operating point or reference point that is not finite",
                     "give finite values");
}

std::string state_space_json_text(const StateSpaceFile& file) {
  validate(file);
  // Text that is not valid UTF-8 (a file name) gets U+FFFD for its bad bytes, never an exception.
  return document_of(file).dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

void write_state_space(const std::string& path, const StateSpaceFile& file) {
  if (ends_with(path, ".json")) {
    write_file_atomically(path, state_space_json_text(file));
    return;
  }
  if (!ends_with(path, ".mat"))
    throw InputError("file '" + path + "'", "is neither a .mat nor a .json file",
                     "give a path ending in .mat or .json");
  validate(file);
  std::vector<MatVariable> variables;
  for (auto& [name, value] : entries(file))
    variables.push_back(
        {name, std::visit([](auto& held) -> decltype(MatVariable::value) { return held; }, value)});
  write_mat_file(path, variables);
}

StateSpaceFile read_state_space(const std::string& path) {
  return ends_with(path, ".mat") ? read_mat(path) : read_json(path);
}

}  // namespace cmfm::control
