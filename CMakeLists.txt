cmake_minimum_required(VERSION 3.25)
project(tipcast VERSION 0.1.0 DESCRIPTION "Tip-vibration prediction runtime for mobile flexible manipulators"
        LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TIPCAST_BUILD_TESTS "Build the test suite" ON)
option(TIPCAST_BUILD_BENCHMARKS "Build the benchmarks" ON)
set(TIPCAST_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread")

include(GNUInstallDirs)
# Build-tree layout (docs/cli.md#set-up-make-run-and-make-test): build/bin/tipcast, build/lib/tipcast/*.so.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(TIPCAST_PLUGIN_OUTPUT_DIR ${PROJECT_BINARY_DIR}/lib/tipcast)
set(TIPCAST_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/tipcast)

add_compile_options(-Wall -Wextra)
if(TIPCAST_SANITIZE)
  add_compile_options(-fsanitize=${TIPCAST_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${TIPCAST_SANITIZE})
endif()

# libFuzzer targets (tests/fuzz, `make fuzz`): clang only, everything built with coverage
# instrumentation and AddressSanitizer + UndefinedBehaviorSanitizer; tests and benchmarks off.
option(TIPCAST_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(TIPCAST_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "TIPCAST_FUZZ=ON needs clang++ (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
include(cmake/tipcast_opencv.cmake)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(PNG REQUIRED)  # recorded frames (core/src/png_frames.cpp)

include(cmake/tipcast_add_plugin.cmake)
include(cmake/tipcast_pch.cmake)

add_subdirectory(core)
add_subdirectory(server)
add_custom_target(tipcast_plugins)  # every in-tree plugin; tests depend on it
add_subdirectory(plugins)
# The tipcast program links core, server and plugin libraries; it comes after all of them.
add_subdirectory(cli)

if(TIPCAST_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
  # core_dependency_rules: core links and includes nothing of plugins/ and server/.
  add_subdirectory(tests/rules)
endif()
# The fuzz targets' entry functions: fuzzers with TIPCAST_FUZZ, a regression test otherwise.
if((TIPCAST_FUZZ OR TIPCAST_BUILD_TESTS) AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/CMakeLists.txt)
  add_subdirectory(tests/fuzz)
endif()
if(TIPCAST_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()
# Every target above reuses the precompiled header of its kind (cmake/tipcast_pch.cmake).
tipcast_pch_apply(${CMAKE_CURRENT_SOURCE_DIR})

# --- CMake package: find_package(tipcast) from an install or from this build tree ---
include(CMakePackageConfigHelpers)
set(TIPCAST_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/tipcast)
configure_package_config_file(cmake/tipcastConfig.cmake.in ${PROJECT_BINARY_DIR}/tipcastConfig.cmake
  INSTALL_DESTINATION ${TIPCAST_CMAKE_INSTALL_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tipcastConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(EXPORT tipcastTargets NAMESPACE tipcast:: DESTINATION ${TIPCAST_CMAKE_INSTALL_DIR})
install(FILES ${PROJECT_BINARY_DIR}/tipcastConfig.cmake ${PROJECT_BINARY_DIR}/tipcastConfigVersion.cmake
  cmake/tipcast_add_plugin.cmake cmake/tipcast_opencv.cmake DESTINATION ${TIPCAST_CMAKE_INSTALL_DIR})
export(EXPORT tipcastTargets NAMESPACE tipcast:: FILE ${PROJECT_BINARY_DIR}/tipcastTargets.cmake)
configure_file(cmake/tipcast_add_plugin.cmake ${PROJECT_BINARY_DIR}/tipcast_add_plugin.cmake COPYONLY)
configure_file(cmake/tipcast_opencv.cmake ${PROJECT_BINARY_DIR}/tipcast_opencv.cmake COPYONLY)
install(DIRECTORY pipelines/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tipcast/pipelines)
