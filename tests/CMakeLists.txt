find_package(GTest REQUIRED)
# Every test_*.cpp in this folder is part of the suite.
file(GLOB cmfm_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(cmfm_tests ${cmfm_test_sources})
target_link_libraries(cmfm_tests PRIVATE cmfm::cmfm GTest::gtest_main)
target_compile_options(cmfm_tests PRIVATE ${cmfm_warnings})
# The tests that compare with SciPy run the Python of the tests (the project's .venv/).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
target_compile_definitions(cmfm_tests PRIVATE CMFM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                              CMFM_PYTHON="${Python3_EXECUTABLE}")
include(GoogleTest)
gtest_discover_tests(cmfm_tests DISCOVERY_TIMEOUT 60)

# find_package(cmfm) from a separate project against the installed package. Skipped in the
# sanitizer build, whose library needs the sanitizer runtime in every consumer.
if(NOT CMFM_SANITIZE)
  add_test(NAME find_package_consumer
    COMMAND ${CMAKE_COMMAND} -DCMFM_BUILD_DIR=${CMAKE_BINARY_DIR}
            -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_check
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
endif()

# The cmfm program: bad-model corpus, warnings, JSON output, export (pytest).
include(${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.cmake)

# The control library alone (no finite-element code): tests/control/test_*.cpp.
file(GLOB cmfm_control_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/control/test_*.cpp)
add_executable(cmfm_control_tests ${cmfm_control_test_sources})
# nlohmann_json: the state-space file test reads the JSON it wrote.
target_link_libraries(cmfm_control_tests PRIVATE cmfm::control GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_options(cmfm_control_tests PRIVATE ${cmfm_warnings})
gtest_discover_tests(cmfm_control_tests DISCOVERY_TIMEOUT 60)
