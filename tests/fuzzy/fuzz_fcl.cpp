// libFuzzer target: the FCL reader, and every engine it accepts evaluated in
// both integration modes on inputs taken from the same bytes. Built by
// run_fuzz.sh with clang++-14 -fsanitize=fuzzer,address,undefined.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "rapport/perception/fuzzy/fcl.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (auto mode : {rapport::fuzzy::Integration::sampled, rapport::fuzzy::Integration::exact}) {
    auto e = rapport::fuzzy::parse_fcl(text, "fuzz", {mode, 64});
    if (!e) {
      if (e.message().rfind("fuzz:", 0) != 0) __builtin_trap();  // every error is positioned
      return 0;
    }
    rapport::fuzzy::Workspace ws = e->make_workspace();
    std::vector<double> in(e->inputs().size()), out(e->outputs().size());
    for (std::size_t k = 0; k < 8; ++k) {
      for (std::size_t i = 0; i < in.size(); ++i) {
        const auto& v = e->inputs()[i];
        const double lo = std::isfinite(v.minimum) ? v.minimum : -10.0,
                     hi = std::isfinite(v.maximum) ? v.maximum : 10.0;
        const std::uint8_t b = size ? data[(k * 31 + i * 7) % size] : 0;
        in[i] = lo + (hi - lo) * (b / 255.0) * 1.2 - 0.1 * (hi - lo);  // a little outside too
      }
      if (e->evaluate(in, out, ws) == rapport::fuzzy::EvalStatus::bad_arguments) __builtin_trap();
    }
  }
  return 0;
}
