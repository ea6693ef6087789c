# tipcast_add_gtest(NAME SOURCES...): one GoogleTest executable, registered with ctest.
include(GoogleTest)

# Shared helpers: run the tipcast binary, temporary directories, file access.
add_library(tipcast_test_support STATIC support/test_support.cpp)
target_include_directories(tipcast_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(tipcast_test_support PRIVATE
  TIPCAST_BINARY="${PROJECT_BINARY_DIR}/bin/tipcast"
  TIPCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  TIPCAST_BUILD_DIR="${PROJECT_BINARY_DIR}"
  TIPCAST_PLUGIN_DIR="${TIPCAST_PLUGIN_OUTPUT_DIR}")

function(tipcast_add_gtest name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE tipcast_core tipcast_test_support GTest::gtest GTest::gtest_main GTest::gmock)
  # Tests see the host's internals (core/src: the ConfigureContext of a harness, ...).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests
    BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")
  target_compile_definitions(${name} PRIVATE
    TIPCAST_BINARY="${PROJECT_BINARY_DIR}/bin/tipcast"
    TIPCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TIPCAST_BUILD_DIR="${PROJECT_BINARY_DIR}"
    TIPCAST_PLUGIN_DIR="${TIPCAST_PLUGIN_OUTPUT_DIR}")
  # Integration tests drive the binary and the plugins: build them first.
  add_dependencies(${name} tipcast)
  if(TARGET tipcast_plugins)
    add_dependencies(${name} tipcast_plugins)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(core)
add_subdirectory(cli)
add_subdirectory(plugins)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()
