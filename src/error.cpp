#include "cmfm/error.hpp"

#include <utility>

namespace cmfm {

namespace {
std::string compose(const std::string& where, const std::string& problem, const std::string& fix) {
  std::string message = where.empty() ? problem : where + ": " + problem;
  if (!fix.empty())
    message += ". " + fix;
  return message;
}
}  // namespace

Error::Error(std::string where, std::string problem, std::string fix)
    : std::runtime_error(compose(where, problem, fix)),
      where_(std::move(where)),
      problem_(std::move(problem)),
      fix_(std::move(fix)) {}

MechanismError::MechanismError(std::string where, std::string problem, std::string fix,
                               std::vector<std::string> free_dofs)
    : Error(std::move(where), std::move(problem), std::move(fix)), free_dofs_(std::move(free_dofs)) {}

std::string SourceLocation::str() const {
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

}  // namespace cmfm
