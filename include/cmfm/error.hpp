// cmfm/error.hpp: the exceptions the library throws.
//
// Every error says where (a file:line:column for input, or the node / element / DOF of a model),
// what is wrong, and what to do about it. The library never prints and never exits; applications
// catch cmfm::Error and map InputError to exit status 2, the numerical ones to 1 and IoError to 3.
// An error about a named part of a model also carries it as an Entity, so that an application can
// find where that part was defined without parsing where().
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace cmfm {

/// The named part of a model an error is about. Elements of every type (beam, tube, truss, rigid
/// body, bushing, rigid link) share one namespace, so they share one kind.
struct Entity {
  enum class Kind { none, node, element, section, material, fluid, actuator, sensor, input, output };
  Kind kind = Kind::none;
  std::string name;
};

/// Base of every cmfm exception. what() is "where: problem. fix".
class Error : public std::runtime_error {
 public:
  /// `entity` is the part of the model that where() names, when it names one (where() stays the
  /// text of the message, for example "support of node 'n1'" with entity {node, "n1"}).
  Error(std::string where, std::string problem, std::string fix, Entity entity = {});

  const std::string& where() const noexcept { return where_; }
  const std::string& problem() const noexcept { return problem_; }
  const std::string& fix() const noexcept { return fix_; }
  /// The part of the model the error is about; kind none when it is about none (a file, an
  /// option, the model as a whole).
  const Entity& entity() const noexcept { return entity_; }

 private:
  std::string where_, problem_, fix_;
  Entity entity_;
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
/// entity() is the node of the first of them (kind none when the list is empty).
class MechanismError : public Error {
 public:
  MechanismError(std::string where, std::string problem, std::string fix, std::vector<std::string> free_dofs);
  /// The DOFs that take part in the zero-energy motion, as "node.ux" ... "node.rz".
  const std::vector<std::string>& free_dofs() const noexcept { return free_dofs_; }

 private:
  std::vector<std::string> free_dofs_;
};

/// A file that could not be written or read for a reason other than its content: a full disk, a
/// missing permission, a failed rename, a failed write of a library (matio). Not bad input: the
/// same command may succeed elsewhere. Something in the way of an output (a directory, a device,
/// a FIFO where a file goes) is an InputError instead: the command must change.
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
