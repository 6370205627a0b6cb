#include "rapport/perception/fuzzy/blend.hpp"

namespace rapport::fuzzy {

Result<DistanceBlend> DistanceBlend::from(const Engine& engine, std::string_view input, std::string_view near_term,
                                          std::string_view far_term, bool normalized) {
  const int i = engine.input_index(input);
  if (i < 0)
    return Result<DistanceBlend>::error("engine '" + engine.name() + "' has no input '" + std::string(input) + "'");
  const InputVariable& v = engine.inputs()[static_cast<std::size_t>(i)];
  const int n = v.term_index(near_term), f = v.term_index(far_term);
  if (n < 0 || f < 0)
    return Result<DistanceBlend>::error("input '" + v.name + "' lacks term '" +
                                        std::string(n < 0 ? near_term : far_term) + "'");
  return DistanceBlend(v.terms[static_cast<std::size_t>(n)], v.terms[static_cast<std::size_t>(f)], normalized);
}

}  // namespace rapport::fuzzy
