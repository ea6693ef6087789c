tipcast_add_plugin(basic SOURCES
  plugin.cpp signal_generator.cpp gain.cpp delay.cpp decimator.cpp probe.cpp)
