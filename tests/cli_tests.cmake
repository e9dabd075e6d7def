# Command-line tests of the cmfm program (tests/test_cli.py, corpus in tests/bad_models/) and of the
# examples (tests/test_examples.py, the C++ example window_tube_modes among them).
# Included from tests/CMakeLists.txt:   include(${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.cmake)
# (paths are relative to this file, CMAKE_CURRENT_LIST_DIR, so it works from anywhere)
# Needs Python 3 with pytest, numpy, scipy and PyYAML. The targets cmfm_app and window_tube_modes
# may be defined after this file is read (apps/ and examples/ come after tests/ in the top-level
# CMakeLists.txt): the generator expressions are resolved at generate time.
find_package(Python3 COMPONENTS Interpreter REQUIRED)

add_test(NAME cli_tests
  COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
          ${CMAKE_CURRENT_LIST_DIR}/test_cli.py ${CMAKE_CURRENT_LIST_DIR}/test_examples.py
          --cmfm $<TARGET_FILE:cmfm_app> --window-tube-modes $<TARGET_FILE:window_tube_modes>
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(cli_tests PROPERTIES TIMEOUT 900 LABELS cli ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

# The control-evaluation app: examples/control against independent computations, the rejection
# corpus tests/bad_evaluations/, and the plotting script (tests/test_control_cli.py,
# tests/test_plot_script.py).
add_test(NAME control_cli_tests
  COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
          ${CMAKE_CURRENT_LIST_DIR}/test_control_cli.py ${CMAKE_CURRENT_LIST_DIR}/test_plot_script.py
          --cmfm $<TARGET_FILE:cmfm_app> --cmfm-control $<TARGET_FILE:cmfm_control_app>
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(control_cli_tests PROPERTIES TIMEOUT 900 LABELS cli ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)

# Every other suite (tests/test_*.py: the hardening suites of hostile and careless input, output
# safety, bounded work and no silently wrong answer, and the suites of later features), one CTest
# entry per file so that they run in parallel.
file(GLOB cmfm_python_suites CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/test_*.py)
list(REMOVE_ITEM cmfm_python_suites ${CMAKE_CURRENT_LIST_DIR}/test_cli.py ${CMAKE_CURRENT_LIST_DIR}/test_examples.py
     ${CMAKE_CURRENT_LIST_DIR}/test_control_cli.py ${CMAKE_CURRENT_LIST_DIR}/test_plot_script.py)
foreach(suite IN LISTS cmfm_python_suites)
  get_filename_component(suite_name ${suite} NAME_WE)
  add_test(NAME ${suite_name}
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${suite}
            --cmfm $<TARGET_FILE:cmfm_app> --cmfm-control $<TARGET_FILE:cmfm_control_app>
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${suite_name} PROPERTIES TIMEOUT 900 LABELS cli ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
endforeach()
# The suites that hold cmfm to its work limits on the largest inputs it accepts (time and memory on
# the 2-core machine): label work_bounds. Under the sanitizers their limits do not apply and they
# only repeat, slowly, the code paths of the other suites, so scripts/test.sh leaves them out there.
set_tests_properties(test_hardening_control_large test_hardening_model_bounds PROPERTIES LABELS "cli;work_bounds")
