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

Error::Error(std::string where, std::string problem, std::string fix, Entity entity)
    : std::runtime_error(compose(where, problem, fix)),
      where_(std::move(where)),
      problem_(std::move(problem)),
      fix_(std::move(fix)),
      entity_(std::move(entity)) {}

namespace {
// A DOF label is "node.direction"; node names may contain dots themselves ("loop.3").
Entity node_of_first(const std::vector<std::string>& dofs) {
  if (dofs.empty())
    return {};
  const std::string& label = dofs.front();
  return {Entity::Kind::node, label.substr(0, label.rfind('.'))};
}
}  // namespace

MechanismError::MechanismError(std::string where, std::string problem, std::string fix,
                               std::vector<std::string> free_dofs)
    : Error(std::move(where), std::move(problem), std::move(fix), node_of_first(free_dofs)),
      free_dofs_(std::move(free_dofs)) {}

std::string SourceLocation::str() const {
  return file + ":" + std::to_string(line) + ":" + std::to_string(column);
}

}  // namespace cmfm
