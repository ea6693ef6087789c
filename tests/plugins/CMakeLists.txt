# One folder per plugin family (and the loader's own tests); each is optional so that a
# family's tests land with the family. `common` holds what several of them share (a
# test-only source plugin and a harness running YAML pipelines in-process).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/common/CMakeLists.txt)
  add_subdirectory(common)
endif()
foreach(dir loader basic eval replay models rig signal vision odometry fusion predict devices faults)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
