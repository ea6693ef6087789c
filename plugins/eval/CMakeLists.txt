tipcast_add_plugin(eval SOURCES score.cpp)
