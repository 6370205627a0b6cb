// The FLPF's five rule bases (thesis Sec. 3.2.1, Fig. 3.9), as one value the
// daemon, the evaluation tool and the benchmarks load alike.
#pragma once

#include <string>

#include "rapport/hal/status.hpp"
#include "rapport/perception/fuzzy/engine.hpp"

namespace rapport::perception {

struct FlpfRuleBases {
  fuzzy::Engine fsri, fsfi, fsc, fsppdi, fsti;
};

// Reads dir/FSRI.fcl, FSFI.fcl, FSC.fcl, FSPPDI.fcl and FSTI.fcl (the
// built-in ones for an empty dir, see fuzzy::load_rule_base). Start-up only;
// an error names the file and what is wrong with it.
Result<FlpfRuleBases> load_flpf_rule_bases(const std::string& dir);

}  // namespace rapport::perception
