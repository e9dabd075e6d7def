find_package(CLI11 2.1 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Python3 COMPONENTS Interpreter QUIET)
add_executable(cmfm_app cmfm.cpp cli_support.cpp coriolis_commands.cpp state_space_commands.cpp
  shape_commands.cpp stability_output.cpp python_script.cpp)
set_target_properties(cmfm_app PROPERTIES OUTPUT_NAME cmfm)
target_link_libraries(cmfm_app PRIVATE cmfm::cmfm CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(cmfm_app PRIVATE ${cmfm_warnings})
# cmfm shapes --png: scripts/plot_shapes.py, found and run as cmfm-control's plotting script (below).
target_compile_definitions(cmfm_app PRIVATE
  CMFM_SOURCE_SHAPES_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_shapes.py"
  CMFM_INSTALLED_SHAPES_SCRIPT="${CMAKE_INSTALL_FULL_DATADIR}/cmfm/plot_shapes.py"
  CMFM_PYTHON_EXECUTABLE="${Python3_EXECUTABLE}")
install(TARGETS cmfm_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_shapes.py DESTINATION ${CMAKE_INSTALL_DATADIR}/cmfm)

# cmfm-control: the control-evaluation app (docs/control-format.md); plots through the bundled
# matplotlib script, found next to the sources or where it is installed, run by the Python found at
# configure time (the project's .venv/ when it is there; CMFM_PYTHON overrides it at run time).
add_executable(cmfm_control_app cmfm_control.cpp python_script.cpp)
set_target_properties(cmfm_control_app PROPERTIES OUTPUT_NAME cmfm-control)
# The control library only: cmfm-control links no finite-element code (no CHOLMOD, KLU, Spectra).
target_link_libraries(cmfm_control_app PRIVATE cmfm::control CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(cmfm_control_app PRIVATE ${cmfm_warnings})
target_compile_definitions(cmfm_control_app PRIVATE
  CMFM_SOURCE_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_curves.py"
  CMFM_INSTALLED_PLOT_SCRIPT="${CMAKE_INSTALL_FULL_DATADIR}/cmfm/plot_curves.py"
  CMFM_PYTHON_EXECUTABLE="${Python3_EXECUTABLE}")
install(TARGETS cmfm_control_app RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_curves.py DESTINATION ${CMAKE_INSTALL_DATADIR}/cmfm)
