cmake_minimum_required(VERSION 3.20)
project(cmfm VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Finite-element models of fluid-conveying tubes and Coriolis mass-flow meters")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CMFM_BUILD_TESTS "Build the test suite" ON)
option(CMFM_BUILD_BENCH "Build the benchmark programs" ON)
option(CMFM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CMFM_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Spectra 1.0 REQUIRED)
find_package(SuiteSparse REQUIRED)   # cmake/FindSuiteSparse.cmake: CHOLMOD and KLU (not UMFPACK)
find_package(yaml-cpp 0.6 REQUIRED)
find_package(muparser 2.2 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)   # the state-space JSON files (control library)
find_package(PkgConfig REQUIRED)
# The Python of the tests, the benchmarks and `cmfm-control --plot`: the project's virtual
# environment .venv/ (scripts/setup.sh) when it is there, so that nobody has to activate it.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/.venv/bin/python")
  set(Python3_EXECUTABLE "${CMAKE_CURRENT_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH "Python for tests and plots")
endif()
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)   # MATLAB .mat files (Debian libmatio-dev)
find_package(ZLIB REQUIRED)   # the .mat reader inflates v7's compressed variables itself

# Warnings are errors in development and CI (the default); a packager building with another
# compiler, whose new warnings are not ours to fix in their build, turns it off.
option(CMFM_WERROR "Treat compiler warnings as errors" ON)
set(cmfm_warnings -Wall -Wextra -Wpedantic)
if(CMFM_WERROR)
  list(APPEND cmfm_warnings -Werror)
endif()
if(CMFM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(CMFM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CMFM_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The control library (cmfm::control): LTI systems, control blocks, isolation strategies, metrics and
# vibration spectra, and the files of the control side: the state-space file both programs share,
# the evaluation files, the .mat reader and writer and the atomic file output they use. It has no
# finite-element code, so that cmfm-control and tools which only evaluate controllers on exported
# state-space models link it alone (no CHOLMOD, KLU or Spectra); cmfm links it publicly.
add_library(cmfm_control
  src/error.cpp
  src/input_file.cpp
  src/io/atomic_file.cpp
  src/io/mat_file.cpp
  src/io/mat_reader.cpp
  src/control/state_space_file.cpp
  src/io/evaluation_file.cpp
  src/control/lti.cpp
  src/control/frequency_response.cpp
  src/control/blocks.cpp
  src/control/fxlms.cpp
  src/control/vibration_spectra.cpp
  src/control/lumped.cpp
  src/control/loops.cpp
  src/control/metrics.cpp
  src/control/evaluation.cpp
)
# The FxLMS per-sample kernel, compiled portably (no fused multiply-adds: the same rounding on every
# platform) and, on x86-64, once more for AVX2 + FMA; FxlmsController picks one at run time
# (src/control/fxlms_kernel.hpp). -Wno-psabi: the four-double lane type is passed by value only
# between inlined functions with internal linkage, never across an ABI boundary.
add_library(cmfm_fxlms_portable OBJECT src/control/fxlms_kernel.cpp)
target_compile_definitions(cmfm_fxlms_portable PRIVATE CMFM_FXLMS_KERNEL_ISA=fxlms_portable)
target_compile_options(cmfm_fxlms_portable PRIVATE ${cmfm_warnings} -Wno-psabi -ffp-contract=off)
set_target_properties(cmfm_fxlms_portable PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_sources(cmfm_control PRIVATE $<TARGET_OBJECTS:cmfm_fxlms_portable>)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  add_library(cmfm_fxlms_avx2_fma OBJECT src/control/fxlms_kernel.cpp)
  target_compile_definitions(cmfm_fxlms_avx2_fma PRIVATE CMFM_FXLMS_KERNEL_ISA=fxlms_avx2_fma CMFM_FXLMS_AVX2_KERNEL)
  target_compile_options(cmfm_fxlms_avx2_fma PRIVATE ${cmfm_warnings} -mavx2 -mfma -ffp-contract=fast)
  set_target_properties(cmfm_fxlms_avx2_fma PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_sources(cmfm_control PRIVATE $<TARGET_OBJECTS:cmfm_fxlms_avx2_fma>)
  target_compile_definitions(cmfm_control PRIVATE CMFM_FXLMS_AVX2_KERNEL)
endif()
add_library(cmfm::control ALIAS cmfm_control)
target_include_directories(cmfm_control PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(cmfm_control PRIVATE ${cmfm_warnings})
target_link_libraries(cmfm_control PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp muparser::muparser nlohmann_json::nlohmann_json PkgConfig::MATIO ZLIB::ZLIB)
set_target_properties(cmfm_control PROPERTIES EXPORT_NAME control VERSION ${PROJECT_VERSION} SOVERSION 0
  POSITION_INDEPENDENT_CODE ON)

add_library(cmfm
  src/model/model.cpp
  src/model/material.cpp
  src/model/section.cpp
  src/model/tube_path.cpp
  src/model/tube_builder.cpp
  src/model/element_lines.cpp
  src/elements/beam.cpp
  src/elements/truss.cpp
  src/elements/tube.cpp
  src/elements/lumped.cpp
  src/elements/bushing.cpp
  src/assembly/dof_map.cpp
  src/assembly/assemble.cpp
  src/assembly/mechanism.cpp
  src/assembly/steady_load.cpp
  src/assembly/transducer_matrices.cpp
  src/modal/undamped_modes.cpp
  src/modal/reduced_model.cpp
  src/modal/coriolis_modes.cpp
  src/modal/phase_difference.cpp
  src/modal/flow_sweep.cpp
  src/modal/stability.cpp
  src/modal/state_space.cpp
  src/modal/percussion.cpp
  src/modal/mode_shape.cpp
  src/modal/mode_identification.cpp
  src/io/matrix_market.cpp
  src/io/model_file.cpp
  src/io/vtu_file.cpp
)
add_library(cmfm::cmfm ALIAS cmfm)
target_include_directories(cmfm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(cmfm PRIVATE ${cmfm_warnings})
target_link_libraries(cmfm PUBLIC cmfm_control Eigen3::Eigen
  PRIVATE Spectra::Spectra SuiteSparse::SuiteSparse yaml-cpp muparser::muparser nlohmann_json::nlohmann_json)
set_target_properties(cmfm PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0 POSITION_INDEPENDENT_CODE ON)

# Install and package config so that consumers can write find_package(cmfm) and link cmfm::cmfm.
include(CMakePackageConfigHelpers)
install(TARGETS cmfm cmfm_control EXPORT cmfmTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/cmfm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT cmfmTargets NAMESPACE cmfm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cmfm)
install(FILES cmake/FindSuiteSparse.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cmfm)
configure_package_config_file(cmake/cmfmConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/cmfmConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cmfm)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cmfmConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cmfmConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/cmfmConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cmfm)

if(CMFM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CMFM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
add_subdirectory(apps)
add_subdirectory(examples)
if(CMFM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
