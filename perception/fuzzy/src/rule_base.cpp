// Rule bases by name: from a folder, or the copies of config/fuzzy compiled
// in (kept apart from the FCL reader, which the fuzzer builds on its own).
#include <optional>
#include <string>
#include <string_view>

#include "rapport/config/builtin_rules.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"

namespace rapport::fuzzy {

std::string rule_base_origin(const std::string& dir, std::string_view name) {
  return (dir.empty() ? std::string("<built-in>") : dir) + "/" + std::string(name) + ".fcl";
}

Result<Engine> load_rule_base(const std::string& dir, std::string_view name, const FclOptions& options) {
  if (!dir.empty()) return load_fcl(rule_base_origin(dir, name), options);
  const std::optional<std::string_view> text = config::builtin_rule_base(name);
  if (!text) return Result<Engine>::error(rule_base_origin(dir, name) + ": no such built-in rule base");
  return parse_fcl(*text, rule_base_origin(dir, name), options);
}

}  // namespace rapport::fuzzy
