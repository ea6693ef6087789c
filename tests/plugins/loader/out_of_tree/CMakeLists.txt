# A tipcast plugin built outside the tipcast tree, the way a user would write one:
#
#   cmake -S . -B build -Dtipcast_DIR=/path/to/tipcast/build   (or an install's lib/cmake/tipcast)
#   cmake --build build
#   TIPCAST_PLUGIN_PATH=$PWD/build tipcast run pipeline.yaml
cmake_minimum_required(VERSION 3.25)
project(tipcast_oot_example LANGUAGES CXX)

find_package(tipcast REQUIRED)
tipcast_add_plugin(oot SOURCES double.cpp)
