# Plugin loader tests. The fixture libraries land in build/tests/plugin_fixtures/loader/<case>/,
# one directory per case so a test can point TIPCAST_PLUGIN_PATH at exactly one bad plugin;
# never in build/lib/tipcast/, where the binary would find them.
set(fixture_root ${TIPCAST_TEST_FIXTURE_DIR}/loader)
set(fixture_targets)

# tipcast_loader_fixture(CASE TARGET SOURCE [DEFINITIONS...]): a MODULE library
# lib<TARGET>.so in the case's directory.
function(tipcast_loader_fixture case target source)
  add_library(${target} MODULE ${source})
  target_link_libraries(${target} PRIVATE tipcast_core)
  target_compile_definitions(${target} PRIVATE ${ARGN})
  set_target_properties(${target} PROPERTIES PREFIX "lib"
    LIBRARY_OUTPUT_DIRECTORY ${fixture_root}/${case}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
    BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")
  set(fixture_targets ${fixture_targets} ${target} PARENT_SCOPE)
endfunction()

tipcast_loader_fixture(abi_major tipcast_abi_major fixture_plugin.cpp
  FIXTURE_NAME="abi_major" FIXTURE_KIND_1="fixture.abi_major"
  FIXTURE_ABI_MAJOR=TIPCAST_ABI_MAJOR+1 FIXTURE_ABI_MINOR=0)
tipcast_loader_fixture(abi_newer_minor tipcast_abi_newer_minor fixture_plugin.cpp
  FIXTURE_NAME="abi_newer_minor" FIXTURE_KIND_1="fixture.abi_newer_minor"
  FIXTURE_ABI_MAJOR=TIPCAST_ABI_MAJOR FIXTURE_ABI_MINOR=TIPCAST_ABI_MINOR+1)
# One minor older than the runtime, or the same when the runtime's minor is 0.
tipcast_loader_fixture(abi_older_minor tipcast_abi_older_minor fixture_plugin.cpp
  FIXTURE_NAME="abi_older_minor" FIXTURE_KIND_1="fixture.abi_older_minor"
  FIXTURE_ABI_MAJOR=TIPCAST_ABI_MAJOR "FIXTURE_ABI_MINOR=(TIPCAST_ABI_MINOR>0?TIPCAST_ABI_MINOR-1:0)")
tipcast_loader_fixture(not_plugin tipcast_not_plugin not_a_plugin.cpp)
tipcast_loader_fixture(unresolved tipcast_unresolved not_a_plugin.cpp FIXTURE_UNRESOLVED=1)
tipcast_loader_fixture(null_descriptor tipcast_null_descriptor fixture_plugin.cpp
  FIXTURE_NAME="null_descriptor" FIXTURE_KIND_1="fixture.null" FIXTURE_NULL_DESCRIPTOR=1)
tipcast_loader_fixture(twice tipcast_twice fixture_plugin.cpp
  FIXTURE_NAME="twice" FIXTURE_KIND_1="fixture.twice" FIXTURE_KIND_2="fixture.twice")
tipcast_loader_fixture(duplicate tipcast_dup_a fixture_plugin.cpp
  FIXTURE_NAME="dup_a" FIXTURE_KIND_1="fixture.same" FIXTURE_KIND_2="fixture.only_a")
tipcast_loader_fixture(duplicate tipcast_dup_b fixture_plugin.cpp
  FIXTURE_NAME="dup_b" FIXTURE_KIND_1="fixture.same" FIXTURE_KIND_2="fixture.only_b")
# Not a library at all, though named like a plugin.
file(WRITE ${fixture_root}/fake/libtipcast_fake.so "this is a text file, not a shared library\n")

tipcast_add_gtest(plugin_loader_test loader_test.cpp loader_cli_test.cpp)
target_compile_definitions(plugin_loader_test PRIVATE TIPCAST_LOADER_FIXTURES="${fixture_root}")
target_link_libraries(plugin_loader_test PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(plugin_loader_test ${fixture_targets})

# Building a plugin out of tree, and installing: each configures and compiles a small CMake
# project, so they get a longer timeout and the label `slow`.
add_executable(plugin_package_test package_test.cpp)
target_link_libraries(plugin_package_test PRIVATE tipcast_core tipcast_test_support GTest::gtest GTest::gtest_main GTest::gmock)
set_target_properties(plugin_package_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests
  BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")
target_compile_definitions(plugin_package_test PRIVATE
  TIPCAST_CMAKE_COMMAND="${CMAKE_COMMAND}"
  TIPCAST_OOT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree"
  TIPCAST_INSTALL_LIBDIR="${CMAKE_INSTALL_LIBDIR}"
  TIPCAST_INSTALL_BINDIR="${CMAKE_INSTALL_BINDIR}")
add_dependencies(plugin_package_test tipcast tipcast_plugins)
gtest_discover_tests(plugin_package_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS slow)
