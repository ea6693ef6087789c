// Small text helpers for the line-oriented files and protocols tipcast reads (recordings,
// calibration and identification CSV files, serial device lines). One definition each, used
// by the core and by plugins alike; nothing here allocates except where a result is owned.
//
//   trim("  1.5\r")              -> "1.5"
//   split("a,,b", ',')           -> {"a", "", "b"}       (views into the text)
//   split_csv_line("1,\"x,y\"")  -> {"1", "x,y"}         (quotes honoured and removed)
//   split_csv_cells(" a , b ")   -> {"a", "b"}           (split_csv_line, each cell trimmed)
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace tipcast {

/// `s` without leading and trailing spaces, tabs and carriage returns (a CRLF file's '\r').
std::string_view trim(std::string_view s);

/// The pieces of `s` between separators, as views into `s`: n separators give n + 1 pieces
/// (empty ones included), so "" gives {""} and "a," gives {"a", ""}. No quoting.
std::vector<std::string_view> split(std::string_view s, char separator);

/// Splits a CSV line on commas, honouring double quotes: a quoted cell may hold commas, and
/// "" inside quotes is one quote. Quotes are removed; a '\r' outside quotes is dropped. Throws
/// std::invalid_argument "unterminated quoted field" when a quote is not closed.
std::vector<std::string> split_csv_line(std::string_view line);

/// split_csv_line with every cell trimmed (for hand-written files: "a, b" is {"a", "b"}).
std::vector<std::string> split_csv_cells(std::string_view line);

}  // namespace tipcast
