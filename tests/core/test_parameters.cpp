// Declared plugin parameters: parsing, ranges, choices and unknown keys.
#include <gtest/gtest.h>

#include "core_test_util.h"
#include "skinning/plugin/parameters.h"

using namespace skinning;
using skinning::test::throwsError;

namespace {

ParameterSet example() {
  return ParameterSet({
      ParameterSpec::number("factor", 1.5, 1.0, 3.0, "distance factor"),
      ParameterSpec::integer("iterations", 10, 1, 100, "iterations"),
      ParameterSpec::flag("clamp", true, "clamp weights"),
      ParameterSpec::choice("solver", "cholmod", {"cholmod", "eigen"}, "sparse solver"),
      ParameterSpec::filePath("path", "", "a file"),
  });
}

}  // namespace

TEST(Parameters, StartAtTheDeclaredDefaults) {
  const ParameterSet p = example();
  EXPECT_EQ(p.number("factor"), 1.5);
  EXPECT_EQ(p.integer("iterations"), 10);
  EXPECT_TRUE(p.flag("clamp"));
  EXPECT_EQ(p.text("solver"), "cholmod");
  EXPECT_EQ(p.text("path"), "");
  EXPECT_EQ(p.specs().size(), 5u);
  EXPECT_EQ(p.spec("iterations").type, ParameterType::Integer);
  EXPECT_EQ(p.spec("iterations").minimum, 1.0);
  EXPECT_EQ(p.spec("iterations").maximum, 100.0);
  EXPECT_EQ(p.spec("factor").help, "distance factor");
}

TEST(Parameters, ParsesTextOfEveryType) {
  ParameterSet p = example();
  p.set("factor", std::string("2.25"));
  p.set("iterations", std::string("42"));
  p.set("clamp", std::string("off"));
  p.set("solver", std::string("eigen"));
  p.set("path", std::string("/tmp/a b.dmat"));
  EXPECT_EQ(p.number("factor"), 2.25);
  EXPECT_EQ(p.integer("iterations"), 42);
  EXPECT_FALSE(p.flag("clamp"));
  EXPECT_EQ(p.text("solver"), "eigen");
  EXPECT_EQ(p.text("path"), "/tmp/a b.dmat");
  for (const char* yes : {"true", "1", "on", "yes"}) {
    p.set("clamp", std::string("false"));
    p.set("clamp", std::string(yes));
    EXPECT_TRUE(p.flag("clamp")) << yes;
  }
  for (const char* no : {"false", "0", "off", "no"}) {
    p.set("clamp", std::string("true"));
    p.set("clamp", std::string(no));
    EXPECT_FALSE(p.flag("clamp")) << no;
  }
}

TEST(Parameters, AssignParsesKeyEqualsValue) {
  ParameterSet p = example();
  p.assign("factor=3");
  p.assign("path=a=b.dmat");  // only the first '=' separates
  EXPECT_EQ(p.number("factor"), 3.0);
  EXPECT_EQ(p.text("path"), "a=b.dmat");
  EXPECT_TRUE(throwsError([&] { p.assign("factor"); }, "must be written key=value"));
  EXPECT_TRUE(throwsError([&] { p.assign("=2"); }, "must be written key=value"));
}

TEST(Parameters, UnknownKeysListTheKnownOnes) {
  ParameterSet p = example();
  EXPECT_TRUE(throwsError([&] { p.assign("fcator=2"); },
                          "unknown parameter 'fcator' (known: factor, iterations, clamp, solver, path)"));
  EXPECT_TRUE(throwsError([&] { (void)p.number("nope"); }, "unknown parameter 'nope'"));
  ParameterSet none;
  EXPECT_TRUE(throwsError([&] { none.assign("x=1"); }, "unknown parameter 'x' (this plugin has none)"));
}

