# tipcast_add_gtest(NAME SOURCES...): one GoogleTest executable, registered with ctest.
include(GoogleTest)
function(tipcast_add_gtest name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE tipcast_core GTest::gtest GTest::gtest_main GTest::gmock)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests
    BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")
  target_compile_definitions(${name} PRIVATE
    TIPCAST_BINARY="${PROJECT_BINARY_DIR}/bin/tipcast"
    TIPCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TIPCAST_BUILD_DIR="${PROJECT_BINARY_DIR}"
    TIPCAST_PLUGIN_DIR="${TIPCAST_PLUGIN_OUTPUT_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(core)
add_subdirectory(cli)
add_subdirectory(plugins)
