// config/rapport.dbc against the link: the layout the C++ declares
// (can_layout.hpp's kCanMessages) is the DBC's, message by message and
// signal by signal; and the npm package candied, given the DBC file alone,
// decodes the frames the link wrote into the values the test meant to send.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "can_bus.hpp"
#include "rapport/drivers/link/can/can_layout.hpp"
#include "rapport/drivers/link/can/can_link.hpp"

namespace {

using namespace rapport;
using namespace rapport::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
using drivers::link::CanLink;
using drivers::link::CanOptions;

const fs::path kDbc = fs::path(RAPPORT_SOURCE_DIR) / "config" / "rapport.dbc";

struct DbcSignal {
  int start = 0, bits = 0;
  bool intel = false, is_signed = false;
  double factor = 0, offset = 0;
  std::string unit;
};
struct DbcMessage {
  std::uint32_t id = 0;
  int dlc = 0;
  std::string sender;
  std::map<std::string, DbcSignal> signals;
};

// BO_ and SG_ lines, the DBC grammar's two that define the layout.
std::map<std::string, DbcMessage> read_dbc(const fs::path& file) {
  std::ifstream in(file);
  EXPECT_TRUE(in) << file;
  const std::regex bo(R"(^BO_ (\d+) (\w+): (\d+) (\w+)\s*$)");
  const std::regex sg(
      R"re(^ SG_ (\w+) : (\d+)\|(\d+)@([01])([+-]) \(([-0-9.eE]+),([-0-9.eE]+)\) \[[^\]]*\] "([^"]*)" .*$)re");
  std::map<std::string, DbcMessage> out;
  DbcMessage* current = nullptr;
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, bo)) {
      DbcMessage& msg = out[m[2]];
      msg.id = static_cast<std::uint32_t>(std::stoul(m[1]));
      msg.dlc = std::stoi(m[3]);
      msg.sender = m[4];
      current = &msg;
    } else if (std::regex_match(line, m, sg)) {
      EXPECT_NE(current, nullptr) << line;
      if (!current) continue;
      DbcSignal s;
      s.start = std::stoi(m[2]), s.bits = std::stoi(m[3]);
      s.intel = m[4] == "1", s.is_signed = m[5] == "-";
      s.factor = std::stod(m[6]), s.offset = std::stod(m[7]);
      s.unit = m[8];
      EXPECT_TRUE(current->signals.emplace(m[1], s).second) << "duplicate signal: " << line;
    } else if (line.rfind(" SG_", 0) == 0 || line.rfind("BO_ ", 0) == 0) {
      ADD_FAILURE() << "unread DBC line: " << line;
    }
  }
  return out;
}

}  // namespace

TEST(CanDbc, LayoutMatchesTheShippedDbc) {
  const auto dbc = read_dbc(kDbc);
  EXPECT_EQ(dbc.size(), std::size(drivers::link::kCanMessages));
  for (const auto& spec : drivers::link::kCanMessages) {
    const auto it = dbc.find(std::string(spec.name));
    ASSERT_NE(it, dbc.end()) << spec.name;
    const DbcMessage& m = it->second;
    EXPECT_EQ(m.id, drivers::link::kCanDefaultBaseId + spec.offset) << spec.name;
    EXPECT_EQ(m.dlc, spec.dlc) << spec.name;
    EXPECT_EQ(m.sender, spec.to_controller ? "RAPPORT" : "CONTROLLER") << spec.name;
    EXPECT_EQ(m.signals.size(), spec.signals.size()) << spec.name;
    for (const auto& sig : spec.signals) {
      const auto s = m.signals.find(std::string(sig.name));
      ASSERT_NE(s, m.signals.end()) << spec.name << "." << sig.name;
      EXPECT_EQ(s->second.start, sig.start_bit) << spec.name << "." << sig.name;
      EXPECT_EQ(s->second.bits, sig.bits) << spec.name << "." << sig.name;
      EXPECT_TRUE(s->second.intel) << spec.name << "." << sig.name;  // little-endian, as the protocol
      EXPECT_EQ(s->second.is_signed, sig.is_signed) << spec.name << "." << sig.name;
      EXPECT_NEAR(s->second.factor, sig.factor, 1e-12) << spec.name << "." << sig.name;
      EXPECT_EQ(s->second.offset, 0.0) << spec.name << "." << sig.name;
      EXPECT_EQ(s->second.unit, sig.unit) << spec.name << "." << sig.name;
      EXPECT_LE(sig.start_bit + sig.bits, 8 * spec.dlc) << spec.name << "." << sig.name;
    }
  }
}

