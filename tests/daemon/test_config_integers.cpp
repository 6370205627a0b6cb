// Issue 18, defect 4: toml++ hands every integer over as 64 bits, and the
// reader narrowed it to the key's type before the range check, so a value
// 2^32 away from a valid one wrapped back to it and was accepted
// (max_clients = 4294967298 gave 2). Each integer key is tried past 32 bits.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "rapport/daemon/config.hpp"

using namespace rapport::daemon;

namespace {

struct IntegerKey {
  std::string section, key;
  std::int64_t value;  // a valid value (the default)
};

// Every integer key of the shipped file with its default, under the table it
// belongs to. toml++ reads the file, so comments, spacing and nesting are
// the parser's business, not this test's.
void collect(const toml::table& t, const std::string& section, std::vector<IntegerKey>& keys) {
  for (const auto& [key, node] : t) {
    if (const auto* sub = node.as_table())
      collect(*sub, section.empty() ? std::string(key.str()) : section + "." + std::string(key.str()), keys);
    else if (const auto* v = node.as_integer()) keys.push_back({section, std::string(key.str()), v->get()});
  }
}

std::vector<IntegerKey> integer_keys_of(const std::string& path) {
  std::vector<IntegerKey> keys;
  try {
    collect(toml::parse_file(path), "", keys);
  } catch (const toml::parse_error& e) {
    ADD_FAILURE() << path << ": " << e.description();
  }
  return keys;
}

}  // namespace

TEST(ConfigIntegers, EveryIntegerKeyRejectsValuesPastThirtyTwoBits) {
  const std::vector<IntegerKey> keys = integer_keys_of(RAPPORT_SOURCE_DIR "/config/rapportd.toml");
  std::set<std::string> found;
  for (const IntegerKey& k : keys) found.insert(k.section + "." + k.key);
  // The examples, so a change to the file cannot empty the loop.
  for (const char* name :
       {"status.max_clients", "realtime.pipeline.priority", "realtime.camera.cpu", "detection.max_windows",
        "detection.uniqueness_ratio", "pipeline.ring_buffers", "tracking.particles", "record.buffers"})
    EXPECT_EQ(found.count(name), 1u) << name << " is not among the integer keys found";

  constexpr std::int64_t k32 = std::int64_t{1} << 32;
  for (const IntegerKey& k : keys) {
    const std::string head = "[" + k.section + "]\n" + k.key + " = ";
    {
      auto ok = parse_config(head + std::to_string(k.value) + "\n", "test.toml");
      EXPECT_TRUE(ok) << k.section << "." << k.key << " = " << k.value << ": " << ok.message();
    }
    for (const std::int64_t v : {k.value + k32, k.value - k32, k.value + 2 * k32, k.value + (k32 << 20),
                                 std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::min()}) {
      const std::string text = head + std::to_string(v) + "\n";
      auto r = parse_config(text, "test.toml");
      if (r) {
        ADD_FAILURE() << "accepted:\n" << text;
        continue;
      }
      const std::string& msg = r.message();
      EXPECT_EQ(msg.rfind("test.toml:2:", 0), 0u) << text << "message: " << msg;
      EXPECT_NE(msg.find("[" + k.section + "] " + k.key + ": "), std::string::npos) << text << "message: " << msg;
    }
  }
}

TEST(ConfigIntegers, SixtyFourBitKeysKeepTheirWidth) {
  // The synthetic seed is 64-bit: a value past 2^32 is a different seed, not
  // an error, and nothing narrows it; negatives and values past the range
  // are still errors.
  auto r = parse_config("[source.synthetic]\nseed = 4294967297\n", "test.toml");
  ASSERT_TRUE(r) << r.message();
  auto neg = parse_config("[source.synthetic]\nseed = -4294967295\n", "test.toml");
  ASSERT_FALSE(neg);
  EXPECT_NE(neg.message().find("test.toml:2:"), std::string::npos) << neg.message();
  EXPECT_NE(neg.message().find("[source.synthetic] seed: "), std::string::npos) << neg.message();
}
