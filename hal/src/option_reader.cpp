#include "rapport/hal/option_reader.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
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

namespace {

// 2^63 as a double, exactly; doubles below it convert to int64 safely.
constexpr double kTwo63 = 9223372036854775808.0;

// Integral bounds in full ("between 0 and 4294967295", not "4.29497e+09").
void put_number(std::ostringstream& m, double v) {
  if (v == std::floor(v) && v > -kTwo63 && v < kTwo63) m << static_cast<std::int64_t>(v);
  else m << v;
}

}  // namespace

bool OptionReader::in_range(std::int64_t v, double lo, double hi) noexcept {
  if (!(lo <= hi)) return false;
  // The bounds as integers: the smallest at or above lo, the largest at or
  // below hi, clamped to what an int64 holds.
  if (lo >= kTwo63 || hi < -kTwo63) return false;
  const std::int64_t lo_i = lo <= -kTwo63 ? std::numeric_limits<std::int64_t>::min()
                                          : static_cast<std::int64_t>(std::ceil(lo));
  const std::int64_t hi_i = hi >= kTwo63 ? std::numeric_limits<std::int64_t>::max()
                                         : static_cast<std::int64_t>(std::floor(hi));
  return v >= lo_i && v <= hi_i;
}

void OptionReader::fail_range(const char* key, double lo, double hi) {
  std::ostringstream m;
  m << "must be between ";
  put_number(m, lo);
  m << " and ";
  put_number(m, hi);
  fail(key, m.str());
}

}  // namespace rapport::hal
