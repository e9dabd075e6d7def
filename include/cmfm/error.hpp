// cmfm/error.hpp: the exceptions the library throws.
//
// Every error says where (a file:line:column for input, or the node / element / DOF of a model),
// what is wrong, and what to do about it. The library never prints and never exits; applications
// catch cmfm::Error and map InputError to exit status 2, the numerical ones to 1 and IoError to 3.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace cmfm {

/// Base of every cmfm exception. what() is "where: problem. fix".
class Error : public std::runtime_error {
 public:
  Error(std::string where, std::string problem, std::string fix);

  const std::string& where() const noexcept { return where_; }
  const std::string& problem() const noexcept { return problem_; }
  const std::string& fix() const noexcept { return fix_; }

 private:
  std::string where_, problem_, fix_;
};

/// A model or argument that is not valid (bad value, unknown name, duplicate, ...).
class InputError : public Error {
 public:
  using Error::Error;
};

/// A place in an input file (a model, an evaluation, a state-space file); line and column are
/// 1-based.
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  std::string str() const;  ///< "file:line:column"
};

/// Bad input at a place in an input file: where() is "file:line:column". Both loaders (model
/// files, evaluation files) and the state-space readers throw it.
class InputFileError : public InputError {
 public:
  InputFileError(const SourceLocation& location, const std::string& problem, const std::string& fix)
      : InputError(location.str(), problem, fix), location_(location) {}
  const SourceLocation& location() const noexcept { return location_; }

 private:
  SourceLocation location_;
};

/// The free stiffness is singular: the listed DOFs ("node.direction") can move without strain.
class MechanismError : public Error {
 public:
  MechanismError(std::string where, std::string problem, std::string fix, std::vector<std::string> free_dofs);
  /// The DOFs that take part in the zero-energy motion, as "node.ux" ... "node.rz".
  const std::vector<std::string>& free_dofs() const noexcept { return free_dofs_; }

 private:
  std::vector<std::string> free_dofs_;
};

/// A file that could not be written or read for a reason other than its content: a full disk, a
/// missing permission, a failed rename. Not bad input: the same command may succeed elsewhere.
class IoError : public Error {
 public:
  using Error::Error;
};

/// An iterative solver stopped without meeting its tolerance, or a factorisation failed.
class NumericalError : public Error {
 public:
  using Error::Error;
};

}  // namespace cmfm
