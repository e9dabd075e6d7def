#include "python_script.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <vector>

#include "cmfm/error.hpp"

extern char** environ;

namespace cli {

std::string find_script(const char* override_variable, const std::string& source_path,
                        const std::string& installed_path, const std::string& option) {
  if (const char* given = std::getenv(override_variable))
    return given;
  for (const std::string& candidate : {source_path, installed_path}) {
    if (std::filesystem::exists(candidate))
      return candidate;
  }
  const std::string name = std::filesystem::path(source_path).filename().string();
  throw cmfm::InputError(
      option, "the plotting script " + name + " is not found",
      std::string("set ") + override_variable + " to its path (scripts/" + name + " in the sources)");
}

std::string python_interpreter(const std::string& configured) {
  if (const char* given = std::getenv("CMFM_PYTHON"); given && *given)
    return given;
  if (::access(configured.c_str(), X_OK) == 0)
    return configured;
  return "python3";
}

void run_python_script(const std::string& python, const std::string& script, const std::string& argument,
                       const std::string& where) {
  std::vector<std::string> arguments{python, std::filesystem::absolute(script).string(), argument};
  std::vector<char*> argv;
  for (std::string& each : arguments)
    argv.push_back(each.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);
  std::fflush(nullptr);
  pid_t child = 0;
  const int error = posix_spawnp(&child, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) {
    throw cmfm::NumericalError(
        where, "the plotting script could not be started: " + python + ": " + std::strerror(error),
        "set CMFM_PYTHON to a Python that has matplotlib");
  }
  const std::string fix =
      "see its message above; it needs " + python + " with matplotlib (set CMFM_PYTHON to the Python to use)";
  int status = 0;
  while (::waitpid(child, &status, 0) < 0) {
    if (errno != EINTR)
      throw cmfm::NumericalError(where, std::string("the plotting script was lost: ") + std::strerror(errno),
                                 fix);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw cmfm::NumericalError(where,
                               "the plotting script failed (" +
                                   (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status))
                                                      : "signal " + std::to_string(WTERMSIG(status))) +
                                   ")",
                               fix);
  }
}

}  // namespace cli
