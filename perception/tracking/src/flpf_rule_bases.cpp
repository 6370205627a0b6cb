#include "rapport/perception/tracking/flpf_rule_bases.hpp"

#include <utility>

#include "rapport/perception/fuzzy/fcl.hpp"

namespace rapport::perception {

Result<FlpfRuleBases> load_flpf_rule_bases(const std::string& dir) {
  // Engines have no empty state: each is read before the set is made.
  auto load = [&dir](const char* name) { return fuzzy::load_rule_base(dir, name); };
  auto fsri = load("FSRI");
  if (!fsri) return fsri.status();
  auto fsfi = load("FSFI");
  if (!fsfi) return fsfi.status();
  auto fsc = load("FSC");
  if (!fsc) return fsc.status();
  auto fsppdi = load("FSPPDI");
  if (!fsppdi) return fsppdi.status();
  auto fsti = load("FSTI");
  if (!fsti) return fsti.status();
  return FlpfRuleBases{std::move(fsri).value(), std::move(fsfi).value(), std::move(fsc).value(),
                       std::move(fsppdi).value(), std::move(fsti).value()};
}

}  // namespace rapport::perception
