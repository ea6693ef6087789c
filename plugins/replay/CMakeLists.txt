tipcast_add_plugin(replay SOURCES recording_replay.cpp LIBRARIES spdlog::spdlog)
