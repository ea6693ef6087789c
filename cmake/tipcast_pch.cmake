# Precompiled headers (issue 9: CI time). Most sources of this tree spend much of their
# compile time in the same headers: nlohmann/json (through tipcast/param.hpp), the rest of
# tipcast/plugin.hpp, yaml-cpp and libstdc++, and in the tests GoogleTest and GoogleMock. They
# are compiled once per kind of target and reused by every target of that kind
# (target_precompile_headers(... REUSE_FROM ...)). A precompiled header is only valid with
# the compile flags it was made with, so there is one holder target per set of flags:
#
#   tipcast_pch_lib     libraries (-fPIC)
#   tipcast_pch_plugin  plugins and test-only plugins (-fPIC, hidden visibility)
#   tipcast_pch_exe     the binary, tools and benchmarks (-fPIE)
#   tipcast_pch_test    test executables (-fPIE, GoogleTest and GoogleMock added)
#
# Global flags (build type, sanitizers, fuzzing) apply to the holders as to everything
# else, so each build dir gets its own.
#
# Loading the header is not free: nlohmann/json alone costs about 1.5 s of CPU in every
# source that sees it (GCC instantiates its templates again in each one), so a source that
# does not include nlohmann/json, directly or through the tree's own headers, is compiled
# without the precompiled header (SKIP_PRECOMPILE_HEADERS); configure time finds out which
# by reading the #include lines. -DTIPCAST_PCH=OFF builds without them, which is
# also the check that every source includes what it uses.
#
# The top-level CMakeLists.txt calls tipcast_pch_apply() last: it gives every C++ target
# of the tree the holder of its kind (MODULE libraries: plugin; other libraries: lib;
# executables linking GoogleTest: test; other executables: exe), so new targets get one
# without asking. TIPCAST_NO_PCH on a target leaves it out.
option(TIPCAST_PCH "Build with precompiled headers (cmake/tipcast_pch.cmake)" ON)

set(TIPCAST_PCH_HEADERS <algorithm> <cmath> <nlohmann/json.hpp> <yaml-cpp/yaml.h>
  ${PROJECT_SOURCE_DIR}/core/include/tipcast/sdk/plugin.hpp)
set(TIPCAST_PCH_TEST_HEADERS <gtest/gtest.h> <gmock/gmock.h>)

function(_tipcast_pch_holder kind)
  set(target tipcast_pch_${kind})
  set(source ${PROJECT_BINARY_DIR}/pch/${target}.cpp)
  if(NOT EXISTS ${source})
    file(WRITE ${source} "// Holder of the precompiled header ${target} (cmake/tipcast_pch.cmake).\n")
  endif()
  add_library(${target} OBJECT ${source})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
  # Include directories only: imported targets, nothing to build first.
  target_link_libraries(${target} PRIVATE opencv_core yaml-cpp nlohmann_json::nlohmann_json)
  target_precompile_headers(${target} PRIVATE ${TIPCAST_PCH_HEADERS} ${ARGN})
  if(kind STREQUAL "plugin")
    set_target_properties(${target} PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  elseif(kind STREQUAL "exe" OR kind STREQUAL "test")
    # Executables are compiled with -fPIE, which a header made with -fPIC does not match.
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE OFF)
    target_compile_options(${target} PRIVATE ${CMAKE_CXX_COMPILE_OPTIONS_PIE})
  endif()
endfunction()

