#include "rapport/hal/option_reader.hpp"

#include <sstream>

namespace rapport::hal {

int OptionReader::get_choice(const char* key, std::span<const std::string_view> choices) {
  std::string s;
  if (!read(key, s)) return -1;
  std::string list;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (s == choices[i]) return static_cast<int>(i);
    list += (i ? ", " : "") + std::string(choices[i]);
  }
  fail(key, "must be one of " + list + " (got '" + s + "')");
  return -1;
}

void OptionReader::fail_range(const char* key, double lo, double hi) {
  std::ostringstream m;
  m << "must be between " << lo << " and " << hi;
  fail(key, m.str());
}

}  // namespace rapport::hal
