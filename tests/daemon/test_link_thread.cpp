// LinkThread against a link registered here, in a driver table of the test's
// own: a link that can be held in publish(), made to fail its opens and
// publishes, and that records what it was given. Two threads: this one is
// the pipeline, offering frames; CI runs it under TSan (label concurrency).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "link_thread.hpp"
#include "rapport/daemon/drivers.hpp"
#include "rapport/hal/clock.hpp"
#include "rapport/realtime/alloc_counter.hpp"

namespace {

using namespace rapport;
using namespace rapport::daemon;
using namespace std::chrono_literals;

// What the test steers and sees of the link; shared with the link object,
// which the LinkThread owns.
struct Probe {
  std::atomic<int> open_failures{0};     // the next N open() calls fail
  std::atomic<int> publish_failures{0};  // the next N publish() calls fail
  std::atomic<bool> held{false};         // publish() waits while set
  std::atomic<bool> in_publish{false};
  std::atomic<int> opens{0}, closes{0};
  std::mutex mutex;
  std::vector<std::uint64_t> sequences;  // published, in order
  // The controller's side: requests the link "reads" (next_request() hands
  // them out), and the answers and summaries it was given to send.
  std::vector<hal::ActivityRequest> incoming;
  std::vector<std::pair<std::uint8_t, hal::RequestResult>> answers;  // tag, result
  std::vector<std::uint16_t> summaries;                              // their numbers
  std::atomic<int> summary_failures{0};

  std::vector<std::uint64_t> published() {
    std::lock_guard<std::mutex> lock(mutex);
    return sequences;
  }
  void request(std::uint8_t tag) {
    hal::ActivityRequest r;
    r.kind = hal::ActivityRequest::Kind::Stop;
    r.tag = tag;
    std::lock_guard<std::mutex> lock(mutex);
    incoming.push_back(r);
  }
  template <typename T>
  std::vector<T> copy(const std::vector<T>& v) {
    std::lock_guard<std::mutex> lock(mutex);
    return v;
  }
};

class TestLink final : public hal::RobotLink {
 public:
  explicit TestLink(Probe* p) : p_(p) {}
  std::string_view kind() const noexcept override { return "test"; }
  Status open() override {
    if (p_->open_failures.load() > 0) {
      p_->open_failures.fetch_sub(1);
      return Status::error("controller not answering");
    }
    p_->opens.fetch_add(1);
    return Status::ok();
  }
  Status publish(const hal::LinkFrame& f) noexcept override {
    p_->in_publish.store(true);
    while (p_->held.load()) std::this_thread::sleep_for(1ms);
    p_->in_publish.store(false);
    if (p_->publish_failures.load() > 0) {
      p_->publish_failures.fetch_sub(1);
      return Status::error("write timed out");
    }
    std::lock_guard<std::mutex> lock(p_->mutex);
    p_->sequences.push_back(f.sequence);
    return Status::ok();
  }
  void close() noexcept override { p_->closes.fetch_add(1); }
  bool next_request(hal::ActivityRequest& out) noexcept override {
    std::lock_guard<std::mutex> lock(p_->mutex);
    if (p_->incoming.empty()) return false;
    out = p_->incoming.front();
    p_->incoming.erase(p_->incoming.begin());
    return true;
  }
  Status answer(const hal::ActivityRequest& r, hal::RequestResult result) noexcept override {
    std::lock_guard<std::mutex> lock(p_->mutex);
    p_->answers.emplace_back(r.tag, result);
    return Status::ok();
  }
  Status send_summary(const hal::ActivitySummary& s) noexcept override {
    if (p_->summary_failures.load() > 0) {
      p_->summary_failures.fetch_sub(1);
      return Status::error("write timed out");
    }
    std::lock_guard<std::mutex> lock(p_->mutex);
    p_->summaries.push_back(s.number);
    return Status::ok();
  }

