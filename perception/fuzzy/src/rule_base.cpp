// Rule bases by name: from a folder, or the copies of config/fuzzy compiled
// in (kept apart from the FCL reader, which the fuzzer builds on its own).
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

#include "rapport/config/builtin_rules.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"

namespace rapport::fuzzy {

std::string rule_base_origin(const std::string& dir, std::string_view name) {
  return (dir.empty() ? std::string("<built-in>") : dir) + "/" + std::string(name) + ".fcl";
}

std::string non_numeric_default(const Engine& engine) {
  for (const auto& o : engine.outputs())
    if (!std::isfinite(o.default_value))
      return "output " + o.name + ": DEFAULT must be a number (NAN or NC would publish NaN when no rule fires)";
  return "";
}

Result<Engine> load_rule_base(const std::string& dir, std::string_view name, const FclOptions& options) {
  const std::string origin = rule_base_origin(dir, name);
  Result<Engine> e = [&] {
    if (!dir.empty()) return load_fcl(origin, options);
    const std::optional<std::string_view> text = config::builtin_rule_base(name);
    if (!text) return Result<Engine>::error(origin + ": no such built-in rule base");
    return parse_fcl(*text, origin, options);
  }();
  if (!e) return e;
  if (const std::string why = non_numeric_default(e.value()); !why.empty())
    return Result<Engine>::error(origin + ": " + why);
  return e;
}

}  // namespace rapport::fuzzy
