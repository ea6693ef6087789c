// tipcast time: integer nanoseconds since the start of a run.
//
// All scheduling and recording happens on integer nanoseconds so that runs are
// bit-reproducible; seconds as doubles appear only at the edges (parameters, CSV).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace tipcast {

/// Nanoseconds since the start of a run.
using Time = std::int64_t;

constexpr Time kNanosPerSecond = 1'000'000'000;

/// Seconds (double) to nanoseconds, rounded to the nearest nanosecond.
Time seconds_to_time(double seconds);

/// Nanoseconds to seconds as a double (for arithmetic, never for storage).
constexpr double time_to_seconds(Time t) { return static_cast<double>(t) * 1e-9; }

/// Exact decimal form with 9 digits after the point ("12.000000001", "-0.500000000").
std::string format_time(Time t);

/// Parses a decimal number of seconds exactly (up to 9 fractional digits are kept,
/// more are rounded). Returns nothing for text that is not a plain decimal number.
std::optional<Time> parse_time(std::string_view text);

}  // namespace tipcast
