// Private: reading YAML input files with schema checks, "did you mean" suggestions, numbers as
// muparser expressions of named parameters, and errors at file:line:column (InputFileError).
// Shared by the model-file loader and the control-evaluation loader.
#pragma once

#include <muParser.h>
#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../input_file.hpp"
#include "../suggestion.hpp"
#include "cmfm/error.hpp"

namespace cmfm::detail {

// One YAML node with the file it came from.
struct Located {
  YAML::Node node;
  std::string file;
};

// The text with every line break as '\n': CR LF (Windows) and a lone CR (classic Mac OS) both
// end a line in YAML (YAML 1.2 §5.4), but yaml-cpp 0.7 reads a lone CR as part of the line, so
// that a CR-only file is one line; after this, lines and columns count as an editor shows them.
inline std::string with_newlines(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\r')
      out += text[i];
    else if (i + 1 >= text.size() || text[i + 1] != '\n')
      out += '\n';
  }
  return out;
}

// Whether `line` is a YAML document marker `marker` ("---" or "..."): at column 1, followed by a
// blank or the end of the line.
inline bool is_document_marker(const std::string& line, const char* marker) {
  return line.rfind(marker, 0) == 0 && (line.size() == 3 || line[3] == ' ' || line[3] == '\t');
}

// Parses the one YAML document of `text` (after with_newlines). yaml-cpp's YAML::Load returns the
// first document and silently drops everything after a '...' end marker or a second '---'; an
// input file holds one document, so any content after the first is refused where it starts.
// An empty text (blank lines and comments) or a null document is refused at 1:1 with
// `start_hint` ("start it with 'cmfm_model: 1' ...").
inline YAML::Node load_one_document(const std::string& text, const std::string& file,
                                    const std::string& start_hint) {
  bool content = false, ended = false;
  for (std::size_t begin = 0; begin < text.size();) {
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    const std::string line = text.substr(begin, end - begin);
    const std::size_t first = line.find_first_not_of(" \t");
    const bool blank = first == std::string::npos || line[first] == '#';
    if (is_document_marker(line, "---")) {
      if (content || ended)
        throw InputFileError(position_in(text, begin, file),
                             "the file holds more than one YAML document (a second '---' starts here)",
                             "keep one document per file; a model combines files with 'include:'");
      const std::size_t rest = line.find_first_not_of(" \t", 3);
      content = rest != std::string::npos && line[rest] != '#';
    } else if (is_document_marker(line, "...")) {
      ended = content = true;
    } else if (!blank && ended) {
      throw InputFileError(position_in(text, begin + first, file),
                           "content after the document end marker '...' (YAML would drop it silently)",
                           "remove the '...' line, or the text after it");
    } else if (!blank && line[0] != '%') {
      content = true;
    }
    begin = end + 1;
  }
  // The scan above leaves one document; YAML::Load reads it (YAML::LoadAll could say so too, but
  // yaml-cpp 0.7's LoadAll loops without end on some garbage that Load refuses).
  YAML::Node document;
  try {
    document = YAML::Load(text);
  } catch (const YAML::ParserException& error) {
    throw InputFileError(
        {file, error.mark.line + 1, error.mark.column + 1}, "YAML syntax error: " + error.msg,
        "fix the syntax (indentation with spaces, 'key: value', lists in [ ] or '- ' lines)");
  } catch (const YAML::Exception& error) {
    throw InputFileError({file, std::max(1, error.mark.line + 1), std::max(1, error.mark.column + 1)},
                         "YAML error: " + error.msg, "fix the syntax");
  }
  if (!document.IsDefined() || document.IsNull()) {
    bool blank = true;
    std::istringstream lines(text);
    for (std::string line; blank && std::getline(lines, line);) {
      const std::size_t first = line.find_first_not_of(" \t");
      blank = first == std::string::npos || line[first] == '#' || is_document_marker(line, "---") ||
              is_document_marker(line, "...");
    }
    throw InputFileError({file, 1, 1}, blank ? "the file is empty" : "the file's YAML is a null value",
                         start_hint);
  }
  return document;
}

