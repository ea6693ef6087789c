# Integration tests that drive the tipcast binary (contract section 2 to 5): broken
# pipeline files, command-line manners, run summaries, determinism, recording and replay,
# error policies and sweeps. Every test suite is named Cli*, so `ctest -R Cli` runs them.
tipcast_add_gtest(tipcast_cli_tests
  broken_pipelines_test.cpp)
