add_executable(window_tube_modes window_tube_modes.cpp)
target_link_libraries(window_tube_modes PRIVATE cmfm::cmfm)
target_compile_options(window_tube_modes PRIVATE ${cmfm_warnings})
# Its output is compared with thesis Table 2.1 and with `cmfm modes examples/window_cmfm.yaml` by
# tests/test_examples.py (the cli_tests entry of tests/cli_tests.cmake).
