// Running the bundled Python plotting scripts (scripts/plot_curves.py for cmfm-control --plot,
// scripts/plot_shapes.py for cmfm shapes --png): found next to the sources or where they are
// installed, run by the project's Python, started with an argument vector (no shell).
#pragma once

#include <string>

namespace cli {

/// The script: $`override_variable` if set, else `source_path` (a build tree) if it exists, else
/// `installed_path`. Throws InputError naming `option` when none exists.
std::string find_script(const char* override_variable, const std::string& source_path,
                        const std::string& installed_path, const std::string& option);

/// The Python that runs the scripts: $CMFM_PYTHON, else `configured` (the project's .venv/, found at
/// configure time) while it is an executable file, else python3 from PATH.
std::string python_interpreter(const std::string& configured);

/// Runs `python script argument` and waits for it. A file name holding $(...), quotes, spaces or a
/// leading '-' is passed as it is (give absolute paths). The script's standard output goes to
/// standard error, which keeps standard output for the report (--json). Throws NumericalError
/// naming `where` when the script cannot be started or fails.
void run_python_script(const std::string& python, const std::string& script, const std::string& argument,
                       const std::string& where);

}  // namespace cli
