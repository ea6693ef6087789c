// The libFuzzer targets of tipcast, one per input boundary (docs/development.md, docs/reliability.md).
//
// Each target is a function of the bytes it is given. fuzz_main.cpp turns one of them into
// a libFuzzer binary (TIPCAST_FUZZ=ON, clang, ASan + UBSan); regression_test.cpp feeds
// every file of tests/fuzz/corpus/<target>/ and tests/fuzz/regressions/<target>/ through
// the same functions in the normal test suite. A target returns 0; a broken property is
// reported by FUZZ_CHECK, which prints it and aborts (a crash to libFuzzer and to ctest).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace tipcast_fuzz {

int pipeline(const std::uint8_t* data, std::size_t size);   ///< pipeline YAML -> diagnostics or a valid graph
int recording(const std::uint8_t* data, std::size_t size);  ///< meta.yaml and a topic's CSV rows
int frame(const std::uint8_t* data, std::size_t size);      ///< a recorded frame's bytes -> LED tracker
int foxglove(const std::uint8_t* data, std::size_t size);   ///< a WebSocket client message
int serial(const std::uint8_t* data, std::size_t size);     ///< serial bytes -> Arduino lines, ADC frames
int http(const std::uint8_t* data, std::size_t size);       ///< HTTP request bytes -> parser and routes

[[noreturn]] inline void check_failed(const char* file, int line, const char* what) {
  std::fprintf(stderr, "%s:%d: fuzz property broken: %s\n", file, line, what);
  std::fflush(stderr);
  std::abort();
}

}  // namespace tipcast_fuzz

#define FUZZ_CHECK(cond)                                                        \
  do {                                                                          \
    if (!(cond)) ::tipcast_fuzz::check_failed(__FILE__, __LINE__, #cond);       \
  } while (0)
