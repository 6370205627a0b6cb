// The rule bases of config/fuzzy, compiled in: what an empty fuzzy_dir
// means (see fuzzy::load_rule_base).
#pragma once

#include <optional>
#include <span>
#include <string_view>

namespace rapport::config {

struct BuiltinFile {
  std::string_view name;  // "FST1" for config/fuzzy/FST1.fcl
  std::string_view text;
};

std::span<const BuiltinFile> builtin_rule_bases() noexcept;
std::optional<std::string_view> builtin_rule_base(std::string_view name) noexcept;

}  // namespace rapport::config
