// Reading one TOML table of rapportd.toml against a fixed set of keys: the
// daemon's implementation of hal::OptionReader, used for its own sections and
// handed to each driver for its [source.NAME] / [link.NAME] table.
#pragma once

#include <set>
#include <sstream>
#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "rapport/daemon/config.hpp"
#include "rapport/hal/option_reader.hpp"

namespace rapport::daemon::detail {

// Every read records the key as known, and finish() rejects what was never
// read: typos become errors. Messages read FILE:LINE:COL: [name] key: reason.
class Section final : public hal::OptionReader {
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

  bool read(const char* key, bool& out) override { return read_as<bool>(key, out, "must be true or false"); }
  bool read(const char* key, std::string& out) override { return read_as<std::string>(key, out, "must be a string"); }
  bool read(const char* key, std::int64_t& out) override {
    return read_as<std::int64_t>(key, out, "must be an integer");
  }
  bool read(const char* key, double& out) override {
    const toml::node* n = lookup(key);
    if (!n) return false;
    // value<double>, not value_exact: `fps = 10` is a fine number.
    if (auto v = n->value<double>()) {
      out = *v;
      return true;
    }
    fail(*n, key, "must be a number");
    return false;
  }

  void fail(const char* key, const std::string& reason) override {
    if (const toml::node* n = table_ ? table_->get(key) : nullptr) return fail(*n, key, reason);
    if (table_) return fail(*table_, key, reason);
    if (error_.empty()) error_ = origin_ + ": [" + name_ + "] " + key + ": " + reason;
  }
  bool failed() const noexcept override { return !error_.empty(); }

  void fail(const toml::node& n, const std::string& key, const std::string& reason) {
    if (!error_.empty()) return;
    const auto& src = n.source();
    std::ostringstream m;
    m << origin_ << ":" << src.begin.line << ":" << src.begin.column << ": [" << name_ << "] "
      << (key == name_ ? "" : key + ": ") << reason;
    error_ = m.str();
  }

  const toml::table* subtable(std::string_view key) {
    known_.emplace(key);
    if (!table_) return nullptr;
    const toml::node* n = table_->get(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail(*n, std::string(key), "must be a table");
    return n->as_table();
  }

  const toml::table* table() const noexcept { return table_; }
  bool known(std::string_view key) const { return known_.count(std::string(key)) != 0; }
  const std::string& name() const noexcept { return name_; }

  std::string finish() {
    if (error_.empty() && table_) {
      for (const auto& [k, v] : *table_) {
        if (!known(k.str())) {
          fail(v, std::string(k.str()), "unknown key");
          break;
        }
      }
    }
    return error_;
  }

 private:
  // The key's node when it is there and no error came first.
  const toml::node* lookup(const char* key) {
    known_.insert(key);
    if (!table_ || !error_.empty()) return nullptr;
    return table_->get(key);
  }
  template <typename T>
  bool read_as(const char* key, T& out, const char* reason) {
    const toml::node* n = lookup(key);
    if (!n) return false;
    if (auto v = n->value_exact<T>()) {
      out = *v;
      return true;
    }
    fail(*n, key, reason);
    return false;
  }

  std::string name_;
  const std::string& origin_;
  const toml::table* table_ = nullptr;
  std::set<std::string> known_;
  std::string error_;
};

// A message about "[section] ..." as FILE:LINE:COL: message, at the first key
// of that section the message names (else at the section's header, else
// FILE: alone when the file has no such section).
std::string located(const toml::table& root, const std::string& origin, const std::string& message);

// [detection] and [body] into c.detection; "" or the first error.
std::string read_detection(const toml::table& root, const std::string& origin, Config& c);
// [tracking]; after read_detection (it takes [body] from there).
std::string read_tracking(const toml::table& root, const std::string& origin, Config& c);
std::string read_cues(const toml::table& root, const std::string& origin, Config& c);

}  // namespace rapport::daemon::detail