TEST(Parameters, RangesAreInclusiveAndEnforced) {
  ParameterSet p = example();
  p.assign("factor=1");
  p.assign("factor=3");
  EXPECT_EQ(p.number("factor"), 3.0);
  EXPECT_TRUE(throwsError([&] { p.assign("factor=3.0001"); }, "parameter 'factor': 3.0001 is outside [1, 3]"));
  EXPECT_TRUE(throwsError([&] { p.assign("factor=0.5"); }, "outside [1, 3]"));
  EXPECT_EQ(p.number("factor"), 3.0);  // a refused value leaves the old one
  p.assign("iterations=100");
  EXPECT_TRUE(throwsError([&] { p.assign("iterations=101"); }, "parameter 'iterations': 101 is outside [1, 100]"));
  EXPECT_TRUE(throwsError([&] { p.assign("iterations=0"); }, "outside"));
  EXPECT_EQ(p.integer("iterations"), 100);
}

TEST(Parameters, UnparsableValuesAreErrors) {
  ParameterSet p = example();
  EXPECT_TRUE(throwsError([&] { p.assign("factor=abc"); }, "parameter 'factor': not a number: 'abc'"));
  EXPECT_TRUE(throwsError([&] { p.assign("factor=2x"); }, "not a number: '2x'"));
  EXPECT_TRUE(throwsError([&] { p.assign("factor="); }, "not a number: ''"));
  EXPECT_TRUE(throwsError([&] { p.assign("factor=nan"); }, "parameter 'factor': NaN or infinite value: 'nan'"));
  EXPECT_TRUE(throwsError([&] { p.assign("iterations=99999999999999999999"); }, "integer too large"));
  // The same rules as the file readers and the command line: one leading '+' is a sign.
  p.assign("iterations=+7");
  EXPECT_EQ(p.integer("iterations"), 7);
  EXPECT_TRUE(throwsError([&] { p.assign("iterations=+-7"); }, "not an integer: '+-7'"));
  EXPECT_TRUE(throwsError([&] { p.assign("iterations=2.5"); }, "parameter 'iterations': not an integer: '2.5'"));
  EXPECT_TRUE(throwsError([&] { p.assign("clamp=maybe"); }, "parameter 'clamp': 'maybe' is not true or false"));
  EXPECT_TRUE(throwsError([&] { p.assign("solver=lu"); }, "parameter 'solver' must be one of: cholmod, eigen"));
}

TEST(Parameters, TypedValuesAreChecked) {
  ParameterSet p = example();
  p.set("factor", ParameterValue(2LL));  // an integer is accepted as a number
  EXPECT_EQ(p.number("factor"), 2.0);
  EXPECT_TRUE(throwsError([&] { p.set("factor", ParameterValue(true)); }, "is a number"));
  EXPECT_TRUE(throwsError([&] { p.set("iterations", ParameterValue(3.0)); }, "is an integer"));
  EXPECT_TRUE(throwsError([&] { p.set("clamp", ParameterValue(std::string("yes"))); }, "is true or false"));
  EXPECT_TRUE(throwsError([&] { p.set("path", ParameterValue(1.0)); }, "is a path"));
  EXPECT_TRUE(throwsError([&] { p.set("solver", ParameterValue(1.0)); }, "must be one of"));
}

TEST(Parameters, ToTextShowsEveryType) {
  ParameterSet p = example();
  p.assign("factor=2.5");
  EXPECT_EQ(p.toText("factor"), "2.5");
  EXPECT_EQ(p.toText("iterations"), "10");
  EXPECT_EQ(p.toText("clamp"), "true");
  EXPECT_EQ(p.toText("solver"), "cholmod");
  EXPECT_EQ(p.toText("path"), "");
  // toText output parses back to the same value.
  ParameterSet q = example();
  for (const auto& s : p.specs()) q.set(s.name, p.toText(s.name));
  for (const auto& s : p.specs()) EXPECT_EQ(q.toText(s.name), p.toText(s.name)) << s.name;
}

TEST(Parameters, TypeNames) {
  EXPECT_STREQ(toString(ParameterType::Number), "number");
  EXPECT_STREQ(toString(ParameterType::Integer), "integer");
  EXPECT_STREQ(toString(ParameterType::Bool), "bool");
  EXPECT_STREQ(toString(ParameterType::Choice), "choice");
  EXPECT_STREQ(toString(ParameterType::FilePath), "path");
}
