// Private: reading YAML input files with schema checks, "did you mean" suggestions, numbers as
// muparser expressions of named parameters, and errors at file:line:column (ModelFileError).
// Shared by the model-file loader and the control-evaluation loader.
#pragma once

#include <muParser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../suggestion.hpp"
#include "cmfm/model_file.hpp"

namespace cmfm::detail {

// One YAML node with the file it came from.
struct Located {
  YAML::Node node;
  std::string file;
};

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
    throw ModelFileError(where(value), problem, fix);
  }
  // Runs a library call and gives any InputError it throws the location of `value`.
  template <class Call>
  auto at(const Located& value, Call&& call) -> decltype(call()) {
    try {
      return call();
    } catch (const ModelFileError&) {
      throw;
    } catch (const InputError& error) {
      throw ModelFileError(
          where(value), (error.where().empty() ? "" : error.where() + ": ") + error.problem(), error.fix());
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
    return value.node.Scalar();
  }

  double number(const Located& value, const std::string& what) const {
    if (!value.node.IsDefined() || value.node.IsNull())
      fail(value, what + " is missing", "give a number");
    if (!value.node.IsScalar())
      fail(value, what + " must be a number or an expression",
           "give a number such as 0.01, or an expression such as 2*r");
    const std::string& expression = value.node.Scalar();
    static const std::set<std::string> non_finite{".nan",  ".NaN",  ".NAN",  ".inf",  ".Inf",
                                                  ".INF",  "-.inf", "-.Inf", "-.INF", "+.inf",
                                                  "+.Inf", "+.INF", "nan",   "inf",   "-inf"};
    if (non_finite.count(expression))
      fail(value, what + " is not finite ('" + expression + "')", "give a finite number");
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
        fail(value, what + ": cannot evaluate '" + expression + "': " + message,
             !guess.empty()
                 ? "did you mean the parameter '" + guess + "'?"
                 : "use numbers, the parameters defined above, + - * / ^ and functions such as sqrt, sin");
      }
    }
    if (!std::isfinite(result))
      fail(value, what + " is not finite ('" + expression + "')", "give a finite number");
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

  Vector3 vector3(const Located& value, const std::string& what) const {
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
