#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "rapport/config/builtin_rules.hpp"

#include "rapport/perception/fuzzy/fcl.hpp"
#include "test_support.hpp"

namespace rf = rapport::fuzzy;
namespace rt = rapport::fuzzy::testing;

TEST(Fcl, FixturesLoadWithTheirStructure) {
  auto e = rf::load_fcl(RAPPORT_SOURCE_DIR "/tests/fuzzy/data/mamdani_min_max.fcl");
  ASSERT_TRUE(e) << e.message();
  EXPECT_EQ(e->name(), "mamdani_min_max");
  ASSERT_EQ(e->inputs().size(), 3u);
  EXPECT_EQ(e->inputs()[0].minimum, 0.5);
  EXPECT_EQ(e->inputs()[0].maximum, 5.0);
  EXPECT_EQ(e->inputs()[1].terms[0].kind(), rf::TermKind::discrete);
  EXPECT_EQ(e->inputs()[1].terms[1].kind(), rf::TermKind::gaussian);
  EXPECT_EQ(e->inputs()[2].terms[1].height(), 0.9);
  ASSERT_EQ(e->outputs().size(), 1u);
  EXPECT_EQ(e->outputs()[0].defuzzifier, rf::Defuzzifier::centroid);
  EXPECT_EQ(e->outputs()[0].default_value, 0.0);
  ASSERT_EQ(e->rule_blocks().size(), 1u);
  EXPECT_EQ(e->rule_blocks()[0].rules.size(), 6u);
  EXPECT_EQ(e->rule_blocks()[0].rules[3].weight, 0.6);
  EXPECT_EQ(e->rule_blocks()[0].rules[1].text,
            "if distance is medium and (angle is left or angle is right) then interest is mid");
  auto p = rf::load_fcl(RAPPORT_SOURCE_DIR "/tests/fuzzy/data/prod_bsum_bisector.fcl");
  ASSERT_TRUE(p) << p.message();
  EXPECT_EQ(p->rule_blocks()[0].conjunction, rf::TNorm::product);
  EXPECT_EQ(p->rule_blocks()[0].disjunction, rf::SNorm::probabilistic_sum);
  EXPECT_EQ(p->rule_blocks()[0].implication, rf::TNorm::product);
  EXPECT_EQ(p->outputs()[0].aggregation, rf::SNorm::bounded_sum);
  EXPECT_EQ(p->outputs()[0].defuzzifier, rf::Defuzzifier::bisector);
  EXPECT_TRUE(std::isnan(p->outputs()[0].default_value));
  for (const auto& f : rt::fcl_files()) EXPECT_TRUE(rf::load_fcl(f.string())) << f;
}

// The IEC 61131-7 spelling of a system and fuzzylite's spelling of the same
// system must build the same engine.
TEST(Fcl, IecDialectEqualsFuzzyliteDialect) {
  const std::string iec = R"((* IEC style *)
FUNCTION_BLOCK iec
VAR_INPUT
  d : REAL; (* distance *)
  e : real;
END_VAR
VAR_OUTPUT y : REAL; z : REAL; END_VAR
FUZZIFY d
  TERM near := (0, 1) (1, 1) (2.5, 0);
  TERM far := (1, 0) (2.5, 1);
  RANGE := (0..5);
END_FUZZIFY
fuzzify e RANGE := (-1 .. 1); TERM neg := (-1, 1) (0, 0); TERM pos := (0, 0) (1, 1); end_fuzzify
DEFUZZIFY y
  TERM lo := (0, 1) (0.5, 0);
  TERM hi := (0.5, 0) (1, 1);
  METHOD : MOM;
  DEFAULT := NC;
  RANGE := (0 .. 1);
END_DEFUZZIFY
DEFUZZIFY z TERM a := 0.2; TERM b := 9E-1; METHOD : COGS; DEFAULT := 0; END_DEFUZZIFY
RULEBLOCK No1
  AND : MIN; OR : MAX; ACT : MIN; ACCU : MAX;
  RULE 1 : IF d IS near AND e IS NOT neg THEN y IS lo, z IS a;
  RULE 2 : IF (d IS far OR e IS pos) THEN y IS hi WITH 0.5;
  RULE 3 : IF d IS far THEN z IS b;
END_RULEBLOCK
END_FUNCTION_BLOCK
)";
  const std::string fl = R"(FUNCTION_BLOCK fl
VAR_INPUT
  d : REAL;
  e : REAL;
END_VAR
VAR_OUTPUT
  y : REAL;
  z : REAL;
END_VAR
FUZZIFY d
  RANGE := (0 .. 5);
  TERM near := Trapezoid -1 0 1 2.5;
  TERM far := Ramp 1 2.5;
END_FUZZIFY
FUZZIFY e
  RANGE := (-1 .. 1);
  TERM neg := Ramp 0 -1;
  TERM pos := Ramp 0 1;
END_FUZZIFY
DEFUZZIFY y
  TERM lo := Ramp 0.5 0;
  TERM hi := Ramp 0.5 1;
  METHOD : MM;
  ACCU : MAX;
  DEFAULT := nan;
  RANGE := (0 .. 1);
END_DEFUZZIFY
DEFUZZIFY z
  TERM a := 0.2;
  TERM b := 0.9;
  METHOD : COGS;
  DEFAULT := 0;
