// rapportd --check-config finds what start-up finds (issue 18, defects 8 and
// 10): each failure start-up met only when it opened things (exit 69) is now
// exit 78 from both, with FILE:LINE:COL and the key, and no raw OpenCV text.
#include <sysexits.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "harness.hpp"

using namespace rapport::test;
namespace fs = std::filesystem;

namespace {

struct Case {
  const char* what;
  std::string toml;
  std::string expected;      // in the message, after FILE:LINE:COL
  bool sets_socket = false;  // the case is the socket: no --status-socket over it
};

}  // namespace

TEST(CheckConfig, FindsWhatStartUpWouldWithTheKeysLocation) {
  const std::string dir = temp_dir("check-config");
  fs::create_directories(dir + "/a-directory");
  std::ofstream(dir + "/garbage.xml") << "garbage\n";
  std::ofstream(dir + "/a-file") << "x\n";
  const std::string rules = "[detection]\nfuzzy_dir = \"" RAPPORT_SOURCE_DIR "/config/fuzzy\"\n";
  const std::vector<Case> cases = {
      {"a cascade that is a directory", rules + "cascade = \"" + dir + "/a-directory\"\n",
       ":3:11: [detection] cascade: face cascade '" + dir + "/a-directory': is a directory"},
      {"a cascade that is garbage", rules + "cascade = \"" + dir + "/garbage.xml\"\n",
       ":3:11: [detection] cascade: face cascade '" + dir + "/garbage.xml'"},
      {"a replay directory that is missing",
       rules + "[source]\nkind = \"replay\"\n[source.replay]\ndir = \"" + dir + "/nowhere\"\n",
       ":6:7: [source.replay] dir: recording directory '" + dir + "/nowhere' does not exist"},
      {"an Aravis calibration that is missing",
       rules + "[source]\nkind = \"aravis\"\n[source.aravis]\ncalibration = \"" + dir + "/none.yml\"\n",
       ":6:15: [source.aravis] calibration: calibration '" + dir + "/none.yml' does not exist"},
      {"a socket path of 150 characters", rules + "[status]\nsocket = \"" + dir + "/" + std::string(150, 's') + "\"\n",
       ":4:10: [status] socket: path too long for a Unix socket", true},
      {"a socket whose parent is a file", rules + "[status]\nsocket = \"" + dir + "/a-file/s.sock\"\n",
       ":4:10: [status] socket: " + dir + "/a-file is not a directory", true},
      // Cross-key checks name the key too (defect 10).
      {"min_distance_m past max_distance_m", rules + "min_distance_m = 5.0\nmax_distance_m = 1.0\n",
       ":3:18: [detection] min_distance_m must be below max_distance_m"},
      {"num_disparities not a multiple of 16", rules + "num_disparities = 40\n",
       ":3:19: [detection] stereo: num_disparities must be a positive multiple of 16"},
      {"an even block_size", rules + "block_size = 8\n", ":3:14: [detection] stereo: block_size must be odd"},
      {"a CPU past the last", rules + "[realtime.pipeline]\ncpu = 1000\n",
       ":4:7: [realtime.pipeline] cpu: no such CPU on this machine"},
      {"stage budgets past the frame", rules + "[pipeline]\nfps = 60\n", ":4:7: [pipeline] stage budgets"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    const std::string cfg = dir + "/c.toml";
    std::ofstream(cfg) << c.toml;
    const auto [check_rc, check_out] = run_command({RAPPORTD_BIN, "--config", cfg, "--check-config"});
    EXPECT_EQ(check_rc, EX_CONFIG) << check_out;
    EXPECT_NE(check_out.find(cfg + c.expected), std::string::npos) << check_out;
    EXPECT_EQ(check_out.find("OpenCV("), std::string::npos) << "raw OpenCV text: " << check_out;
    // Start-up stops at the same place, with the same code.
    std::vector<std::string> run = {RAPPORTD_BIN, "--config", cfg, "--frames", "1"};
    if (!c.sets_socket) run.insert(run.end(), {"--status-socket", dir + "/s.sock"});
    const auto [run_rc, run_out] = run_command(run);
    EXPECT_EQ(run_rc, EX_CONFIG) << run_out;
    EXPECT_NE(run_out.find(cfg + c.expected), std::string::npos) << run_out;
  }
  fs::remove_all(dir);
}
