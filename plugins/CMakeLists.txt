add_subdirectory(basic)
add_subdirectory(eval)
add_subdirectory(replay)
