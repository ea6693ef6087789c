# The fuzz targets of tests/fuzz (docs/reliability.md), one per input boundary.
#
# With TIPCAST_FUZZ (clang; see the top-level CMakeLists.txt and `make fuzz-build`) each
# becomes a libFuzzer binary BUILD/fuzz/fuzz_<target>; target tipcast_fuzzers builds them
# all. In the normal build they are compiled into tipcast_fuzz_regression_test instead,
# which runs the seed corpus and the kept crash inputs through the same functions.
set(tipcast_fuzz_targets pipeline recording frame foxglove serial http)
set(tipcast_fuzz_libs_pipeline tipcast_core)
set(tipcast_fuzz_libs_recording tipcast_core opencv_imgcodecs)
set(tipcast_fuzz_libs_frame tipcast_core tipcast_vision_library)
set(tipcast_fuzz_libs_serial tipcast_devices_protocol)
set(tipcast_fuzz_libs_foxglove tipcast_server_protocol)
set(tipcast_fuzz_libs_http tipcast_server_protocol Boost::headers)

set(tipcast_fuzz_defs TIPCAST_FUZZ_BASIC_PLUGIN="$<TARGET_FILE:tipcast_basic>")

if(TIPCAST_FUZZ)
  add_custom_target(tipcast_fuzzers)
  foreach(t IN LISTS tipcast_fuzz_targets)
    add_executable(fuzz_${t} fuzz_main.cpp ${t}.cpp)
    target_compile_definitions(fuzz_${t} PRIVATE TIPCAST_FUZZ_ENTRY=${t} ${tipcast_fuzz_defs})
    target_link_libraries(fuzz_${t} PRIVATE ${tipcast_fuzz_libs_${t}})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    set_target_properties(fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz
      BUILD_RPATH "${PROJECT_BINARY_DIR}/lib")
    add_dependencies(tipcast_fuzzers fuzz_${t})
  endforeach()
  add_dependencies(fuzz_pipeline tipcast_basic)
elseif(TIPCAST_BUILD_TESTS)
  set(table "")
  set(sources "")
  set(libs "")
  foreach(t IN LISTS tipcast_fuzz_targets)
    string(APPEND table "{\"${t}\", &tipcast_fuzz::${t}},\n")
    list(APPEND sources ${t}.cpp)
    list(APPEND libs ${tipcast_fuzz_libs_${t}})
  endforeach()
  file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fuzz_target_table.inc CONTENT "${table}")
  tipcast_add_gtest(tipcast_fuzz_regression_test regression_test.cpp ${sources})
  target_include_directories(tipcast_fuzz_regression_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
  target_compile_definitions(tipcast_fuzz_regression_test PRIVATE ${tipcast_fuzz_defs}
    TIPCAST_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  list(REMOVE_DUPLICATES libs)
  target_link_libraries(tipcast_fuzz_regression_test PRIVATE ${libs})
endif()
