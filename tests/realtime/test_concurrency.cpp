// Two-thread tests of the lock-free pieces. Run under TSan in CI
// (ctest -L concurrency). RAPPORT_STRESS_FRAMES sets the FrameRing stress
// length (default 10 million: ~1-2 s normally, ~15 s under TSan or ASan on
// two loaded cores; lower it if a slower CI runner needs to).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include "rapport/realtime/frame_ring.hpp"
#include "rapport/realtime/spsc_queue.hpp"
#include "rapport/realtime/triple_buffer.hpp"

namespace rt = rapport::realtime;
using rapport::hal::StereoFrame;

namespace {

std::uint64_t stress_frames() {
  if (const char* env = std::getenv("RAPPORT_STRESS_FRAMES")) {
    const auto n = std::strtoull(env, nullptr, 10);
    if (n > 0) return n;
  }
  return 10'000'000;
}

// Some work for the consumer so that the producer sometimes runs ahead
// (skips, drops) and sometimes waits on an empty ring.
void busy_for(std::uint64_t iters) {
  for (std::uint64_t i = 0; i < iters; ++i) asm volatile("" ::: "memory");
}

}  // namespace

TEST(SpscQueueConcurrency, EveryValueArrivesOnceInOrder) {
  constexpr std::uint64_t kN = 2'000'000;
  auto q = std::make_unique<rt::SpscQueue<std::uint64_t, 64>>();
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN;) {
      if (q->try_push(i)) ++i;
      else std::this_thread::yield();
    }
  });
  std::uint64_t expected = 0;
  bool ordered = true;
  while (expected < kN) {
    std::uint64_t v = 0;
    if (q->try_pop(v)) {
      ordered = ordered && v == expected;
      ++expected;
    } else {
      std::this_thread::yield();
    }
  }
  producer.join();
  EXPECT_TRUE(ordered);
  EXPECT_EQ(q->size_approx(), 0u);
}

struct Wide {
  // Every word carries the same stamp, so a torn read shows as a mismatch.
  std::uint64_t w[32];
};

