// Reading one TOML table of rapportd.toml against a fixed set of keys (shared
// by the config readers; private to the daemon).
#pragma once

#include <initializer_list>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>

#include <toml++/toml.h>

#include "rapport/daemon/config.hpp"

namespace rapport::daemon::detail {

// Reads one TOML table against a fixed set of keys. Every read records the key
// as known, and finish() rejects what was never read: typos become errors.
class Section {
 public:
  Section(const toml::table& root, std::string name, const std::string& origin)
      : name_(std::move(name)), origin_(origin) {
    if (const toml::node* n = root.get(name_)) {
      table_ = n->as_table();
      if (!table_) fail(*n, name_, "must be a table");
    }
  }
  // A nested table such as [realtime.camera]; `name` is its dotted name.
  Section(const toml::table* table, std::string name, const std::string& origin)
      : name_(std::move(name)), origin_(origin), table_(table) {}

  template <typename T>
  void get(const char* key, T& out) {
    known_.insert(key);
    if (!table_ || !error_.empty()) return;
    const toml::node* n = table_->get(key);
    if (!n) return;
    if constexpr (std::is_same_v<T, bool>) {
      if (auto v = n->value_exact<bool>()) out = *v; else fail(*n, key, "must be true or false");
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (auto v = n->value_exact<std::string>()) out = *v; else fail(*n, key, "must be a string");
    } else if constexpr (std::is_floating_point_v<T>) {
      if (auto v = n->value<double>()) out = static_cast<T>(*v); else fail(*n, key, "must be a number");
    } else {
      if (auto v = n->value_exact<int64_t>()) out = static_cast<T>(*v); else fail(*n, key, "must be an integer");
    }
  }

  // A number that must lie in [lo, hi].
  template <typename T>
  void get_in(const char* key, T& out, double lo, double hi) {
    get(key, out);
    if (!error_.empty() || !table_) return;
    if (const toml::node* n = table_->get(key)) {
      const double v = static_cast<double>(out);
      if (!(v >= lo && v <= hi)) {
        std::ostringstream m;
        m << "must be between " << lo << " and " << hi;
        fail(*n, key, m.str());
      }
    }
  }

  // A string that must be one of `choices`; returns its index, or -1 if absent.
  int get_choice(const char* key, std::initializer_list<const char*> choices) {
    std::string s;
    get(key, s);
    if (!error_.empty() || !table_ || !table_->get(key)) return -1;
    int i = 0;
    std::string list;
    for (const char* c : choices) {
      if (s == c) return i;
      list += (i ? ", " : "") + std::string(c);
      ++i;
    }
    fail(*table_->get(key), key, "must be one of " + list + " (got '" + s + "')");
    return -1;
  }

  const toml::table* subtable(const char* key) {
    known_.insert(key);
    if (!table_) return nullptr;
    const toml::node* n = table_->get(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail(*n, key, "must be a table");
    return n->as_table();
  }

  void fail(const toml::node& n, const std::string& key, const std::string& reason) {
    if (!error_.empty()) return;
    const auto& src = n.source();
    std::ostringstream m;
    m << origin_ << ":" << src.begin.line << ":" << src.begin.column << ": [" << name_ << "] "
      << (key == name_ ? "" : key + ": ") << reason;
    error_ = m.str();
  }

  std::string finish() {
    if (error_.empty() && table_) {
      for (const auto& [k, v] : *table_) {
        if (!known_.count(std::string(k.str()))) {
          fail(v, std::string(k.str()), "unknown key");
          break;
        }
      }
    }
    return error_;
  }

 private:
  std::string name_;
  const std::string& origin_;
  const toml::table* table_ = nullptr;
  std::set<std::string> known_;
  std::string error_;
};


// [detection] and [body] into c.detection; "" or the first error.
std::string read_detection(const toml::table& root, const std::string& origin, Config& c);
// [tracking]; after read_detection (it takes [body] from there).
std::string read_tracking(const toml::table& root, const std::string& origin, Config& c);

}  // namespace rapport::daemon::detail
