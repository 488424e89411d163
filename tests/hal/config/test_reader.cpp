// hal::config::Reader: typed reads, and errors as "file:line: field: reason".
#include <string>

#include "hal/config/reader.hpp"

// CppUTest last: its leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

namespace {
// yaml-cpp allocates some statics lazily (first parse, first error paths); exercise them once
// before CppUTest's per-test leak detector starts counting.
const bool g_warm = [] {
  for (const char* y : {"a: 1\nb: [1, 2\n", "a: {b: 1}\n", "a: [1, x]\n"}) {
    hal::Result<YAML::Node> d = hal::config::load_text(y, "w.yaml");
    if (d) (void)hal::config::Reader("w.yaml").numbers<2>(d.value()["a"], "a");
  }
  return true;
}();
}  // namespace

// Given a YAML document, when a file's reader reads its nodes, then a value comes back typed, and
// a wrong one as one error line that names the file, the node's line, the field and the reason.
TEST_GROUP(ConfigReader) {
  hal::config::Reader r{"cell.yaml"};
  YAML::Node doc;
  void setup() override {
    hal::Result<YAML::Node> d = hal::config::load_text(
        "a: 1.5\n"          // line 1
        "b: nan\n"          // 2
        "c: [1, 2, x]\n"    // 3
        "d: 0x1A\n"         // 4
        "e: maybe\n"        // 5
        "f: {g: 1, h: 2}\n" // 6
        "i: -3\n",          // 7
        "cell.yaml");
    CHECK_TRUE(d.ok());
    doc = d.value();
  }
};

TEST(ConfigReader, NumbersAreFiniteAndNamedWhereWrong) {
  DOUBLES_EQUAL(1.5, r.number(doc["a"], "a").value(), 0.0);
  STRCMP_EQUAL("cell.yaml:2: b: expected a finite number, got 'nan'", r.number(doc["b"], "b").message().c_str());
  STRCMP_EQUAL("cell.yaml: zz: expected a number", r.number(doc["zz"], "zz").message().c_str());
  STRCMP_EQUAL("cell.yaml:7: i: must be > 0", r.positive(doc["i"], "i").message().c_str());
  STRCMP_EQUAL("cell.yaml:1: a: 1.5 m outside 2..3 m", r.number_in(doc["a"], "a", 2.0, 3.0, "m").message().c_str());
  DOUBLES_EQUAL(1.5, r.number_in(doc["a"], "a", 1.0, 2.0, "m").value(), 0.0);
}

TEST(ConfigReader, IntegersTakeHexAndRanges) {
  CHECK_EQUAL(26LL, r.integer(doc["d"], "d").value());
  STRCMP_EQUAL("cell.yaml:1: a: expected an integer", r.integer(doc["a"], "a").message().c_str());
  STRCMP_EQUAL("cell.yaml:7: i: out of range 0..10: -3", r.integer_in(doc["i"], "i", 0, 10).message().c_str());
  CHECK_EQUAL(-3LL, r.integer_in(doc["i"], "i", -5, 10).value());
}

TEST(ConfigReader, BooleansTextsAndLists) {
  STRCMP_EQUAL("cell.yaml:5: e: expected true or false", r.boolean(doc["e"], "e").message().c_str());
  STRCMP_EQUAL("maybe", r.text(doc["e"], "e").value().c_str());
  STRCMP_EQUAL("cell.yaml:6: f: expected a string", r.text(doc["f"], "f").message().c_str());
  STRCMP_EQUAL("cell.yaml:3: c[2]: expected a finite number, got 'x'", r.numbers<3>(doc["c"], "c").message().c_str());
  STRCMP_EQUAL("cell.yaml:3: c: expected a list of 2 numbers", r.numbers<2>(doc["c"], "c").message().c_str());
}

TEST(ConfigReader, UnknownKeysAreListed) {
  CHECK_TRUE(r.only_keys(doc["f"], "f", {"g", "h"}).ok());
  STRCMP_EQUAL("cell.yaml:6: f.h: unknown key (expected one of: g)", r.only_keys(doc["f"], "f", {"g"}).message().c_str());
  STRCMP_EQUAL("cell.yaml:1: a: expected a mapping", r.only_keys(doc["a"], "a", {"g"}).message().c_str());
}

TEST(ConfigReader, SyntaxErrorsAndMissingFilesAreErrorsNotExceptions) {
  hal::Result<YAML::Node> bad = hal::config::load_text("a: 1\nb: [1, 2\n", "bad.yaml");
  CHECK_FALSE(bad.ok());
  STRCMP_CONTAINS("bad.yaml:", bad.message().c_str());
  STRCMP_CONTAINS("not valid YAML", bad.message().c_str());
  STRCMP_EQUAL("/nonexistent/x.yaml: cannot open", hal::config::load_file("/nonexistent/x.yaml").message().c_str());
}
