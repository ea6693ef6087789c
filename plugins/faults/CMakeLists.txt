# Sensor fault injection (issue 9): nodes that sit between the rig (or a replay) and the
# nodes that consume its streams and spoil them on purpose, deterministically for a given
# seed, counting what they did: the `faults` plugin with faults.camera and faults.accel.
file(GLOB faults_node_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*.cpp)
tipcast_add_plugin(faults SOURCES ${faults_node_sources})