 private:
  Probe* p_;
};

// The test's link driver: what a real one in drivers/link/ looks like.
struct TestLinkDriver {
  using Device = hal::RobotLink;
  struct Options {
    Probe* probe = nullptr;
  };
  static constexpr std::string_view kName = "test";
  static void parse(hal::OptionReader&, Options&) {}
  static Result<std::unique_ptr<hal::RobotLink>> create(const Options& o, const hal::DriverContext&) {
    if (!o.probe) return Status::error("no probe");
    return std::unique_ptr<hal::RobotLink>(std::make_unique<TestLink>(o.probe));
  }
};

constexpr hal::LinkEntry kTestLinks[] = {hal::driver_entry<TestLinkDriver>()};
constexpr DriverTable<hal::RobotLink> kTestTable{"link", kTestLinks};

template <typename Pred>
bool eventually(Pred pred, std::chrono::milliseconds limit = 5s) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

hal::LinkFrame frame(std::uint64_t sequence) {
  hal::LinkFrame f;
  f.sequence = sequence;
  f.people.count = 1;
  f.people.person[0].id = static_cast<std::int32_t>(sequence);
  return f;
}

class LinkThreadTest : public ::testing::Test {
 protected:
  std::unique_ptr<LinkThread> make(double retry_s) {
    DriverChoice choice;
    kTestTable.reset(choice, "test");
    choice.options_of<TestLinkDriver::Options>("test").probe = &probe;
    auto link = kTestTable.create(choice, {});
    EXPECT_TRUE(link) << link.message();
    return std::make_unique<LinkThread>(std::move(link.value()), retry_s);
  }
  bool up(const LinkThread& t) { return t.counters().state == LinkState::Up; }

