# libFuzzer target (clang only): the loader must reject any input with a cmfm::Error.
add_executable(fuzz_model_loader fuzz_model_loader.cpp)
target_link_libraries(fuzz_model_loader PRIVATE cmfm::cmfm)
target_compile_options(fuzz_model_loader PRIVATE ${cmfm_warnings} -fsanitize=fuzzer)
target_link_options(fuzz_model_loader PRIVATE -fsanitize=fuzzer)

# The control-evaluation loader, the same way.
add_executable(fuzz_evaluation_loader fuzz_evaluation_loader.cpp)
target_link_libraries(fuzz_evaluation_loader PRIVATE cmfm::control)
target_compile_options(fuzz_evaluation_loader PRIVATE ${cmfm_warnings} -fsanitize=fuzzer)
target_link_options(fuzz_evaluation_loader PRIVATE -fsanitize=fuzzer)

# The state-space file reader (cmfm/control/state_space_file.hpp) of `state_space:` plants: JSON,
# and .mat (the reader of cmfm/io/mat_file.hpp under it).
foreach(target fuzz_state_space_json fuzz_mat_reader)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE cmfm::control)
  target_compile_options(${target} PRIVATE ${cmfm_warnings} -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
