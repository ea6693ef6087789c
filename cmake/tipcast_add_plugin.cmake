# tipcast_add_plugin(NAME SOURCES a.cpp b.cpp [LIBRARIES ...])
#
# Builds a tipcast plugin: a shared library `libtipcast_NAME.so` exporting
# `tipcast_plugin_descriptor` (see tipcast/plugin.hpp). Inside the tipcast tree it lands
# in build/lib/tipcast/, where the binary finds it; out of tree it lands in the
# caller's build directory (point TIPCAST_PLUGIN_PATH or a pipeline's plugin_path at it).
function(tipcast_add_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "tipcast_add_plugin(${name}): SOURCES is required")
  endif()
  set(target tipcast_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  if(TARGET tipcast::core)
    target_link_libraries(${target} PRIVATE tipcast::core ${ARG_LIBRARIES})
  else()
    target_link_libraries(${target} PRIVATE tipcast_core ${ARG_LIBRARIES})
  endif()
  # Only the descriptor is exported; everything else stays private to the plugin.
  set_target_properties(${target} PROPERTIES
    PREFIX "lib"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(DEFINED TIPCAST_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${TIPCAST_PLUGIN_OUTPUT_DIR}
      BUILD_RPATH "$ORIGIN/.." INSTALL_RPATH "$ORIGIN/..")
    install(TARGETS ${target} LIBRARY DESTINATION ${TIPCAST_PLUGIN_INSTALL_DIR})
    if(TARGET tipcast_plugins)
      add_dependencies(tipcast_plugins ${target})
    endif()
  endif()
endfunction()
