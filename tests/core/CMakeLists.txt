# Unit tests of the runtime foundation (core/): one executable per header.
foreach(name time message_codec sweep)
  tipcast_add_gtest(core_${name}_test ${name}_test.cpp)
endforeach()
