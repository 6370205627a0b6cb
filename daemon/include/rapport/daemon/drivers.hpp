// The daemon's driver tables: the camera sources ([source]) and the robot
// links ([link]). A table is a list of hal::DriverEntry lines
// (rapport/hal/driver_entry.hpp); the daemon's configuration holds only
// the chosen name and each driver's opaque options (DriverChoice), so a new
// driver is its folder plus one line in daemon/src/sources.cpp or links.cpp.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "rapport/daemon/config.hpp"
#include "rapport/hal/driver_entry.hpp"

namespace rapport::daemon {

template <typename Device>
class DriverTable {
 public:
  using Entry = hal::DriverEntry<Device>;

  // `section` names the TOML table and the command-line switch: "source", "link".
  constexpr DriverTable(std::string_view section, std::span<const Entry> entries) noexcept
      : section_(section), entries_(entries) {}

  std::string_view section() const noexcept { return section_; }
  std::span<const Entry> entries() const noexcept { return entries_; }

  const Entry* find(std::string_view name) const noexcept {
    for (const Entry& e : entries_)
      if (e.name == name) return &e;
    return nullptr;
  }

  // "synthetic, replay, aravis": for messages.
  std::string names() const {
    std::string s;
    for (const Entry& e : entries_) s += (s.empty() ? "" : ", ") + std::string(e.name);
    return s;
  }

  // Chooses `kind` and sets every driver's options to its defaults.
  void reset(DriverChoice& choice, std::string_view kind) const {
    choice.kind = kind;
    choice.options.clear();
    for (const Entry& e : entries_) choice.options.emplace(e.name, e.defaults());
  }

  // `NAME[:ARG]`: chooses NAME and hands it ARG ("" without one). A driver
  // that takes no argument rejects one. On failure nothing changes.
  Status select(DriverChoice& choice, const std::string& spec) const {
    const auto colon = spec.find(':');
    const std::string name = spec.substr(0, colon);
    const std::string arg = colon == std::string::npos ? "" : spec.substr(colon + 1);
    const std::string what = "--" + std::string(section_) + " '" + spec + "': ";
    const Entry* e = find(name);
    if (!e)
      return Status::error(what + "unknown " + std::string(section_) + " '" + name + "' (known: " + names() + ")");
    if (e->apply_arg) {
      std::any updated = options(std::as_const(choice), *e);
      if (Status s = e->apply_arg(updated, arg); !s) return Status::error(what + s.message());
      options(choice, *e) = std::move(updated);
    } else if (colon != std::string::npos) {
      return Status::error(what + name + " takes no argument");
    }
    choice.kind = name;
    return Status::ok();
  }

  // `--fast`: every driver that paces itself stops pacing.
  void run_fast(DriverChoice& choice) const {
    for (const Entry& e : entries_)
      if (e.run_fast) e.run_fast(options(choice, e));
  }

  // The chosen driver exists and has what it needs: "[source.replay] dir: required ...".
  Status check(const DriverChoice& choice) const {
    const Entry* e = find(choice.kind);
    if (!e)
      return Status::error("[" + std::string(section_) + "] kind: '" + choice.kind + "' is not one of " + names());
    if (Status s = e->check(options(choice, *e)); !s)
      return Status::error("[" + std::string(section_) + "." + choice.kind + "] " + s.message());
    return Status::ok();
  }

  // --check-config: what the chosen driver reads at start-up, read and
  // checked: "[source.replay] dir: ...".
  Status validate(const DriverChoice& choice) const {
    if (Status s = check(choice); !s) return s;
    const Entry* e = find(choice.kind);
    if (!e->validate) return Status::ok();
    if (Status s = e->validate(options(choice, *e)); !s)
      return Status::error("[" + std::string(section_) + "." + choice.kind + "] " + s.message());
    return Status::ok();
  }

  // What the chosen driver reads at start-up (--check-config lists it).
  std::vector<std::string> files(const DriverChoice& choice) const {
    const Entry* e = find(choice.kind);
    return e && e->files ? e->files(options(choice, *e)) : std::vector<std::string>{};
  }

  // The chosen driver's device, not yet opened.
  Result<std::unique_ptr<Device>> create(const DriverChoice& choice, const hal::DriverContext& context) const {
    if (Status s = check(choice); !s) return s;
    const Entry* e = find(choice.kind);
    return e->create(options(choice, *e), context);
  }

 private:
  // A choice built for another table (or by hand) may lack an entry: the
  // driver's defaults then stand in.
  static std::any& options(DriverChoice& choice, const Entry& e) {
    auto it = choice.options.find(e.name);
    if (it == choice.options.end()) it = choice.options.emplace(e.name, e.defaults()).first;
    return it->second;
  }
  static std::any options(const DriverChoice& choice, const Entry& e) {
    const auto it = choice.options.find(e.name);
    return it == choice.options.end() ? e.defaults() : it->second;
  }

  std::string_view section_;
  std::span<const Entry> entries_;
};

// The built-in tables (daemon/src/sources.cpp, daemon/src/links.cpp).
const DriverTable<hal::FrameSource>& source_table() noexcept;
const DriverTable<hal::RobotLink>& link_table() noexcept;

// The configured robot link, not yet opened; null for kind "none".
Result<std::unique_ptr<hal::RobotLink>> make_link(const Config& config);

}  // namespace rapport::daemon