TEST(TripleBufferConcurrency, ReaderNeverSeesATornValue) {
  rt::TripleBuffer<Wide> tb;
  constexpr std::uint64_t kWrites = 500'000;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t s = 1; s <= kWrites; ++s) {
      Wide& b = tb.write_buffer();
      for (auto& x : b.w) x = s;
      tb.publish();
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t torn = 0, backwards = 0, reads = 0, last = 0;
  for (;;) {
    const bool finished = done.load(std::memory_order_acquire);
    const Wide& v = tb.read();
    for (auto x : v.w) torn += x != v.w[0];
    backwards += v.w[0] < last;
    last = v.w[0];
    ++reads;
    if (finished) break;
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(last, kWrites);  // the final value is always delivered
  EXPECT_GT(reads, 1u);
}

TEST(FrameRingConcurrency, StressEveryFrameAccountedOnce) {
  const std::uint64_t n = stress_frames();
  rt::FrameRing ring(4, cv::Size{8, 8}, false);
  // One outcome tally per sequence number: each slot is written by exactly
  // one thread (dropped by the producer; skipped/delivered by the consumer),
  // each sequence is handled by exactly one party, and join() orders it all
  // before the check.
  std::vector<std::uint8_t> dropped(n, 0), seen(n, 0);
  std::atomic<bool> producer_done{false};

  std::thread producer([&] {
    for (std::uint64_t s = 0; s < n; ++s) {
      StereoFrame* f = ring.acquire_or_scratch();
      f->sequence = s;
      f->left.data[0] = static_cast<uchar>(s);  // touch the pixels like a grab would
      const bool drop = ring.is_scratch(f);
      if (drop) ++dropped[s];
      ring.publish(f);
      // A camera waits for its next exposure; a short pause after a drop
      // keeps all three outcomes common (no yield: on loaded shared cores a
      // yield can cost milliseconds).
      if (drop) busy_for(512);
      // Uneven pacing (a cheap LCG) so that drops, skips and plain
      // deliveries all happen often.
      busy_for((s * 2654435761u >> 7) & 127);
    }
    producer_done.store(true, std::memory_order_release);
  });

  std::uint64_t delivered = 0, skipped = 0, dup_or_disorder = 0, bad_pixels = 0;
  std::int64_t last = -1;
  auto on_skip = [&](const StereoFrame& f) {
    ++skipped;
    ++seen[f.sequence];
    if (static_cast<std::int64_t>(f.sequence) <= last) ++dup_or_disorder;
    last = static_cast<std::int64_t>(f.sequence);
  };
  for (std::uint64_t i = 0;; ++i) {
    StereoFrame* f = ring.acquire_latest(on_skip);
    if (f == nullptr) {
      if (producer_done.load(std::memory_order_acquire) && ring.queued_approx() == 0) break;
      if ((i & 1023) == 0) (void)ring.wait_for_frame(std::chrono::microseconds(50));
      continue;
    }
    ++delivered;
    ++seen[f->sequence];
    if (static_cast<std::int64_t>(f->sequence) <= last) ++dup_or_disorder;
    last = static_cast<std::int64_t>(f->sequence);
    bad_pixels += f->left.data[0] != static_cast<uchar>(f->sequence);
    busy_for((i * 40503u >> 5) & 255);  // sometimes slower than the producer
    ring.release(f);
  }
  producer.join();

  const auto c = ring.counters();
  EXPECT_EQ(dup_or_disorder, 0u);
  EXPECT_EQ(bad_pixels, 0u);
  EXPECT_EQ(c.produced, n);
  EXPECT_EQ(c.delivered, delivered);
  EXPECT_EQ(c.skipped, skipped);
  EXPECT_EQ(c.dropped + c.skipped + c.delivered, c.produced);
  std::uint64_t missing = 0, twice = 0, drops = 0;
  for (std::uint64_t s = 0; s < n; ++s) {
    const unsigned k = dropped[s] + seen[s];
    missing += k == 0;
    twice += k > 1;
    drops += dropped[s];
  }
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(twice, 0u);
  EXPECT_EQ(drops, c.dropped);
  // The run must actually have exercised the paths (each is common: tens of
  // thousands per run even under a sanitizer on loaded cores).
  EXPECT_GT(c.delivered, 0u);
  EXPECT_GT(c.skipped, 0u);
  EXPECT_GT(c.dropped, 0u);
  RecordProperty("frames", std::to_string(n));
  std::printf("[ stress   ] %llu frames: delivered %llu, skipped %llu, dropped %llu\n",
              static_cast<unsigned long long>(n), static_cast<unsigned long long>(c.delivered),
              static_cast<unsigned long long>(c.skipped), static_cast<unsigned long long>(c.dropped));
}

TEST(FrameRingConcurrency, FifoConsumerGetsEveryFrameInOrder) {
  // The recorder's mode: acquire_next() never skips; the producer retries
  // instead of dropping so every sequence must arrive.
  constexpr std::uint64_t kN = 200'000;
  rt::FrameRing ring(8, cv::Size{8, 8}, false);
  std::thread producer([&] {
    for (std::uint64_t s = 0; s < kN;) {
      StereoFrame* f = ring.try_acquire();
      if (f == nullptr) {
        std::this_thread::yield();
        continue;
      }
      f->sequence = s++;
      ring.publish(f);
    }
  });
  std::uint64_t expected = 0, wrong = 0;
  for (std::uint64_t i = 0; expected < kN; ++i) {
    StereoFrame* f = ring.acquire_next();
    if (f == nullptr) {
      if ((i & 255) == 0) (void)ring.wait_for_frame(std::chrono::milliseconds(1));
      else std::this_thread::yield();
      continue;
    }
    wrong += f->sequence != expected;
    ++expected;
    ring.release(f);
  }
  producer.join();
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(ring.counters().skipped, 0u);
  EXPECT_EQ(ring.counters().delivered, kN);
}

namespace {
// Paced like a camera: the consumer sleeps in wait_for_frame between frames
// and must be woken by each publish well before its timeout.
void wait_wakes_on_publish(rt::FrameRing& ring) {
  constexpr int kFrames = 200;
  std::thread producer([&] {
    for (int s = 0; s < kFrames; ++s) {
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      StereoFrame* f = ring.acquire_or_scratch();
      f->sequence = static_cast<std::uint64_t>(s);
      ring.publish(f);
    }
  });
  int got = 0, timeouts = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto accounted = [&] {
    const auto c = ring.counters();
    return static_cast<int>(c.delivered + c.skipped + c.dropped);
  };
  while (accounted() < kFrames) {
    if (!ring.wait_for_frame(std::chrono::seconds(5))) {
      ++timeouts;
      break;
    }
    if (StereoFrame* f = ring.acquire_latest()) {
      ++got;
      ring.release(f);
    }
  }
  producer.join();
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(timeouts, 0);
  EXPECT_GT(got, 0);
  // 200 frames at 0.5 ms are ~0.1 s plus sleep slack; a missed wake-up
  // would cost 5 s.
  EXPECT_LT(elapsed, std::chrono::seconds(4));
}
}  // namespace

TEST(FrameRingConcurrency, WaitForFrameWakesOnPublish) {
  rt::FrameRing ring(4, cv::Size{8, 8}, false);
  wait_wakes_on_publish(ring);
}

TEST(FrameRingConcurrency, WaitForFrameWakesOnPublishWithoutMembarrier) {
  setenv("RAPPORT_NO_MEMBARRIER", "1", 1);
  rt::FrameRing ring(4, cv::Size{8, 8}, false);
  unsetenv("RAPPORT_NO_MEMBARRIER");
  EXPECT_FALSE(ring.uses_membarrier());
  wait_wakes_on_publish(ring);
}
