// How a driver reads its own table of rapportd.toml ([source.replay],
// [link.serial]) without knowing TOML, after chrony's RCL_GetDriverOption:
// the daemon implements the reader over the file, the driver asks for its
// keys by name. Every key asked for counts as known; the daemon rejects the
// rest, so a typo in a driver's table is an error, not a silent default.
#pragma once

#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

namespace rapport::hal {

class OptionReader {
 public:
  virtual ~OptionReader() = default;

  // The primitive reads. Each leaves `out` alone and returns false when the
  // key is absent or of the wrong type (which is reported through fail()).
  // A double accepts an integer value; an integer does not accept 1.5.
  virtual bool read(const char* key, bool& out) = 0;
  virtual bool read(const char* key, std::string& out) = 0;
  virtual bool read(const char* key, double& out) = 0;
  virtual bool read(const char* key, std::int64_t& out) = 0;

  // Reports `reason` for `key`, at the key's place in the file when it is
  // there. The first failure is the one reported; later reads are ignored.
  virtual void fail(const char* key, const std::string& reason) = 0;
  virtual bool failed() const noexcept = 0;

  // Typed reads on top of the primitives; true when `out` was set.
  template <typename T>
  bool get(const char* key, T& out) {
    if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>) {
      return read(key, out);
    } else if constexpr (std::is_floating_point_v<T>) {
      double v = 0.0;
      if (!read(key, v)) return false;
      out = static_cast<T>(v);
      return true;
    } else {
      static_assert(std::is_integral_v<T>, "bool, std::string, floating-point or integer keys");
      return get_integer(key, out, static_cast<double>(std::numeric_limits<T>::min()),
                         static_cast<double>(std::numeric_limits<T>::max()));
    }
  }

  // A number that must lie in [lo, hi].
  template <typename T>
  bool get_in(const char* key, T& out, double lo, double hi) {
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      return get_integer(key, out, lo, hi);
    } else {
      if (!get(key, out)) return false;
      if (in_range(static_cast<double>(out), lo, hi)) return true;
      fail_range(key, lo, hi);
      return false;
    }
  }

  // A string that must be one of `choices`: its index, or -1 when absent or wrong.
  int get_choice(const char* key, std::span<const std::string_view> choices);
  int get_choice(const char* key, std::initializer_list<std::string_view> choices) {
    return get_choice(key, std::span<const std::string_view>(choices.begin(), choices.size()));
  }

 private:
  static bool in_range(double v, double lo, double hi) noexcept { return v >= lo && v <= hi; }
  // Exact, unlike a comparison in double, which rounds integers past 2^53.
  static bool in_range(std::int64_t v, double lo, double hi) noexcept;
  void fail_range(const char* key, double lo, double hi);

  // Every integer key comes through here. The reader's integers are 64-bit
  // (TOML's); the range is checked on that value and only then is it
  // narrowed to T. Narrowing first made 2^32 + 2 a valid 2.
  template <typename T>
  bool get_integer(const char* key, T& out, double lo, double hi) {
    std::int64_t v = 0;
    if (!read(key, v)) return false;
    if (!in_range(v, lo, hi) || !std::in_range<T>(v)) {
      fail_range(key, std::max(lo, static_cast<double>(std::numeric_limits<T>::min())),
                 std::min(hi, static_cast<double>(std::numeric_limits<T>::max())));
      return false;
    }
    out = static_cast<T>(v);
    return true;
  }
};

}  // namespace rapport::hal