// Offset of the first comma of `expression` that is not inside a function call's argument list
// (min(a, b)), or npos. muparser reads such a comma as a separator of several results and returns
// the last, so that a decimal comma "0,25" gives 25 (and "7,8e3" gives 8000) without an error.
inline std::size_t decimal_comma(const std::string& expression) {
  std::vector<bool> call;  // per open parenthesis: does it open a function's arguments?
  for (std::size_t i = 0; i < expression.size(); ++i) {
    const char c = expression[i];
    if (c == '(') {
      std::size_t name_end = i;
      while (name_end > 0 && expression[name_end - 1] == ' ')
        --name_end;
      std::size_t name_begin = name_end;
      while (name_begin > 0 && (std::isalnum(static_cast<unsigned char>(expression[name_begin - 1])) ||
                                expression[name_begin - 1] == '_'))
        --name_begin;
      call.push_back(name_begin < name_end &&
                     (std::isalpha(static_cast<unsigned char>(expression[name_begin])) ||
                      expression[name_begin] == '_'));
    } else if (c == ')' && !call.empty()) {
      call.pop_back();
    } else if (c == ',' && (call.empty() || !call.back())) {
      return i;
    }
  }
  return std::string::npos;
}

class YamlReader {
 public:
  // `parameters` are the names an expression may use; `format_document` is the document that
  // describes the file's keys (named in "lacks the key" messages).
  YamlReader(const std::map<std::string, double>& parameters, std::string format_document)
      : parameters_(parameters), format_document_(std::move(format_document)) {}

  // ---- locations and errors ----------------------------------------------------------
  SourceLocation where(const Located& value) const {
    const YAML::Mark mark = value.node.Mark();
    return {value.file, mark.line + 1, mark.column + 1};
  }
  [[noreturn]] void fail(const Located& value, const std::string& problem, const std::string& fix) const {
    throw InputFileError(where(value), problem, fix);
  }
  // A library's InputError, reported at `value`: "where: problem" at the file position.
  [[noreturn]] void fail(const Located& value, const InputError& error) const {
    throw InputFileError(where(value), (error.where().empty() ? "" : error.where() + ": ") + error.problem(),
                         error.fix());
  }
  // Runs a library call and gives any InputError it throws the location of `value`.
  template <class Call>
  auto at(const Located& value, Call&& call) -> decltype(call()) {
    try {
      return call();
    } catch (const InputFileError&) {
      throw;
    } catch (const InputError& error) {
      fail(value, error);
    }
  }

  // ---- schema ------------------------------------------------------------------------
  Located child(const Located& map, const std::string& key) const { return {map.node[key], map.file}; }
  bool has(const Located& map, const std::string& key) const {
    return map.node.IsMap() && map.node[key].IsDefined() && !map.node[key].IsNull();
  }

