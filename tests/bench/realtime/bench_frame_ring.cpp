// FrameRing beside its peers: boost::lockfree::spsc_queue and a mutex +
// condition-variable queue. For fairness every transport carries the same
// handles (indices of preallocated 8x8 StereoFrames) through the same cycle:
//   producer: acquire a free buffer -> write it -> publish
//   consumer: take the oldest      -> read it  -> release to the free list
// so the peers get a free-list return path just like FrameRing (two queues).
// Lock-free transports spin with the same backoff; the mutex queue blocks on
// its condition variables, which is how such a queue is used.
//
// Throughput: two threads move kFramesPerIter frames per iteration.
// Latency: the producer publishes one frame every ~20 us (queue mostly
// empty) and the consumer records now - publish time; "FrameRingWait" is the
// consumer sleeping in wait_for_frame() as the pipeline does.
// RAPPORT_BENCH_RT=1 runs the two threads SCHED_FIFO on separate CPUs.
// Single-thread: try_push + try_pop of a FrameReport (~500 B POD).
//
// A summary with the ratios against boost and the mutex queue is printed at
// the end.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <boost/lockfree/spsc_queue.hpp>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "rapport/daemon/snapshot.hpp"
#include "rapport/realtime/budget_scheduler.hpp"
#include "rapport/realtime/frame_ring.hpp"
#include "rapport/realtime/rt_setup.hpp"
#include "rapport/realtime/spsc_queue.hpp"

namespace rt = rapport::realtime;
using rapport::hal::StereoFrame;

