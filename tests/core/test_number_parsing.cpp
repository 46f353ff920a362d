// Number parsing shared by the readers and the command line (number_parsing.h):
// signs, range, NaN/infinity, whole-token consumption and the messages.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "skinning/io/number_parsing.h"

using skinning::io::describe;
using skinning::io::NumberStatus;
using skinning::io::parseDouble;
using skinning::io::parseInteger;

namespace {

NumberStatus doubleStatus(std::string_view text) {
  double value = -123.0;
  const NumberStatus status = parseDouble(text, value);
  if (status != NumberStatus::Ok) {
    EXPECT_EQ(value, -123.0) << "value changed on failure for '" << text << "'";
  }
  return status;
}

NumberStatus integerStatus(std::string_view text) {
  long long value = -123;
  const NumberStatus status = parseInteger(text, value);
  if (status != NumberStatus::Ok) {
    EXPECT_EQ(value, -123) << "value changed on failure for '" << text << "'";
  }
  return status;
}

}  // namespace

TEST(NumberParsing, SignsOfDoubles) {
  double v = 0;
  ASSERT_EQ(parseDouble("+1", v), NumberStatus::Ok);
  EXPECT_EQ(v, 1.0);
  ASSERT_EQ(parseDouble("-1", v), NumberStatus::Ok);
  EXPECT_EQ(v, -1.0);
  ASSERT_EQ(parseDouble("+1.5e-1", v), NumberStatus::Ok);
  EXPECT_EQ(v, 0.15);
  ASSERT_EQ(parseDouble("-0", v), NumberStatus::Ok);
  EXPECT_TRUE(v == 0.0 && std::signbit(v));
  for (const char* bad : {"+-1", "++1", "-+1", "--1", "+", "-", "1+", "+ 1"}) {
    EXPECT_EQ(doubleStatus(bad), NumberStatus::NotANumber) << bad;
  }
}

TEST(NumberParsing, SignsOfIntegers) {
  long long v = 0;
  ASSERT_EQ(parseInteger("+1", v), NumberStatus::Ok);
  EXPECT_EQ(v, 1);
  ASSERT_EQ(parseInteger("-1", v), NumberStatus::Ok);
  EXPECT_EQ(v, -1);
  ASSERT_EQ(parseInteger("+9223372036854775807", v), NumberStatus::Ok);
  EXPECT_EQ(v, std::numeric_limits<long long>::max());
  ASSERT_EQ(parseInteger("-9223372036854775808", v), NumberStatus::Ok);
  EXPECT_EQ(v, std::numeric_limits<long long>::min());
  for (const char* bad : {"+-1", "++1", "-+1", "--1", "+", "-", "1+", "+ 1"}) {
    EXPECT_EQ(integerStatus(bad), NumberStatus::NotANumber) << bad;
  }
}

TEST(NumberParsing, RangeAndFiniteness) {
  EXPECT_EQ(doubleStatus("1e999"), NumberStatus::OutOfRange);
  EXPECT_EQ(doubleStatus("-1e999"), NumberStatus::OutOfRange);
  EXPECT_EQ(doubleStatus("1e-400"), NumberStatus::OutOfRange);  // underflow is not silently 0
  double v = 0;
  ASSERT_EQ(parseDouble("1e-320", v), NumberStatus::Ok);  // subnormal, but representable
  EXPECT_GT(v, 0.0);
  ASSERT_EQ(parseDouble("1.7976931348623157e308", v), NumberStatus::Ok);
  EXPECT_EQ(v, std::numeric_limits<double>::max());
  for (const char* bad : {"inf", "-inf", "+inf", "Infinity", "nan", "NaN", "-nan", "+nan", "nan(1)"}) {
    EXPECT_EQ(doubleStatus(bad), NumberStatus::NotFinite) << bad;
  }
  EXPECT_EQ(integerStatus("99999999999999999999"), NumberStatus::OutOfRange);
  EXPECT_EQ(integerStatus("-99999999999999999999"), NumberStatus::OutOfRange);
  EXPECT_EQ(integerStatus("9223372036854775808"), NumberStatus::OutOfRange);
  EXPECT_EQ(integerStatus("inf"), NumberStatus::NotANumber);
  EXPECT_EQ(integerStatus("nan"), NumberStatus::NotANumber);
}

TEST(NumberParsing, WholeTokenMustBeANumber) {
  for (const char* bad : {"", " 1", "1 ", "1,5", "1.5x", "0x10", "1e", "abc", "1e999x", "\t1"}) {
    EXPECT_EQ(doubleStatus(bad), NumberStatus::NotANumber) << "'" << bad << "'";
  }
  for (const char* bad : {"", " 1", "1 ", "1.5", "1e2", "0x10", "99999999999999999999x", "abc"}) {
    EXPECT_EQ(integerStatus(bad), NumberStatus::NotANumber) << "'" << bad << "'";
  }
  // A string_view need not be NUL-terminated: only its characters count.
  const std::string buffer = "12345";
  long long i = 0;
  ASSERT_EQ(parseInteger(std::string_view(buffer).substr(0, 2), i), NumberStatus::Ok);
  EXPECT_EQ(i, 12);
  double d = 0;
  ASSERT_EQ(parseDouble(std::string_view(buffer).substr(1, 3), d), NumberStatus::Ok);
  EXPECT_EQ(d, 234.0);
}

TEST(NumberParsing, DescribeNamesTheProblemAndTheToken) {
  EXPECT_EQ(describe(NumberStatus::Ok, "1", false), "");
  EXPECT_EQ(describe(NumberStatus::NotANumber, "x", false), "not a number: 'x'");
  EXPECT_EQ(describe(NumberStatus::NotANumber, "1.5", true), "not an integer: '1.5'");
  EXPECT_EQ(describe(NumberStatus::OutOfRange, "1e999", false), "number out of range: '1e999'");
  EXPECT_EQ(describe(NumberStatus::OutOfRange, "99999999999999999999", true),
            "integer too large: '99999999999999999999'");
  EXPECT_EQ(describe(NumberStatus::OutOfRange, "-99999999999999999999", true),
            "integer too large in magnitude: '-99999999999999999999'");
  EXPECT_EQ(describe(NumberStatus::NotFinite, "inf", false), "NaN or infinite value: 'inf'");
  EXPECT_EQ(describe(NumberStatus::NotANumber, "", false), "not a number: ''");
  // What the parsers return, described.
  long long i = 0;
  EXPECT_EQ(describe(parseInteger("1.5", i), "1.5", true), "not an integer: '1.5'");
  double d = 0;
  EXPECT_EQ(describe(parseDouble("nan", d), "nan", false), "NaN or infinite value: 'nan'");
}
