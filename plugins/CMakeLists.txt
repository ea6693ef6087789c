# One shared library per plugin family, built into build/lib/tipcast/.
foreach(family basic eval replay models rig signal vision odometry fusion predict devices faults)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${family}/CMakeLists.txt)
    add_subdirectory(${family})
  endif()
endforeach()