namespace {

constexpr std::uint64_t kFramesPerIter = 100'000;
constexpr std::uint64_t kLatencySamples = 2'000;
const cv::Size kSize{8, 8};

inline void cpu_relax() noexcept {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Spin a little, then yield: the same policy for every lock-free transport.
template <typename F>
auto spin_until(F&& try_get) {
  for (unsigned n = 0;; ++n) {
    if (auto* p = try_get()) return p;
    if (n < 128) cpu_relax();
    else std::this_thread::yield();
  }
}

// RAPPORT_BENCH_RT=1: run the two benchmark threads as the daemon would,
// SCHED_FIFO and pinned to different CPUs (consumer 0, producer 1), so that
// other load on shared cores does not decide the result. Needs privileges;
// the threads go back to normal scheduling afterwards.
bool bench_rt() {
  static const bool on = [] {
    const char* e = std::getenv("RAPPORT_BENCH_RT");
    return e != nullptr && e[0] == '1';
  }();
  return on;
}

void bench_thread_setup(int cpu) {
  if (!bench_rt()) return;
  rt::ThreadRtConfig cfg;
  cfg.enable_fifo = true;
  cfg.priority = 10;
  cfg.cpu = cpu;
  if (const rapport::Status s = rt::apply_thread_rt(cfg); !s.is_ok()) {
    static std::atomic<bool> warned{false};
    if (!warned.exchange(true)) std::fprintf(stderr, "RAPPORT_BENCH_RT: %s\n", s.message().c_str());
  }
}

// The consumer (benchmark) thread, for the duration of one benchmark.
struct ConsumerRt {
  cpu_set_t saved{};
  ConsumerRt() {
    if (!bench_rt()) return;
    pthread_getaffinity_np(pthread_self(), sizeof saved, &saved);
    bench_thread_setup(0);
  }
  ~ConsumerRt() {
    if (!bench_rt()) return;
    (void)rt::reset_thread_sched();
    pthread_setaffinity_np(pthread_self(), sizeof saved, &saved);
  }
};

// ---- transports ----

// The handle every transport carries: a byte index into its preallocated
// frames, the same type FrameRing uses internally.
using Handle = std::uint8_t;

struct FrameRingT {
  rt::FrameRing ring;
  explicit FrameRingT(std::uint32_t n) : ring(n, kSize, false) {}
  StereoFrame* acquire() {
    return spin_until([&] { return ring.try_acquire(); });
  }
  void publish(StereoFrame* f) { ring.publish(f); }
  StereoFrame* consume() {
    return spin_until([&] { return ring.acquire_next(); });
  }
  void release(StereoFrame* f) { ring.release(f); }
};

// The pipeline's way of waiting: futex sleep in wait_for_frame().
struct FrameRingWaitT : FrameRingT {
  using FrameRingT::FrameRingT;
  StereoFrame* consume() {
    for (;;) {
      if (StereoFrame* f = ring.acquire_next()) return f;
      (void)ring.wait_for_frame(std::chrono::milliseconds(10));
    }
  }
};

struct BoostT {
  using Q = boost::lockfree::spsc_queue<Handle, boost::lockfree::capacity<rt::FrameRing::kMaxBuffers>>;
  std::vector<StereoFrame> frames;
  Q ready, free;
  explicit BoostT(std::uint32_t n) : frames(n) {
    for (std::uint32_t i = 0; i < n; ++i) {
      frames[i].allocate(kSize, false);
      free.push(static_cast<Handle>(i));
    }
  }
  StereoFrame* take(Q& q) {
    Handle i = 0;
    return q.pop(i) ? &frames[i] : nullptr;
  }
  Handle index(const StereoFrame* f) const { return static_cast<Handle>(f - frames.data()); }
  StereoFrame* acquire() {
    return spin_until([&] { return take(free); });
  }
  void publish(StereoFrame* f) { ready.push(index(f)); }
  StereoFrame* consume() {
    return spin_until([&] { return take(ready); });
  }
  void release(StereoFrame* f) { free.push(index(f)); }
};

struct MutexT {
  struct Fifo {  // bounded, fixed storage: no allocation per frame either
    std::array<Handle, rt::FrameRing::kMaxBuffers> slot{};
    std::size_t head = 0, count = 0;
    void push(Handle v) { slot[(head + count++) % slot.size()] = v; }
    Handle pop() {
      const Handle v = slot[head];
      head = (head + 1) % slot.size();
      --count;
      return v;
    }
  };
  std::vector<StereoFrame> frames;
  std::mutex m;
  std::condition_variable ready_cv, free_cv;
  Fifo ready, free;
  explicit MutexT(std::uint32_t n) : frames(n) {
    for (std::uint32_t i = 0; i < n; ++i) {
      frames[i].allocate(kSize, false);
      free.push(static_cast<Handle>(i));
    }
  }
  Handle index(const StereoFrame* f) const { return static_cast<Handle>(f - frames.data()); }
  StereoFrame* take(Fifo& q, std::condition_variable& cv) {
    std::unique_lock lock(m);
    cv.wait(lock, [&] { return q.count != 0; });
    return &frames[q.pop()];
  }
  void give(Fifo& q, std::condition_variable& cv, Handle i) {
    {
      std::lock_guard lock(m);
      q.push(i);
    }
    cv.notify_one();
  }
  StereoFrame* acquire() { return take(free, free_cv); }
  void publish(StereoFrame* f) { give(ready, ready_cv, index(f)); }
  StereoFrame* consume() { return take(ready, ready_cv); }
  void release(StereoFrame* f) { give(free, free_cv, index(f)); }
};

// ---- benchmarks ----

template <typename T>
void BM_Throughput(benchmark::State& state) {
  const auto buffers = static_cast<std::uint32_t>(state.range(0));
  auto t = std::make_unique<T>(buffers);
  ConsumerRt consumer_rt;
  std::uint64_t bad = 0;
  for (auto _ : state) {
    std::thread producer([&] {
      bench_thread_setup(1);
      for (std::uint64_t s = 0; s < kFramesPerIter; ++s) {
        StereoFrame* f = t->acquire();
        f->sequence = s;
        t->publish(f);
      }
    });
    for (std::uint64_t s = 0; s < kFramesPerIter; ++s) {
      StereoFrame* f = t->consume();
      bad += f->sequence != s;
      t->release(f);
    }
    producer.join();
  }
  if (bad != 0) state.SkipWithError("frames out of order");
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kFramesPerIter));
}

