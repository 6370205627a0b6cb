#include "rapport/realtime/triple_buffer.hpp"

#include <gtest/gtest.h>

#include "rapport/daemon/snapshot.hpp"

namespace rt = rapport::realtime;

TEST(TripleBuffer, InitialValueBeforeAnyPublish) {
  rt::TripleBuffer<int> tb(42);
  EXPECT_FALSE(tb.has_new());
  EXPECT_EQ(tb.read(), 42);
}

TEST(TripleBuffer, ReaderSeesOnlyTheNewest) {
  rt::TripleBuffer<int> tb;
  tb.write(1);
  tb.write(2);
  tb.write(3);
  EXPECT_TRUE(tb.has_new());
  EXPECT_EQ(tb.read(), 3);
  EXPECT_FALSE(tb.has_new());
  EXPECT_EQ(tb.read(), 3);  // re-reading without a publish keeps the value
}

TEST(TripleBuffer, ReadReferenceStableUntilNextRead) {
  rt::TripleBuffer<int> tb;
  tb.write(10);
  const int& r = tb.read();
  tb.write(11);
  tb.write(12);  // the writer cycles through the two slots the reader does not hold
  EXPECT_EQ(r, 10);
  EXPECT_EQ(tb.read(), 12);
}

TEST(TripleBuffer, WriteBufferThenPublish) {
  rt::TripleBuffer<rapport::daemon::StatusSnapshot> tb;
  for (std::uint64_t i = 1; i <= 5; ++i) {
    auto& s = tb.write_buffer();
    s = {};
    s.sequence = i;
    s.processed = i * 2;
    tb.publish();
    const auto& got = tb.read();
    EXPECT_EQ(got.sequence, i);
    EXPECT_EQ(got.processed, i * 2);
  }
}