# _tipcast_pch_sees_json(FILE OUT): whether FILE includes nlohmann/json.hpp, directly or
# through headers of this tree (looked up beside the file, then in every folder of
# TIPCAST_PCH_HEADER_DIRS). Answers are kept in global properties.
function(_tipcast_pch_sees_json file out)
  get_property(known GLOBAL PROPERTY "tipcast_pch_json:${file}" SET)
  if(known)
    get_property(answer GLOBAL PROPERTY "tipcast_pch_json:${file}")
    set(${out} ${answer} PARENT_SCOPE)
    return()
  endif()
  set_property(GLOBAL PROPERTY "tipcast_pch_json:${file}" OFF)  # include cycles end here
  set(answer OFF)
  if(EXISTS ${file})
    file(STRINGS ${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
    get_filename_component(here ${file} DIRECTORY)
    foreach(line IN LISTS lines)
      if(NOT line MATCHES "include[ \t]*([<\"])([^>\"]+)[>\"]")
        continue()
      endif()
      set(name ${CMAKE_MATCH_2})
      if(name STREQUAL "nlohmann/json.hpp")
        set(answer ON)
        break()
      endif()
      set(dirs ${TIPCAST_PCH_HEADER_DIRS})
      if(CMAKE_MATCH_1 STREQUAL "\"")
        list(PREPEND dirs ${here})
      endif()
      foreach(d IN LISTS dirs)
        if(EXISTS ${d}/${name} AND NOT IS_DIRECTORY ${d}/${name})
          get_filename_component(header ${d}/${name} ABSOLUTE)
          _tipcast_pch_sees_json(${header} sub)
          if(sub)
            set(answer ON)
          endif()
          break()
        endif()
      endforeach()
      if(answer)
        break()
      endif()
    endforeach()
  endif()
  set_property(GLOBAL PROPERTY "tipcast_pch_json:${file}" ${answer})
  set(${out} ${answer} PARENT_SCOPE)
endfunction()

function(tipcast_pch_apply dir)
  if(NOT TIPCAST_PCH)
    return()
  endif()
  if(NOT TARGET tipcast_pch_lib)
    _tipcast_pch_holder(lib)
    _tipcast_pch_holder(plugin)
    _tipcast_pch_holder(exe)
    if(TARGET GTest::gtest)
      _tipcast_pch_holder(test ${TIPCAST_PCH_TEST_HEADERS})
      target_link_libraries(tipcast_pch_test PRIVATE GTest::gtest GTest::gmock)
    endif()
    # Every folder of this tree holding headers, for _tipcast_pch_sees_json.
    file(GLOB_RECURSE headers LIST_DIRECTORIES false
      ${PROJECT_SOURCE_DIR}/core/*.hpp ${PROJECT_SOURCE_DIR}/server/*.hpp
      ${PROJECT_SOURCE_DIR}/plugins/*.hpp ${PROJECT_SOURCE_DIR}/tests/*.hpp)
    set(header_dirs "")
    foreach(h IN LISTS headers)
      if(h MATCHES "/node_modules/")
        continue()
      endif()
      get_filename_component(d ${h} DIRECTORY)
      list(APPEND header_dirs ${d})
      # Where a header is named by a tipcast/... path, its include/ folder.
      if(d MATCHES "^(.*/include)/tipcast(/|$)")
        list(APPEND header_dirs ${CMAKE_MATCH_1})
      endif()
    endforeach()
    list(REMOVE_DUPLICATES header_dirs)
    set(TIPCAST_PCH_HEADER_DIRS ${header_dirs} CACHE INTERNAL "folders of this tree holding headers")
  endif()
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS targets)
    get_target_property(type ${t} TYPE)
    get_target_property(skip ${t} TIPCAST_NO_PCH)
    if(skip OR t MATCHES "^tipcast_pch_")
      continue()
    endif()
    set(kind "")
    get_target_property(vis ${t} CXX_VISIBILITY_PRESET)
    if(type STREQUAL "MODULE_LIBRARY")
      get_target_property(inl ${t} VISIBILITY_INLINES_HIDDEN)
      if(vis STREQUAL "hidden" AND inl)
        set(kind plugin)
      endif()
    elseif(type MATCHES "^(STATIC|SHARED|OBJECT)_LIBRARY$" AND NOT vis)
      set(kind lib)
    elseif(type STREQUAL "EXECUTABLE")
      get_target_property(libs ${t} LINK_LIBRARIES)
      if("GTest::gtest" IN_LIST libs)
        set(kind test)
      else()
        set(kind exe)
      endif()
    endif()
    if(NOT kind OR NOT TARGET tipcast_pch_${kind})
      continue()
    endif()
    get_target_property(sources ${t} SOURCES)
    get_target_property(source_dir ${t} SOURCE_DIR)
    set(with "")
    set(without "")
    foreach(s IN LISTS sources)
      if(NOT s MATCHES "\\.(cpp|cc|cxx)$")
        continue()
      endif()
      get_filename_component(path ${s} ABSOLUTE BASE_DIR ${source_dir})
      _tipcast_pch_sees_json(${path} json)
      if(json)
        list(APPEND with ${path})
      else()
        list(APPEND without ${path})
      endif()
    endforeach()
    if(with)
      target_precompile_headers(${t} REUSE_FROM tipcast_pch_${kind})
      if(without)
        set_source_files_properties(${without} TARGET_DIRECTORY ${t} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
      endif()
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(d IN LISTS subdirs)
    tipcast_pch_apply(${d})
  endforeach()
endfunction()