namespace {

// What the test means to send, signal by signal: an exact raw value, or a
// physical value within half a step of the scale (a tie rounds away).
struct Want {
  bool raw = false;
  double v = 0, tol = 0;
};
using Signals = std::map<std::string, Want>;
struct Expect {
  std::string name;
  Signals signals;
};
Want raw(double v) { return {true, v, 0}; }
Want near(double v, double tol) { return {false, v, tol}; }

struct Intent {
  int id;
  float interest, response, distance_m, angle_deg;
};

Signals person(const Intent& p) {
  const auto unit = [](float x) {
    return std::isnan(x) ? raw(255) : near(std::clamp(static_cast<double>(x), 0.0, 1.0), 0.002 + 1e-9);
  };
  Signals s{{"Id", raw(p.id % 256)},     {"Interest", unit(p.interest)}, {"HumanResponse", unit(p.response)},
            {"AttentionDemand", raw(0)},  // hal::Person's default: no arms seen
            {"Engagement", raw(0)},      {"HeadMotion", raw(15)}};
  const double mm = static_cast<double>(p.distance_m) * 1000.0;
  s["Distance"] = p.distance_m <= 0.f ? raw(65535) : near(std::min(mm, 65534.0), 0.5);
  s["Angle"] = std::isnan(p.angle_deg) ? raw(-128)
                                       : near(std::clamp(static_cast<double>(p.angle_deg), -63.5, 63.5), 0.25 + 1e-9);
  return s;
}

bool tool_missing(const char* tool) {
  return std::system((std::string("command -v ") + tool + " >/dev/null 2>&1").c_str()) != 0;
}

}  // namespace

