// Malformed FCL: each case must be rejected whole, with the line:column of
// the offending token and a message that names the problem; and no input
// whatsoever may crash the reader.
#include <gtest/gtest.h>

#include <cctype>
#include <random>

#include "rapport/perception/fuzzy/fcl.hpp"
#include "test_support.hpp"

namespace rf = rapport::fuzzy;

namespace {

const std::vector<std::string> kBase = {
    "FUNCTION_BLOCK m",                    // 1
    "VAR_INPUT",                           // 2
    "  x : REAL;",                         // 3
    "END_VAR",                             // 4
    "VAR_OUTPUT",                          // 5
    "  y : REAL;",                         // 6
    "END_VAR",                             // 7
    "FUZZIFY x",                           // 8
    "  RANGE := (0 .. 1);",                // 9
    "  TERM lo := Triangle 0 0 1;",        // 10
    "  TERM hi := Triangle 0 1 1;",        // 11
    "END_FUZZIFY",                         // 12
    "DEFUZZIFY y",                         // 13
    "  TERM a := Triangle 0 0 1;",         // 14
    "  METHOD : COG;",                     // 15
    "  RANGE := (0 .. 1);",                // 16
    "END_DEFUZZIFY",                       // 17
    "RULEBLOCK r",                         // 18
    "  RULE 1 : if x is lo then y is a;",  // 19
    "END_RULEBLOCK",                       // 20
    "END_FUNCTION_BLOCK",                  // 21
};

// Line `line` (1-based) replaced by `text`, or deleted when text is "<del>".
std::string with(int line, const std::string& text) {
  std::string out;
  for (int i = 0; i < static_cast<int>(kBase.size()); ++i) {
    if (i + 1 == line) {
      if (text != "<del>") out += text + "\n";
    } else {
      out += kBase[static_cast<std::size_t>(i)] + "\n";
    }
  }
  return out;
}

// "f.fcl:LINE:COL: message" (std::regex trips GCC 12 warnings under ASan).
bool positioned(const std::string& m) {
  const std::string head = "f.fcl:";
  if (m.rfind(head, 0) != 0) return false;
  std::size_t i = head.size();
  for (int field = 0; field < 2; ++field) {
    const std::size_t start = i;
    while (i < m.size() && std::isdigit(static_cast<unsigned char>(m[i]))) ++i;
    if (i == start || i >= m.size() || m[i] != ':') return false;
    ++i;
  }
  return i + 1 < m.size() && m[i] == ' ';
}

struct Case {
  const char* what;
  std::string text;
  const char* position;  // "line:col"
  const char* message;   // substring
};

}  // namespace

TEST(Malformed, BaseIsValid) { EXPECT_TRUE(rf::parse_fcl(with(0, ""), "m.fcl")); }

