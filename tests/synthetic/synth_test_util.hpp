// Helpers shared by the synthetic-world tests.
#pragma once

#include <string>

#include <fstream>
#include <optional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"

namespace rapport::drivers::synthetic::testing {

inline Scenario parse_or_die(const std::string& toml) {
  auto r = parse_scenario(toml, "test.toml", ".");
  EXPECT_TRUE(r.is_ok()) << r.message();
  return r ? r.value() : Scenario{};
}

// Renders frame `index` of `sc` (no pacing) into `out`.
inline void render_frame(const Scenario& sc, hal::StereoFrame& out, std::uint64_t index = 0,
                         std::optional<std::uint64_t> seed = std::nullopt) {
  SyntheticSource src(sc, {Pacing::AsFastAsPossible, seed, 0});
  ASSERT_TRUE(src.open().is_ok()) << src.last_error();
  ASSERT_EQ(src.render(index, out), hal::GrabStatus::Ok);
}

inline bool shared_dir_present() { return std::ifstream(std::string(RAPPORT_SHARED_DIR) + "/README.md").good(); }

}  // namespace rapport::drivers::synthetic::testing