END_DEFUZZIFY
RULEBLOCK No1
  AND : MIN;
  OR : MAX;
  ACT : MIN;
  rule 1 : if d is near and e is not neg then y is lo and z is a;
  rule 2 : if d is far or e is pos then y is hi with 0.5;
  rule 3 : if d is far then z is b;
END_RULEBLOCK
END_FUNCTION_BLOCK
)";
  for (auto mode : {rf::Integration::sampled, rf::Integration::exact}) {
    auto a = rf::parse_fcl(iec, "iec", {mode, 100});
    auto b = rf::parse_fcl(fl, "fl", {mode, 100});
    ASSERT_TRUE(a) << a.message();
    ASSERT_TRUE(b) << b.message();
    rf::Workspace wa = a->make_workspace(), wb = b->make_workspace();
    std::vector<double> ya(2), yb(2);
    for (const auto& in : rt::input_vectors(a.value(), 2000)) {
      (void)a->evaluate(in, ya, wa);
      (void)b->evaluate(in, yb, wb);
      for (int o = 0; o < 2; ++o) {
        if (std::isnan(ya[o]) && std::isnan(yb[o])) continue;
        EXPECT_NEAR(ya[o], yb[o], 1e-12) << "output " << o << " at " << in[0] << "," << in[1];
      }
    }
  }
}

TEST(Fcl, NumbersAndInfiniteVertices) {
  const std::string text =
      "FUNCTION_BLOCK n VAR_INPUT x : REAL; END_VAR VAR_OUTPUT y : REAL; END_VAR\n"
      "FUZZIFY x TERM l := Triangle -inf -1.5e0 +.5; TERM r := Trapezoid -0.5 1E-1 2. inf; END_FUZZIFY\n"
      "DEFUZZIFY y TERM a := -2.5; METHOD : COGS; END_DEFUZZIFY\n"
      "RULEBLOCK RULE r1 : IF x IS l THEN y IS a; RULE r2 : IF x IS r THEN y IS a; END_RULEBLOCK END_FUNCTION_BLOCK";
  auto e = rf::parse_fcl(text);
  ASSERT_TRUE(e) << e.message();
  const auto p = e->inputs()[0].terms[0].parameters();
  EXPECT_TRUE(std::isinf(p[0]) && p[0] < 0);
  EXPECT_EQ(p[1], -1.5);
  EXPECT_EQ(p[2], 0.5);
  EXPECT_EQ(e->inputs()[0].terms[1].parameters()[1], 0.1);
  EXPECT_EQ(e->outputs()[0].terms[0].value(), -2.5);
  EXPECT_EQ(e->rule_blocks()[0].rules[1].label, "r2");
  EXPECT_TRUE(std::isinf(e->inputs()[0].minimum));  // no RANGE: no clamping
}

// The built-in rule bases are config/fuzzy, byte for byte, and load as the
// files do; an empty folder means them.
TEST(RuleBases, BuiltInCopiesAreTheShippedFiles) {
  namespace fs = std::filesystem;
  int n = 0;
  for (const auto& entry : fs::directory_iterator(RAPPORT_SOURCE_DIR "/config/fuzzy")) {
    if (entry.path().extension() != ".fcl") continue;
    const std::string name = entry.path().stem().string();
    std::ifstream in(entry.path(), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto builtin = rapport::config::builtin_rule_base(name);
    ASSERT_TRUE(builtin.has_value()) << name;
    EXPECT_EQ(*builtin, text) << name;
    auto from_file = rf::load_rule_base(RAPPORT_SOURCE_DIR "/config/fuzzy", name);
    auto compiled_in = rf::load_rule_base("", name);
    ASSERT_TRUE(from_file) << from_file.message();
    ASSERT_TRUE(compiled_in) << compiled_in.message();
    EXPECT_EQ(compiled_in->inputs().size(), from_file->inputs().size()) << name;
    ++n;
  }
  EXPECT_EQ(n, static_cast<int>(rapport::config::builtin_rule_bases().size()));
  EXPECT_GE(n, 12);
  auto missing = rf::load_rule_base("", "NoSuchSystem");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("<built-in>/NoSuchSystem.fcl"), std::string::npos) << missing.message();
  EXPECT_EQ(rf::rule_base_origin("/etc/rapportd/fuzzy", "FST1"), "/etc/rapportd/fuzzy/FST1.fcl");
}

// Issue 18, defect 12: `DEFAULT := nan` is valid FCL (fuzzylite writes it),
// but in a rule base rapportd runs it would publish NaN whenever no rule
// fires: load_rule_base refuses it, naming the output.
TEST(Fcl, ARuleBaseWithANonNumericDefaultIsRefused) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("rapport-nan-default-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ifstream in(RAPPORT_SOURCE_DIR "/config/fuzzy/RAP.fcl", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("DEFAULT := 0.000;");
  ASSERT_NE(at, std::string::npos);
  for (const char* bad : {"DEFAULT := nan;", "DEFAULT := NC;"}) {
    SCOPED_TRACE(bad);
    std::ofstream(dir / "RAP.fcl") << text.substr(0, at) << bad << text.substr(at + 17);
    ASSERT_TRUE(rf::load_fcl((dir / "RAP.fcl").string())) << "still valid FCL";
    auto e = rf::load_rule_base(dir.string(), "RAP");
    ASSERT_FALSE(e);
    EXPECT_NE(e.message().find((dir / "RAP.fcl").string()), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("DEFAULT must be a number"), std::string::npos) << e.message();
  }
  fs::remove_all(dir);
}