TEST(CanDbc, CandiedDecodesWhatTheLinkSentFromTheDbcAlone) {
  const bool may_skip = std::getenv("RAPPORT_ALLOW_SKIP_NPM") != nullptr;
  if (tool_missing("node") || tool_missing("npm")) {
    if (may_skip) GTEST_SKIP() << "node or npm missing (RAPPORT_ALLOW_SKIP_NPM is set)";
    FAIL() << "node and npm are needed (Debian: nodejs, npm; scripts/install-deps.sh); "
              "set RAPPORT_ALLOW_SKIP_NPM to skip";
  }
  const fs::path prefix = RAPPORT_NPM_PREFIX;
  if (!fs::exists(prefix / "node_modules" / "candied" / "package.json")) {
    fs::create_directories(prefix);
    const std::string cmd = "npm install --prefix '" + prefix.string() +
                            "' --no-audit --no-fund --loglevel=error candied@2 > '" +
                            (prefix / "install.log").string() + "' 2>&1";
    if (std::system(cmd.c_str()) != 0) {
      if (may_skip) GTEST_SKIP() << "npm install candied failed, see " << (prefix / "install.log");
      FAIL() << "npm install candied failed, see " << (prefix / "install.log");
    }
  }

  // The link, driven through a short life: a heartbeat before any frame,
  // three frames (one with every kind of unknown and saturation, one empty),
  // three requests and their answers, a summary, and the heartbeat at close.
  // The controller's MOTION frames are decoded from the DBC too.
  CanBus bus;
  CanOptions o;
  o.interface = "test0";  // base_id: the default, the DBC's
  CanLink link(o, bus.opener());
  ASSERT_TRUE(link.open());
  ASSERT_TRUE(link.service());
  std::vector<Expect> want;
  want.push_back(
      {"RAPPORT_HEARTBEAT",
       {{"Version", raw(1)}, {"State", raw(0)}, {"LastSequence", raw(0)}, {"Dropped", raw(0)}, {"RxErrors", raw(0)}}});
  const std::vector<std::vector<Intent>> frames = {
      {{7, 0.8f, 0.25f, 1.5f, 12.5f}, {300, 0.f, 1.f, 3.25f, -40.f}},
      {{1, NAN, 0.5f, 0.f, NAN},
       {2, 1.5f, -0.2f, 80.f, 100.f},
       {3, 0.123f, 0.999f, 0.02f, -100.f},
       {4, 0.5f, NAN, -1.f, 0.24f}},
      {},
  };
  std::uint64_t sequence = 70'000;  // past 2^16: SCORES carry 16 bits
  for (const auto& people : frames) {
    hal::LinkFrame f;
    f.sequence = ++sequence;
    f.capture_wall_ns = 1'700'000'000'123'456'789 + static_cast<std::int64_t>(sequence) * 66'666'667;
    f.people.count = static_cast<int>(people.size());
    for (std::size_t i = 0; i < people.size(); ++i) {
      hal::Person& p = f.people.person[i];
      p.id = people[i].id, p.interest = people[i].interest, p.human_response = people[i].response;
      p.distance_m = people[i].distance_m, p.angle_deg = people[i].angle_deg;
    }
    ASSERT_TRUE(link.publish(f));
    const auto ms = static_cast<std::uint64_t>(f.capture_wall_ns / 1'000'000);
    want.push_back({"RAPPORT_FRAME_START",
                    {{"Version", raw(1)},
                     {"Sequence", raw(static_cast<double>(sequence % 65536))},
                     {"CaptureTime", raw(static_cast<double>(ms % 4294967296ULL))},
                     {"Count", raw(static_cast<double>(people.size()))}}});
    for (std::size_t i = 0; i < people.size(); ++i)
      want.push_back({"RAPPORT_PERSON_" + std::to_string(i), person(people[i])});
  }
  bus.write(frame_of(0x310, {1, 42}));
  bus.write(frame_of(0x311, {1, 43, 9, 0, 0}));
  bus.write(frame_of(0x399, {1, 44}));  // another node's: neither answered nor counted as an error
  ASSERT_TRUE(link.service());
  want.push_back({"RAPPORT_ACK", {{"Version", raw(1)}, {"Request", raw(0x30)}, {"Tag", raw(42)}, {"Result", raw(0)}}});
  hal::ActivityRequest start;
  ASSERT_TRUE(link.next_request(start));
  ASSERT_TRUE(link.answer(start, hal::RequestResult::Refused));
  want.push_back({"RAPPORT_ACK", {{"Version", raw(1)}, {"Request", raw(0x31)}, {"Tag", raw(43)}, {"Result", raw(1)}}});
  const std::vector<can_frame> motion = {frame_of(0x313, {1, 45, 1}), frame_of(0x313, {1, 46, 0})};
  for (const can_frame& f : motion) bus.write(f);
  ASSERT_TRUE(link.service());
  for (const int tag : {45, 46}) {
    hal::ActivityRequest m;
    ASSERT_TRUE(link.next_request(m));
    ASSERT_EQ(m.kind, hal::ActivityRequest::Kind::Motion);
    ASSERT_TRUE(link.answer(m, hal::RequestResult::Done));
    want.push_back({"RAPPORT_ACK",
                    {{"Version", raw(1)}, {"Request", raw(0x33)}, {"Tag", raw(tag)}, {"Result", raw(0)}}});
  }
  // A summary: two people listed of three, and every kind of saturation.
  hal::ActivitySummary summary;
  summary.number = 9;
  summary.duration_s = 7000.0;  // past 6553.5 s
  summary.people_total = 3;
  summary.count = 2;
  summary.person[0] = {260, 70'000, 0.0, 0.75, 0.125, 1.0, 0.0};  // samples saturate
  summary.person[1] = {5, 451, 451 * 0.3333, 0.3333, 0.2, 0.6, 0.1};
  ASSERT_TRUE(link.send_summary(summary));
  const Want fine = near(0.3333, 0.5 / 65534 + 1e-12), unit02 = near(0.2, 0.002 + 1e-9);
  want.push_back(
      {"RAPPORT_SUMMARY",
       {{"Version", raw(1)}, {"Activity", raw(9)}, {"Duration", raw(65535)}, {"Count", raw(2)}, {"Total", raw(3)}}});
  want.push_back({"RAPPORT_SUMMARY_PERSON_0",
                  {{"Id", raw(4)},
                   {"Samples", raw(65535)},
                   {"Mean", near(0.75, 0.5 / 65534 + 1e-12)},
                   {"Sd", near(0.125, 0.002 + 1e-9)},
                   {"Max", raw(250)},
                   {"Min", raw(0)}}});
  want.push_back({"RAPPORT_SUMMARY_PERSON_1",
                  {{"Id", raw(5)},
                   {"Samples", raw(451)},
                   {"Mean", fine},
                   {"Sd", unit02},
                   {"Max", near(0.6, 0.002 + 1e-9)},
                   {"Min", near(0.1, 0.002 + 1e-9)}}});
  link.close();
  want.push_back({"RAPPORT_HEARTBEAT",
                  {{"Version", raw(1)},
                   {"State", raw(3)},
                   {"LastSequence", raw(static_cast<double>(sequence))},
                   {"Dropped", raw(0)},
                   {"RxErrors", raw(0)}}});

  // What rapport wrote, as candump -L logs it, then what the controller did.
  auto sent = bus.read(50ms);
  ASSERT_EQ(sent.size(), want.size());
  sent.insert(sent.end(), motion.begin(), motion.end());
  want.push_back({"RAPPORT_MOTION", {{"Version", raw(1)}, {"Tag", raw(45)}, {"Moving", raw(1)}}});
  want.push_back({"RAPPORT_MOTION", {{"Version", raw(1)}, {"Tag", raw(46)}, {"Moving", raw(0)}}});
  const fs::path dir = fs::path(::testing::TempDir()) / "rapport-candied";
  fs::create_directories(dir);
  {
    std::ofstream log(dir / "link.log");
    for (const can_frame& f : sent) {
      char line[64];
      int n = std::snprintf(line, sizeof line, "(1700000000.%06d) test0 %03X#", 0, f.can_id & CAN_SFF_MASK);
      for (int b = 0; b < f.can_dlc; ++b) n += std::snprintf(line + n, sizeof line - n, "%02X", f.data[b]);
      log << line << "\n";
    }
  }
  const std::string cmd = "node '" + std::string(RAPPORT_SOURCE_DIR) + "/tests/link/candied_decode.js' '" +
                          prefix.string() + "' '" + kDbc.string() + "' '" + (dir / "link.log").string() + "' > '" +
                          (dir / "decoded.jsonl").string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;

  std::ifstream decoded(dir / "decoded.jsonl");
  std::string line;
  std::size_t i = 0;
  for (; std::getline(decoded, line); ++i) {
    ASSERT_LT(i, want.size()) << line;
    const auto j = nlohmann::json::parse(line);
    ASSERT_FALSE(j["name"].is_null()) << "the DBC has no message of id " << j["id"];
    EXPECT_EQ(j["name"].get<std::string>(), want[i].name) << "frame " << i;
    const auto& got = j["signals"];
    EXPECT_EQ(got.size(), want[i].signals.size()) << "frame " << i << ": " << line;
    for (const auto& [name, w] : want[i].signals) {
      ASSERT_TRUE(got.contains(name)) << "frame " << i << " " << want[i].name << " has no " << name;
      // candied scales with the DBC's factor; an unknown is checked raw,
      // since its VAL_ entry names a raw value.
      const double v = got[name][w.raw ? "raw" : "value"].get<double>();
      if (w.raw) EXPECT_EQ(v, w.v) << "frame " << i << " " << want[i].name << "." << name;
      else EXPECT_NEAR(v, w.v, w.tol) << "frame " << i << " " << want[i].name << "." << name;
    }
  }
  EXPECT_EQ(i, want.size());
}