  void require_map(const Located& value, const std::string& what) const {
    if (!value.node.IsMap())
      fail(value, what + " must be a mapping of keys to values",
           "write it as 'key: value' lines or {key: value, ...}");
  }
  void require_sequence(const Located& value, const std::string& what) const {
    if (!value.node.IsSequence())
      fail(value, what + " must be a list", "write it as [a, b, ...] or as '- item' lines");
  }
  // Every key of `map` must be one of `allowed`; required ones must be present.
  void check_keys(const Located& map, const std::string& what, const std::vector<std::string>& allowed,
                  const std::vector<std::string>& required = {}) const {
    require_map(map, what);
    std::map<std::string, YAML::Mark> seen;
    for (const auto& entry : map.node) {
      const Located key{entry.first, map.file};
      const std::string name = entry.first.Scalar();
      if (const auto it = seen.find(name); it != seen.end()) {
        fail(key,
             "the key '" + name + "' is given twice in " + what + " (first at line " +
                 std::to_string(it->second.line + 1) + ")",
             "keep one of them");
      }
      seen.emplace(name, entry.first.Mark());
      if (const std::size_t nul = name.find('\0'); nul != std::string::npos) {
        fail(key, "a key in " + what + " contains a NUL character (\\0) after '" + name.substr(0, nul) + "'",
             "remove the \\0");
      }
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
        const std::string guess = suggestion(name, allowed);
        fail(key, "unknown key '" + name + "' in " + what,
             guess.empty() ? "the keys allowed here are: " + join(allowed)
                           : "did you mean '" + guess + "'? (allowed: " + join(allowed) + ")");
      }
    }
    for (const std::string& key : required) {
      if (!has(map, key))
        fail(map, what + " lacks the key '" + key + "'", "add '" + key + ":' (see " + format_document_ + ")");
    }
  }

  // ---- values --------------------------------------------------------------------------
  std::string text(const Located& value, const std::string& what) const {
    if (!value.node.IsScalar())
      fail(value, what + " must be a single value", "give a name or a number, not a list or mapping");
    // A NUL ("\0" in double quotes) would silently cut a file path or a name short at the C API.
    if (const std::size_t nul = value.node.Scalar().find('\0'); nul != std::string::npos)
      fail(value, what + " contains a NUL character (\\0) after '" + value.node.Scalar().substr(0, nul) + "'",
           "remove the \\0: names and file paths cannot hold a NUL");
    return value.node.Scalar();
  }

  double number(const Located& value, const std::string& what) const {
    if (!value.node.IsDefined() || value.node.IsNull())
      fail(value, what + " is missing", "give a number");
    if (!value.node.IsScalar())
      fail(value, what + " must be a number or an expression",
           "give a number such as 0.01, or an expression such as 2*r");
    try {
      return evaluate(value.node.Scalar(), what);
    } catch (const InputError& error) {
      fail(value, error.problem(), error.fix());
    }
  }

  // The value of a number or a muparser expression of the parameters, as in a file's numeric
  // field; throws InputError without a place (number() adds the file position, --set the option).
  double evaluate(const std::string& expression, const std::string& what) const {
    static const std::set<std::string> non_finite{".nan",  ".NaN",  ".NAN",  ".inf",  ".Inf",
                                                  ".INF",  "-.inf", "-.Inf", "-.INF", "+.inf",
                                                  "+.Inf", "+.INF", "nan",   "inf",   "-inf"};
    if (non_finite.count(expression))
      throw InputError("", what + " is not finite ('" + expression + "')", "give a finite number");
    // A NUL ("\0" in double quotes) would end the expression early at muparser's C string:
    // "1.0\0+5" would silently read as 1.
    if (const std::size_t nul = expression.find('\0'); nul != std::string::npos) {
      throw InputError("", what + " contains a NUL character (\\0) after '" + expression.substr(0, nul) + "'",
                       "remove the \\0");
    }
    if (decimal_comma(expression) != std::string::npos) {
      std::string with_points = expression;
      for (std::size_t at; (at = decimal_comma(with_points)) != std::string::npos;)
        with_points[at] = '.';
      throw InputError("", what + ": '" + expression + "' has a comma outside a function's arguments",
                       with_points +
                           "? The decimal separator is a point; a comma only separates a "
                           "function's arguments, as in min(a, b)");
    }
    double result = 0;
    char* end = nullptr;
    const double direct = std::strtod(expression.c_str(), &end);
    if (end != expression.c_str() && *end == '\0') {
      result = direct;
    } else {
      try {
        mu::Parser parser;
        define_named_parameters(parser, expression);
        parser.DefineConst("pi", M_PI);
        parser.SetExpr(expression);
        result = parser.Eval();
      } catch (const mu::Parser::exception_type& error) {
        const std::string unknown = error.GetCode() == mu::ecUNASSIGNABLE_TOKEN ? error.GetToken() : "";
        std::vector<std::string> names;
        for (const auto& entry : parameters_)
          names.push_back(entry.first);
        const std::string guess = unknown.empty() ? "" : suggestion(unknown, names);
        std::string message = error.GetMsg();
        while (!message.empty() && (message.back() == '.' || message.back() == ' '))
          message.pop_back();
        throw InputError(
            "", what + ": cannot evaluate '" + expression + "': " + message,
            !guess.empty()
                ? "did you mean the parameter '" + guess + "'?"
                : "use numbers, the parameters defined above, + - * / ^ and functions such as sqrt, sin");
      }
    }
    if (!std::isfinite(result))
      throw InputError("", what + " is not finite ('" + expression + "')", "give a finite number");
    return result;
  }

  double positive(const Located& value, const std::string& what, bool zero_allowed = false) const {
    const double v = number(value, what);
    if (zero_allowed ? v < 0 : v <= 0) {
      std::ostringstream shown;
      shown << v;
      const std::string written =
          value.node.Scalar() == shown.str() ? shown.str() : "'" + value.node.Scalar() + "' = " + shown.str();
      fail(value,
           what + " is " + written + " but must be " + (zero_allowed ? "zero or positive" : "positive"),
           "give a positive value in SI units");
    }
    return v;
  }

  // A whole number from `smallest` to `largest`: a count or an order. Checked before the
  // conversion to int (2.5 would be cut to 2 silently, and 1e300 does not fit an int).
  int whole_number(const Located& value, const std::string& what, int smallest, int largest) const {
    const double v = number(value, what);
    if (!(v >= smallest && v <= largest && v == std::floor(v))) {
      fail(value,
           what + " is '" + value.node.Scalar() + "' but must be a whole number from " +
               std::to_string(smallest) + " to " + std::to_string(largest),
           "give a whole number");
    }
    return static_cast<int>(v);
  }

  Eigen::Vector3d vector3(const Located& value, const std::string& what) const {
    if (!value.node.IsSequence() || value.node.size() != 3)
      fail(value, what + " must be a list of three numbers", "write it as [x, y, z] in metres");
    return {number({value.node[0], value.file}, what + " x"),
            number({value.node[1], value.file}, what + " y"),
            number({value.node[2], value.file}, what + " z")};
  }

  // A name that must be one of `known`.
  template <class Map>
  std::size_t reference(const Located& value, const Map& known, const std::string& kind) const {
    const std::string name = text(value, kind + " name");
    const auto it = known.find(name);
    if (it == known.end()) {
      std::vector<std::string> names;
      for (const auto& entry : known)
        names.push_back(entry.first);
      const std::string guess = suggestion(name, names);
      fail(value, kind + " '" + name + "' is not defined",
           guess.empty() ? (names.empty() ? "define it first" : "defined " + kind + "s: " + join(names))
                         : "did you mean '" + guess + "'?");
    }
    return it->second;
  }

 private:
  // Defines in `parser` the parameters whose names occur in `expression`, not all of them: a
  // definition costs microseconds, and defining every parameter for every number made n chained
  // parameters (p2: p1+1, ...) cost O(n^2) (10 000 took minutes). Every maximal run of letters,
  // digits and _ that is a parameter's name is defined, so the parser sees the same names as
  // before for this expression (a run inside a number such as 'e5' in 1e5 is no parameter, or if
  // it is, defining it changes nothing); unknown names stay undefined and give muparser's error.
  void define_named_parameters(mu::Parser& parser, const std::string& expression) const {
    auto is_name_character = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
    for (std::size_t begin = 0; begin < expression.size();) {
      if (!is_name_character(expression[begin])) {
        ++begin;
        continue;
      }
      std::size_t end = begin;
      while (end < expression.size() && is_name_character(expression[end]))
        ++end;
      const auto it = parameters_.find(expression.substr(begin, end - begin));
      if (it != parameters_.end())
        parser.DefineConst(it->first, it->second);
      begin = end;
    }
  }

  const std::map<std::string, double>& parameters_;
  std::string format_document_;
};

}  // namespace cmfm::detail