template <typename T>
void BM_Latency(benchmark::State& state) {
  const auto buffers = static_cast<std::uint32_t>(state.range(0));
  auto t = std::make_unique<T>(buffers);
  ConsumerRt consumer_rt;
  std::vector<std::int64_t> lat;  // exact percentiles (the histogram bins below 1 us)
  lat.reserve(kLatencySamples * 64);
  for (auto _ : state) {
    std::thread producer([&] {
      bench_thread_setup(1);
      std::int64_t next = rt::now_ns();
      for (std::uint64_t s = 0; s < kLatencySamples; ++s) {
        while (rt::now_ns() < next) cpu_relax();
        next += 20'000;
        StereoFrame* f = t->acquire();
        f->sequence = s;
        f->capture.mono_ns = rt::now_ns();
        t->publish(f);
      }
    });
    for (std::uint64_t s = 0; s < kLatencySamples; ++s) {
      StereoFrame* f = t->consume();
      const std::int64_t d = rt::now_ns() - f->capture.mono_ns;
      if (lat.size() < lat.capacity()) lat.push_back(d);
      t->release(f);
    }
    producer.join();
  }
  auto pct = [&](double q) {
    if (lat.empty()) return 0.0;
    auto k = static_cast<std::size_t>(q * static_cast<double>(lat.size() - 1));
    std::nth_element(lat.begin(), lat.begin() + static_cast<std::ptrdiff_t>(k), lat.end());
    return static_cast<double>(lat[k]);
  };
  state.counters["p50_ns"] = pct(0.50);
  state.counters["p99_ns"] = pct(0.99);
  state.counters["max_ns"] = pct(1.0);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * kLatencySamples));
}

// The same cycle on one thread (acquire, publish, consume, release): the
// instruction cost of a handoff with no cross-core traffic and no scheduler
// in the way, so it is stable even on a loaded machine.
template <typename T>
void BM_Cycle1T(benchmark::State& state) {
  auto t = std::make_unique<T>(static_cast<std::uint32_t>(state.range(0)));
  std::uint64_t s = 0, bad = 0;
  for (auto _ : state) {
    StereoFrame* f = t->acquire();
    f->sequence = ++s;
    t->publish(f);
    StereoFrame* g = t->consume();
    bad += g->sequence != s;
    t->release(g);
  }
  if (bad != 0) state.SkipWithError("frames out of order");
  state.SetItemsProcessed(state.iterations());
}

// Single thread, FrameReport-sized POD: push then pop (the status path).
using Report = rapport::daemon::FrameReport;

void BM_Report_SpscQueue(benchmark::State& state) {
  auto q = std::make_unique<rt::SpscQueue<Report, 16>>();
  Report in{}, out{};
  for (auto _ : state) {
    ++in.sequence;
    benchmark::DoNotOptimize(q->try_push(in));
    benchmark::DoNotOptimize(q->try_pop(out));
    benchmark::ClobberMemory();
  }
  if (out.sequence != in.sequence) state.SkipWithError("lost a report");
  state.SetItemsProcessed(state.iterations());
}

void BM_Report_SpscQueueFront(benchmark::State& state) {
  // Zero-copy consumer: read in place via front()/pop().
  auto q = std::make_unique<rt::SpscQueue<Report, 16>>();
  Report in{};
  std::uint64_t seen = 0;
  for (auto _ : state) {
    ++in.sequence;
    benchmark::DoNotOptimize(q->try_push(in));
    if (const Report* r = q->front()) {
      seen = r->sequence;
      q->pop();
    }
    benchmark::ClobberMemory();
  }
  if (seen != in.sequence) state.SkipWithError("lost a report");
  state.SetItemsProcessed(state.iterations());
}

void BM_Report_Boost(benchmark::State& state) {
  auto q = std::make_unique<boost::lockfree::spsc_queue<Report, boost::lockfree::capacity<16>>>();
  Report in{}, out{};
  for (auto _ : state) {
    ++in.sequence;
    benchmark::DoNotOptimize(q->push(in));
    benchmark::DoNotOptimize(q->pop(out));
    benchmark::ClobberMemory();
  }
  if (out.sequence != in.sequence) state.SkipWithError("lost a report");
  state.SetItemsProcessed(state.iterations());
}