  Probe probe;
};

TEST_F(LinkThreadTest, OfferNeverWaitsForABlockedLinkAndCountsDrops) {
  auto t = make(1.0);
  probe.held = true;
  t->start();
  ASSERT_TRUE(eventually([&] { return up(*t); }));
  ASSERT_TRUE(t->offer(frame(1)));
  ASSERT_TRUE(eventually([&] { return probe.in_publish.load(); }));  // stuck in publish(1)

  // The link takes nothing more, yet every offer returns: the queue fills, then drops.
  constexpr std::uint64_t kOffers = 1000;
  std::uint64_t accepted = 0;
  realtime::AllocationScope allocations;
  for (std::uint64_t s = 2; s <= kOffers; ++s) accepted += t->offer(frame(s)) ? 1 : 0;
  EXPECT_EQ(allocations.count(), 0u);
  EXPECT_EQ(accepted, LinkThread::kQueueFrames);
  LinkCounters c = t->counters();
  EXPECT_EQ(c.offered, kOffers);
  EXPECT_EQ(c.dropped, kOffers - 1 - LinkThread::kQueueFrames);
  EXPECT_EQ(c.published, 0u);

  // Released, it publishes what it queued, oldest first.
  probe.held = false;
  ASSERT_TRUE(eventually([&] { return t->counters().published == 1 + LinkThread::kQueueFrames; }));
  std::vector<std::uint64_t> expected;
  for (std::uint64_t s = 1; s <= 1 + LinkThread::kQueueFrames; ++s) expected.push_back(s);
  EXPECT_EQ(probe.published(), expected);
  t->request_stop();
  t->join();
  c = t->counters();
  EXPECT_EQ(c.offered, c.published + c.dropped);
  EXPECT_EQ(c.errors, 0u);
  EXPECT_EQ(c.state, LinkState::Stopped);
  EXPECT_EQ(probe.closes.load(), 1);
}

TEST_F(LinkThreadTest, BackFromAStallItDropsTheStaleBacklogAndSendsTheFreshest) {
  auto t = make(1.0);
  probe.held = true;
  t->start();
  ASSERT_TRUE(eventually([&] { return up(*t); }));
  const std::int64_t now = hal::wall_ns();
  auto captured = [](std::uint64_t s, std::int64_t at) {
    hal::LinkFrame f = frame(s);
    f.capture_wall_ns = at;
    return f;
  };
  ASSERT_TRUE(t->offer(captured(1, now - 3'000'000'000)));
  ASSERT_TRUE(eventually([&] { return probe.in_publish.load(); }));  // stuck in publish(1)
  // Captured while the link was stuck: 2..9 two seconds ago, 10 and 11 now.
  for (std::uint64_t s = 2; s <= 9; ++s) ASSERT_TRUE(t->offer(captured(s, now - 2'000'000'000)));
  ASSERT_TRUE(t->offer(captured(10, now)));
  ASSERT_TRUE(t->offer(captured(11, now)));
  probe.held = false;
  ASSERT_TRUE(eventually([&] { return t->counters().published == 3; }));
  EXPECT_EQ(probe.published(), (std::vector<std::uint64_t>{1, 10, 11}));
  EXPECT_EQ(t->counters().dropped, 8u);
  // The last one queued goes out whatever its age: nothing newer replaces it.
  ASSERT_TRUE(t->offer(captured(12, now - 2'000'000'000)));
  ASSERT_TRUE(eventually([&] { return t->counters().published == 4; }));
}

TEST_F(LinkThreadTest, FramesArriveInOrderUnderLoad) {
  auto t = make(1.0);
  t->start();
  ASSERT_TRUE(eventually([&] { return up(*t); }));
  // Faster than the link at times, so some are dropped; the rest keep their order.
  constexpr std::uint64_t kOffers = 20000;
  for (std::uint64_t s = 1; s <= kOffers; ++s) {
    (void)t->offer(frame(s));
    if (s % 64 == 0) std::this_thread::yield();
  }
  ASSERT_TRUE(eventually([&] {
    const LinkCounters c = t->counters();
    return c.published + c.dropped == kOffers;
  }));
  ASSERT_TRUE(t->offer(frame(kOffers + 1)));  // drained: there is room again
  ASSERT_TRUE(eventually([&] {
    const std::vector<std::uint64_t> got = probe.published();
    return !got.empty() && got.back() == kOffers + 1;
  }));
  t->request_stop();
  t->join();
  const std::vector<std::uint64_t> got = probe.published();
  const LinkCounters c = t->counters();
  EXPECT_EQ(got.size(), c.published);
  for (std::size_t i = 1; i < got.size(); ++i) ASSERT_LT(got[i - 1], got[i]) << "at " << i;
  EXPECT_EQ(c.offered, kOffers + 1);
  EXPECT_EQ(c.offered, c.published + c.dropped);
}

TEST_F(LinkThreadTest, AFailingLinkIsReopenedEveryRetry) {
  probe.open_failures = 2;
  auto t = make(0.02);
  t->start();
  ASSERT_TRUE(eventually([&] { return up(*t); }));
  LinkCounters c = t->counters();
  EXPECT_EQ(c.errors, 2u);
  EXPECT_EQ(c.opens, 1u);

  // A failed publish closes the link; it comes back and carries on.
  probe.publish_failures = 1;
  ASSERT_TRUE(t->offer(frame(1)));
  ASSERT_TRUE(eventually([&] { return t->counters().opens == 2 && up(*t); }));
  EXPECT_EQ(probe.closes.load(), 1);
  ASSERT_TRUE(t->offer(frame(2)));
  ASSERT_TRUE(eventually([&] { return t->counters().published == 1; }));
  EXPECT_EQ(probe.published(), std::vector<std::uint64_t>{2});
  t->request_stop();
  t->join();
  c = t->counters();
  EXPECT_EQ(c.errors, 3u);
  EXPECT_EQ(c.offered, 2u);
  EXPECT_EQ(c.dropped, 1u);  // the frame whose publish failed
}

TEST_F(LinkThreadTest, FramesOfferedWhileDownAreDroppedNotReplayed) {
  probe.open_failures = 1'000'000;
  auto t = make(0.05);
  t->start();
  ASSERT_TRUE(eventually([&] { return t->counters().errors >= 1; }));
  for (std::uint64_t s = 1; s <= 5; ++s) ASSERT_TRUE(t->offer(frame(s)));
  ASSERT_TRUE(eventually([&] { return t->counters().dropped == 5; }));
  probe.open_failures = 0;
  ASSERT_TRUE(eventually([&] { return up(*t); }));
  ASSERT_TRUE(t->offer(frame(6)));
  ASSERT_TRUE(eventually([&] { return t->counters().published == 1; }));
  EXPECT_EQ(probe.published(), std::vector<std::uint64_t>{6});
}

TEST_F(LinkThreadTest, StopIsPromptWhileWaitingToReopen) {
  probe.open_failures = 1'000'000;
  auto t = make(3600.0);
  t->start();
  ASSERT_TRUE(eventually([&] { return t->counters().state == LinkState::Down; }));
  const auto t0 = std::chrono::steady_clock::now();
  t->request_stop();
  t->join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  EXPECT_EQ(t->counters().state, LinkState::Stopped);
  EXPECT_EQ(probe.closes.load(), 0);  // never opened, never closed
}

TEST_F(LinkThreadTest, StopIsPromptWithABacklogAndDropsIt) {
  auto t = make(1.0);
  probe.held = true;
  t->start();
  ASSERT_TRUE(eventually([&] { return up(*t); }));
  for (std::uint64_t s = 1; s <= 10; ++s) ASSERT_TRUE(t->offer(frame(s)));
  ASSERT_TRUE(eventually([&] { return probe.in_publish.load(); }));
  t->request_stop();
  probe.held = false;  // the publish in progress finishes; the backlog is not sent
  const auto t0 = std::chrono::steady_clock::now();
  t->join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  const LinkCounters c = t->counters();
  EXPECT_EQ(c.published, 1u);
  EXPECT_EQ(c.dropped, 9u);
  EXPECT_EQ(probe.closes.load(), 1);
}

TEST_F(LinkThreadTest, StopIsPromptWhenIdle) {
  auto t = make(1.0);
  t->start();
  ASSERT_TRUE(eventually([&] { return up(*t); }));
  std::this_thread::sleep_for(20ms);  // asleep on the bell
  const auto t0 = std::chrono::steady_clock::now();
  t->request_stop();
  t->join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
}

}  // namespace

// This thread plays the status thread too: it takes the requests and answers.
TEST_F(LinkThreadTest, RequestsReachTheStatusSideAndItsAnswersAndSummariesTheLink) {
  auto t = make(0.02);
  t->start();
  ASSERT_TRUE(eventually([&] { return up(*t); }));
  // More than the daemon's queue holds: the rest are answered Busy at once.
  for (std::uint8_t tag = 1; tag <= LinkThread::kQueueRequests + 2; ++tag) probe.request(tag);
  ASSERT_TRUE(t->offer(frame(1)));  // the link reads the line when it publishes
  ASSERT_TRUE(eventually([&] { return probe.copy(probe.answers).size() == 2; }));
  EXPECT_EQ(probe.copy(probe.answers)[0], std::make_pair(std::uint8_t{5}, hal::RequestResult::Busy));
  hal::ActivityRequest r;
  std::vector<std::uint8_t> taken;
  ASSERT_TRUE(eventually([&] {
    while (t->take_request(r)) taken.push_back(r.tag);
    return taken.size() == LinkThread::kQueueRequests;
  }));
  EXPECT_EQ(taken, (std::vector<std::uint8_t>{1, 2, 3, 4}));
  for (const std::uint8_t tag : taken) {
    r.tag = tag;
    t->answer(r, tag == 1 ? hal::RequestResult::Done : hal::RequestResult::Refused);
  }
  hal::ActivitySummary s;
  s.number = 77;
  ASSERT_TRUE(t->send_summary(s));
  ASSERT_TRUE(eventually([&] { return probe.copy(probe.summaries).size() == 1; }));
  const auto answers = probe.copy(probe.answers);
  ASSERT_EQ(answers.size(), 6u);
  EXPECT_EQ(answers[2], std::make_pair(std::uint8_t{1}, hal::RequestResult::Done));
  EXPECT_EQ(answers[5], std::make_pair(std::uint8_t{4}, hal::RequestResult::Refused));
  EXPECT_EQ(probe.copy(probe.summaries)[0], 77);
  t->request_stop();
  t->join();
  const LinkCounters c = t->counters();
  EXPECT_EQ(c.requests, 6u);
  EXPECT_EQ(c.requests_busy, 2u);
  EXPECT_EQ(c.summaries_sent, 1u);
  EXPECT_EQ(c.answers_lost + c.summaries_lost, 0u);
}

TEST_F(LinkThreadTest, ASummaryWaitsForTheLinkToComeBackAndTheNewestWins) {
  auto t = make(0.05);
  t->start();
  ASSERT_TRUE(eventually([&] { return up(*t); }));
  // The summary's send fails: the link closes, and the summary is kept.
  probe.summary_failures = 1;
  probe.open_failures = 1'000'000;
  hal::ActivitySummary s;
  s.number = 1;
  ASSERT_TRUE(t->send_summary(s));
  ASSERT_TRUE(eventually([&] { return t->counters().state == LinkState::Down; }));
  s.number = 2;
  ASSERT_TRUE(t->send_summary(s));
  s.number = 3;
  ASSERT_TRUE(t->send_summary(s));
  hal::ActivityRequest r;
  r.tag = 9;
  t->answer(r, hal::RequestResult::Done);  // for a connection that is gone
  ASSERT_TRUE(eventually([&] { return t->counters().answers_lost == 1; }));
  probe.open_failures = 0;
  ASSERT_TRUE(eventually([&] { return up(*t); }));
  ASSERT_TRUE(t->offer(frame(1)));
  ASSERT_TRUE(eventually([&] { return !probe.copy(probe.summaries).empty(); }));
  t->request_stop();
  t->join();
  EXPECT_EQ(probe.copy(probe.summaries), std::vector<std::uint16_t>{3});
  EXPECT_TRUE(probe.copy(probe.answers).empty());
  const LinkCounters c = t->counters();
  EXPECT_EQ(c.summaries_sent, 1u);
  EXPECT_EQ(c.summaries_lost, 2u);  // 1 and 2, replaced while the link was down
}
