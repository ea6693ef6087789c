// tipcast/sdk/text.hpp: the one trim and the CSV splitting that the recorder, the replay,
// the calibration and identification readers and the device protocols share.
#include "tipcast/sdk/text.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "tipcast/message_codec.hpp"  // still declares split_csv_line (through text.hpp)

using namespace tipcast;

namespace {

using Strings = std::vector<std::string>;
using Views = std::vector<std::string_view>;

TEST(CoreText, TrimRemovesSpacesTabsAndCarriageReturnsAtBothEnds) {
  EXPECT_EQ(trim("  1.5\r"), "1.5");
  EXPECT_EQ(trim("\t a b \t"), "a b");  // inner blanks stay
  EXPECT_EQ(trim(""), "");
  EXPECT_EQ(trim(" \t\r "), "");
  EXPECT_EQ(trim("x\n"), "x\n");  // a newline is not a blank here: lines come without it
  const std::string_view text = " keep ";
  EXPECT_EQ(trim(text).data(), text.data() + 1);  // a view into the text, not a copy
}

TEST(CoreText, SplitGivesOneMorePieceThanSeparators) {
  EXPECT_EQ(split("a,b,,c", ','), (Views{"a", "b", "", "c"}));
  EXPECT_EQ(split("", ','), (Views{""}));
  EXPECT_EQ(split("a,", ','), (Views{"a", ""}));
  EXPECT_EQ(split(",", ','), (Views{"", ""}));
  EXPECT_EQ(split("\"a,b\"", ','), (Views{"\"a", "b\""}));  // no quoting
  EXPECT_EQ(split("1 2", ' '), (Views{"1", "2"}));
}

TEST(CoreText, SplitCsvLineHonoursQuotes) {
  EXPECT_EQ(split_csv_line("a,b,,c"), (Strings{"a", "b", "", "c"}));
  EXPECT_EQ(split_csv_line(""), (Strings{""}));
  EXPECT_EQ(split_csv_line("1,\"x,y\"\r"), (Strings{"1", "x,y"}));
  EXPECT_EQ(split_csv_line("\"a\"\"b\""), (Strings{"a\"b"}));
  EXPECT_EQ(split_csv_line("\"a\rb\""), (Strings{"a\rb"}));  // a '\r' inside quotes is kept
  EXPECT_EQ(split_csv_line(" a , b "), (Strings{" a ", " b "}));
  try {
    split_csv_line("1,\"open");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unterminated quoted field");
  }
}

TEST(CoreText, SplitCsvCellsTrimsEveryCell) {
  EXPECT_EQ(split_csv_cells(" a , b ,\"c\" "), (Strings{"a", "b", "c"}));
  EXPECT_EQ(split_csv_cells("\" q \""), (Strings{"q"}));  // trimmed after the quotes are removed
  EXPECT_EQ(split_csv_cells("x,"), (Strings{"x", ""}));
  EXPECT_THROW(split_csv_cells("\"open"), std::invalid_argument);
}

}  // namespace
