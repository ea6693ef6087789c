# The `tipcast` program: above core, server and plugins. It links the libraries it uses
# explicitly (the server, the models and signal libraries for `identify`); tipcast_core
# itself never links any of them (the core_dependency_rules test, tests/rules/, checks that).
add_executable(tipcast
  main.cpp
  cmd_run.cpp
  stop_signals.cpp
  cmd_info.cpp
  cmd_sweep.cpp
  cmd_identify.cpp
)
target_link_libraries(tipcast PRIVATE tipcast_core tipcast_server tipcast_model_library CLI11::CLI11 spdlog::spdlog)
# core/src for configure_context.hpp (the host's ConfigureContext, to show each kind's
# ports as configured with its defaults): a private header of the host, as the server uses.
target_include_directories(tipcast PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
# tipcast_signal_library (plugins/signal): `tipcast identify accel`.
target_link_libraries(tipcast PRIVATE tipcast_signal_library)
# tipcast_vision_library (plugins/vision): `tipcast identify rig` tracks the tip LED in a recording's frames.
target_link_libraries(tipcast PRIVATE tipcast_vision_library)
# The binary finds libtipcast.so and its plugins relative to itself (../lib, ../lib/tipcast).
set_target_properties(tipcast PROPERTIES BUILD_RPATH "$ORIGIN/../lib" INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS tipcast RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
