// How each message type is written to and read from CSV rows and JSON.
//
// The column lists are docs/recording-format.md#csv-columns-by-message-type. Times are written with
// format_time (exact, 9 decimals) and doubles with the shortest text that reads
// back to the same bits, so a record -> replay -> record round trip is exact.
#pragma once

#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "tipcast/sdk/message.hpp"
#include "tipcast/sdk/text.hpp"

namespace tipcast {

/// Header columns of a type's CSV file, `t` first.
std::span<const std::string_view> csv_columns(MessageType type);

/// Stores an image frame and returns the `file` column text (relative to the recording).
using ImageWriter = std::function<std::string(const Image&)>;
/// Loads an image frame from the `file` column text; throws std::runtime_error on failure.
using ImageReader = std::function<Image(std::string_view file)>;

/// Appends one CSV row (no newline) for the message.
void append_csv_row(const Message& msg, std::string& out, const ImageWriter& write_image = {});

/// Parses one CSV row's fields into a message of the given type. Throws
/// std::invalid_argument with a message naming the bad column.
Message parse_csv_row(MessageType type, std::span<const std::string_view> fields,
                      const ImageReader& read_image = {});

// split_csv_line(line), which splits a row as parse_csv_row expects it (event text in double
// quotes), is declared in tipcast/sdk/text.hpp, included above, with the other text helpers.

/// JSON form of a message: {"t": s, "t_avail": s, "seq": n, ...payload fields}.
/// Images are described by their size, not their pixels.
nlohmann::json message_to_json(const Message& msg);

/// message_to_json's fields written into `j`. When `j` already has them (it is the result
/// of a previous message of the same type) nothing is allocated but an event's text: the
/// server reuses one object per topic, so a message costs its numbers, not a fresh tree.
void assign_message_json(const Message& msg, nlohmann::json& j);

/// JSON Schema (draft 2020-12) of message_to_json's output for a type.
nlohmann::json message_json_schema(MessageType type);

/// Shortest decimal text of a double that reads back to the same value.
std::string format_double(double value);

}  // namespace tipcast
