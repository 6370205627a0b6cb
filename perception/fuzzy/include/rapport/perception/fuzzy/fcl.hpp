// FCL (IEC 61131-7) reader, also accepting fuzzylite's dialect: named shapes
// (TERM t := Triangle a b c;), RANGE in FUZZIFY/DEFUZZIFY, ACCU in DEFUZZIFY
// or RULEBLOCK, lower- or upper-case rule keywords.
//
// A file is accepted whole or not at all: any error gives "name:line:col:
// message" and no engine.
#pragma once

#include <string>
#include <string_view>

#include "rapport/hal/status.hpp"
#include "rapport/perception/fuzzy/engine.hpp"

namespace rapport::fuzzy {

struct FclOptions {
  Integration integration = Integration::sampled;
  int resolution = 100;  // samples per integral output (fuzzylite's default)
};

Result<Engine> parse_fcl(std::string_view text, std::string_view source_name = "<fcl>", const FclOptions& options = {});
Result<Engine> load_fcl(const std::string& path, const FclOptions& options = {});

// Rule base `name` ("FST1"): dir/NAME.fcl, or with an empty `dir` the
// built-in copy of config/fuzzy/NAME.fcl. Start-up only. Unlike any FCL
// file, a rule base rapport runs must give every output a numeric DEFAULT:
// with NAN or NC, a frame where no rule fires would publish NaN.
Result<Engine> load_rule_base(const std::string& dir, std::string_view name, const FclOptions& options = {});
// "" when every output has a numeric DEFAULT, else what load_rule_base says.
std::string non_numeric_default(const Engine& engine);
// Where load_rule_base reads it from, for messages and --check-config.
std::string rule_base_origin(const std::string& dir, std::string_view name);

}  // namespace rapport::fuzzy
