// The tools' JSON strings: escaped, and valid UTF-8 whatever bytes they are given.
#include "json_writer.h"

#include <gtest/gtest.h>

namespace tvmmp::apps {
namespace {

TEST(JsonWriter, StringsAreEscapedAndValidUtf8) {
  EXPECT_EQ(JsonString("a\"b\\c\nd\te\x01"), "\"a\\\"b\\\\c\\nd\\te\\u0001\"");
  // Valid UTF-8 passes through: 2-, 3- and 4-byte sequences.
  EXPECT_EQ(JsonString("h\xc3\xa9 \xe2\x82\xac \xf0\x9f\xa4\x96"), "\"h\xc3\xa9 \xe2\x82\xac \xf0\x9f\xa4\x96\"");
  // Invalid bytes become U+FFFD: Latin-1, a stray continuation, a truncated sequence, an overlong
  // encoding, a surrogate, beyond U+10FFFF.
  EXPECT_EQ(JsonString("caf\xe9"), "\"caf\\ufffd\"");
  EXPECT_EQ(JsonString("\x80x"), "\"\\ufffdx\"");
  EXPECT_EQ(JsonString("\xe2\x82"), "\"\\ufffd\\ufffd\"");
  EXPECT_EQ(JsonString("\xc0\xaf"), "\"\\ufffd\\ufffd\"");
  EXPECT_EQ(JsonString("\xed\xa0\x80"), "\"\\ufffd\\ufffd\\ufffd\"");
  EXPECT_EQ(JsonString("\xf4\x90\x80\x80"), "\"\\ufffd\\ufffd\\ufffd\\ufffd\"");
}

TEST(JsonWriter, NumbersRoundTripAndNonFiniteIsNull) {
  EXPECT_EQ(JsonNumber(0.1), "0.10000000000000001");
  EXPECT_EQ(std::stod(JsonNumber(1.0 / 3.0)), 1.0 / 3.0);
  EXPECT_EQ(JsonNumber(std::nan("")), "null");
  EXPECT_EQ(JsonNumber(-INFINITY), "null");
}

}  // namespace
}  // namespace tvmmp::apps
