# core_dependency_rules (issue 18, "core is the ground"): core depends on nothing of the tree.
# At generation, every target defined under core/ writes what it links and its include
# directories into a file, beside the list of the targets defined under plugins/ and
# server/; core_dependency_rules.cmake (run by ctest with cmake -P) then reads that file
# and core's sources.
function(_tipcast_rules_targets dir out)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(d IN LISTS subdirs)
    _tipcast_rules_targets(${d} more)
    list(APPEND targets ${more})
  endforeach()
  set(${out} ${targets} PARENT_SCOPE)
endfunction()

_tipcast_rules_targets(${PROJECT_SOURCE_DIR}/core core_targets)
_tipcast_rules_targets(${PROJECT_SOURCE_DIR}/plugins plugin_targets)
_tipcast_rules_targets(${PROJECT_SOURCE_DIR}/server server_targets)

set(content "set(TIPCAST_FORBIDDEN_TARGETS \"${plugin_targets};${server_targets}\")\n")
string(APPEND content "set(TIPCAST_CORE_TARGETS \"${core_targets}\")\n")
foreach(t IN LISTS core_targets)
  get_target_property(type ${t} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY" OR type STREQUAL "UTILITY")
    string(APPEND content "set(TIPCAST_LINKS_${t} \"$<TARGET_PROPERTY:${t},INTERFACE_LINK_LIBRARIES>\")\n")
    string(APPEND content "set(TIPCAST_INCLUDES_${t} \"$<TARGET_PROPERTY:${t},INTERFACE_INCLUDE_DIRECTORIES>\")\n")
  else()
    string(APPEND content "set(TIPCAST_LINKS_${t} \"$<TARGET_PROPERTY:${t},LINK_LIBRARIES>;$<TARGET_PROPERTY:${t},INTERFACE_LINK_LIBRARIES>\")\n")
    string(APPEND content "set(TIPCAST_INCLUDES_${t} \"$<TARGET_PROPERTY:${t},INCLUDE_DIRECTORIES>;$<TARGET_PROPERTY:${t},INTERFACE_INCLUDE_DIRECTORIES>\")\n")
  endif()
endforeach()
set(facts ${CMAKE_CURRENT_BINARY_DIR}/core_targets.cmake)
file(GENERATE OUTPUT ${facts} CONTENT "${content}")

add_test(NAME core_dependency_rules
  COMMAND ${CMAKE_COMMAND} -DTIPCAST_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DTIPCAST_TARGET_FACTS=${facts}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/core_dependency_rules.cmake)
set_tests_properties(core_dependency_rules PROPERTIES LABELS "rules" TIMEOUT 60)