// Collects items/s (and latency counters) per run for the summary; medians
// when repetitions are requested.
// Collects, per benchmark, the best items/s over its repetitions: on shared
// cores the two-thread runs are slowed by whatever else is scheduled, and the
// best run is the closest to the transports' own cost. Latency percentiles
// are the median over the repetitions.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred || r.run_type == Run::RT_Aggregate) continue;
      const std::string name = r.run_name.function_name + (r.run_name.args.empty() ? "" : "/" + r.run_name.args);
      auto get = [&](const char* k) {
        auto it = r.counters.find(k);
        return it == r.counters.end() ? 0.0 : static_cast<double>(it->second);
      };
      auto& e = results_[name];
      e.ips = std::max(e.ips, get("items_per_second"));
      e.p50s.push_back(get("p50_ns"));
      e.p99s.push_back(get("p99_ns"));
    }
    ConsoleReporter::ReportRuns(runs);
  }

  void summary() const {
    std::printf("\n==== summary: best of repetitions; ratio = FrameRing / peer (higher is better) ====\n");
    auto line = [&](const char* what, const std::string& n) {
      const auto ring = find(std::string(what) + "/FrameRing/" + n);
      const auto boost = find(std::string(what) + "/boost_spsc/" + n);
      const auto mutex = find(std::string(what) + "/mutex_cv/" + n);
      if (ring.ips > 0 && boost.ips > 0 && mutex.ips > 0)
        std::printf("%-10s %2s buffers: FrameRing %7.2f M/s  boost %7.2f M/s  mutex %7.2f M/s"
                    "  -> %.2fx boost, %.2fx mutex\n",
                    what, n.c_str(), ring.ips / 1e6, boost.ips / 1e6, mutex.ips / 1e6, ring.ips / boost.ips,
                    ring.ips / mutex.ips);
    };
    line("throughput", "4");
    line("throughput", "16");
    line("cycle1t", "4");
    for (const char* t : {"FrameRing", "FrameRingWait", "boost_spsc", "mutex_cv"}) {
      const auto e = find(std::string("latency/") + t + "/4");
      if (e.ips > 0)
        std::printf("latency, one-way, 4 buffers: %-14s p50 %8.0f ns  p99 %9.0f ns\n", t, median(e.p50s),
                    median(e.p99s));
    }
    const auto a = find("report/SpscQueue"), b = find("report/boost_spsc");
    if (a.ips > 0 && b.ips > 0)
      std::printf("FrameReport push+pop, 1 thread: SpscQueue %.1f ns  boost %.1f ns  -> %.2fx boost\n", 1e9 / a.ips,
                  1e9 / b.ips, a.ips / b.ips);
  }

 private:
  struct Entry {
    double ips = 0;
    std::vector<double> p50s, p99s;
  };
  static double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  }
  Entry find(const std::string& name) const {
    auto it = results_.find(name);
    return it == results_.end() ? Entry{} : it->second;
  }
  std::map<std::string, Entry> results_;
};

}  // namespace

int main(int argc, char** argv) {
  constexpr int kReps = 5;
  auto two_threads = [](benchmark::internal::Benchmark* b, int buffers) {
    b->Arg(buffers)->UseRealTime()->Unit(benchmark::kMillisecond)->Repetitions(kReps)->MinTime(0.1);
  };
  for (const int n : {4, 16}) {
    two_threads(benchmark::RegisterBenchmark("throughput/FrameRing", BM_Throughput<FrameRingT>), n);
    two_threads(benchmark::RegisterBenchmark("throughput/boost_spsc", BM_Throughput<BoostT>), n);
    two_threads(benchmark::RegisterBenchmark("throughput/mutex_cv", BM_Throughput<MutexT>), n);
  }
  two_threads(benchmark::RegisterBenchmark("latency/FrameRing", BM_Latency<FrameRingT>), 4);
  two_threads(benchmark::RegisterBenchmark("latency/FrameRingWait", BM_Latency<FrameRingWaitT>), 4);
  two_threads(benchmark::RegisterBenchmark("latency/boost_spsc", BM_Latency<BoostT>), 4);
  two_threads(benchmark::RegisterBenchmark("latency/mutex_cv", BM_Latency<MutexT>), 4);
  benchmark::RegisterBenchmark("cycle1t/FrameRing", BM_Cycle1T<FrameRingT>)->Arg(4)->Repetitions(kReps);
  benchmark::RegisterBenchmark("cycle1t/boost_spsc", BM_Cycle1T<BoostT>)->Arg(4)->Repetitions(kReps);
  benchmark::RegisterBenchmark("cycle1t/mutex_cv", BM_Cycle1T<MutexT>)->Arg(4)->Repetitions(kReps);
  benchmark::RegisterBenchmark("report/SpscQueue", BM_Report_SpscQueue)->Repetitions(kReps);
  benchmark::RegisterBenchmark("report/SpscQueueFront", BM_Report_SpscQueueFront)->Repetitions(kReps);
  benchmark::RegisterBenchmark("report/boost_spsc", BM_Report_Boost)->Repetitions(kReps);

  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.summary();
  benchmark::Shutdown();
  return 0;
}