TEST(Malformed, PreciseErrors) {
  const std::vector<Case> cases = {
      {"missing END_FUZZIFY", with(12, "<del>"), "12:1", "expected TERM, RANGE or END_FUZZIFY, found 'DEFUZZIFY'"},
      {"missing END_RULEBLOCK", with(20, "<del>"), "20:1", "found 'END_FUNCTION_BLOCK'"},
      {"missing END_FUNCTION_BLOCK", with(21, "<del>"), "21:1", "found end of file"},
      {"unknown term shape", with(10, "  TERM lo := Sigmoid 0 1;"), "10:14", "unknown term shape 'Sigmoid'"},
      {"bad range", with(9, "  RANGE := (1 .. 0);"), "9:3", "bad RANGE"},
      {"unknown variable in rule", with(19, "  RULE 1 : if q is lo then y is a;"), "19:15", "unknown variable 'q'"},
      {"unknown term in rule", with(19, "  RULE 1 : if x is huge then y is a;"), "19:20", "unknown term 'huge' of 'x'"},
      {"empty rule block", with(19, "<del>"), "19:1", "has no rules"},
      {"output in a condition", with(19, "  RULE 1 : if y is a then y is a;"), "19:15", "'y' is an output variable"},
      {"input in a conclusion", with(19, "  RULE 1 : if x is lo then x is lo;"), "19:28", "'x' is an input variable"},
      {"FUZZIFY of undeclared", with(8, "FUZZIFY w"), "8:9", "not a VAR_INPUT"},
      {"duplicate term", with(11, "  TERM lo := Triangle 0 1 1;"), "11:8", "defined twice"},
      {"parameter count", with(10, "  TERM lo := Triangle 0 1;"), "10:14", "Triangle takes 3 parameters"},
      {"vertex order", with(10, "  TERM lo := Triangle 1 0 2;"), "10:8", "a <= b <= c"},
      {"missing ';'", with(15, "  METHOD : COG"), "16:3", "expected ';' after the METHOD, found 'RANGE'"},
      {"unknown method", with(15, "  METHOD : XYZ;"), "15:12", "unknown METHOD 'XYZ'"},
      {"unterminated comment", with(2, "VAR_INPUT (* oops"), "2:11", "unterminated comment"},
      {"bad character", with(3, "  x @ REAL;"), "3:5", "unexpected character '@'"},
      {"DEFUZZIFY without RANGE", with(16, "<del>"), "16:1", "needs a RANGE"},
      {"input never fuzzified", with(3, "  x : REAL; z : REAL;"), "3:13", "'z' is declared but has no FUZZIFY"},
      {"output never defuzzified", with(6, "  y : REAL; w : REAL;"), "6:13", "'w' is declared but has no DEFUZZIFY"},
      {"rule weight", with(19, "  RULE 1 : if x is lo then y is a with 2;"), "19:35", "weight must be in [0, 1]"},
      {"type", with(3, "  x : INT;"), "3:7", "unsupported type 'INT'"},
      {"trailing text", with(21, "END_FUNCTION_BLOCK foo"), "21:20", "after END_FUNCTION_BLOCK"},
      {"not an FCL file", "hello", "1:1", "expected FUNCTION_BLOCK"},
      {"NOT without term", with(19, "  RULE 1 : if x is not then y is a;"), "19:24", "expected a term"},
      {"unbalanced parenthesis", with(19, "  RULE 1 : if (x is lo then y is a;"), "19:24", "expected ')'"},
      {"singleton with COG", with(14, "  TERM a := 0.5;"), "14:3", "singleton terms need METHOD : COGS"},
      {"number overflow", with(10, "  TERM lo := Triangle 0 0 1e999;"), "10:27", "bad number"},
      {"singleton input term", with(10, "  TERM lo := 0.5;"), "10:3", "singletons are output levels"},
      {"unknown ACCU", with(15, "  METHOD : COG; ACCU : NSUM;"), "15:24", "unsupported ACCU 'NSUM'"},
      {"empty file", "", "1:1", "expected FUNCTION_BLOCK"},
      {"duplicate variable", with(6, "  x : REAL;"), "6:3", "declared twice"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    auto e = rf::parse_fcl(c.text, "m.fcl");
    ASSERT_FALSE(e) << "accepted";
    EXPECT_NE(e.message().find(std::string("m.fcl:") + c.position + ": "), std::string::npos) << e.message();
    EXPECT_NE(e.message().find(c.message), std::string::npos) << e.message();
  }
}

TEST(Malformed, ConflictingAccumulation) {
  std::string text = with(15, "  METHOD : COG; ACCU : MAX;");
  text.replace(text.find("RULEBLOCK r\n"), 12, "RULEBLOCK r\n  ACCU : BSUM;\n");
  auto e = rf::parse_fcl(text, "m.fcl");
  ASSERT_FALSE(e);
  EXPECT_NE(e.message().find("m.fcl:19:3: ACCU for 'y' conflicts"), std::string::npos) << e.message();
}

// Every prefix of every fixture, and random byte mutations of it, is either
// read or rejected with a positioned message; never a crash or a hang.
TEST(Malformed, PrefixesAndMutationsNeverCrash) {
  std::mt19937 rng(7);
  for (const auto& file : rapport::fuzzy::testing::fcl_files()) {
    const std::string text = rapport::fuzzy::testing::read_text(file);
    for (std::size_t n = 0; n < text.size(); n += 7) {
      auto e = rf::parse_fcl(std::string_view(text).substr(0, n), "f.fcl");
      if (!e) {
        EXPECT_TRUE(positioned(e.message())) << e.message();
      }
    }
    for (int k = 0; k < 300; ++k) {
      std::string m = text;
      for (int j = 0; j < 3; ++j)
        m[std::uniform_int_distribution<std::size_t>(0, m.size() - 1)(rng)] =
            static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
      auto e = rf::parse_fcl(m, "f.fcl");
      if (!e) {
        EXPECT_TRUE(positioned(e.message())) << e.message();
      }
    }
  }
}
