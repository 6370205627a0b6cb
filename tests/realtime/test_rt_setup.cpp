#include "rapport/realtime/rt_setup.hpp"

#include <gtest/gtest.h>
#include <linux/capability.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstring>
#include <string>
#include <thread>

namespace rt = rapport::realtime;

namespace {

// Runs fn on a fresh thread, so nothing done to the thread's scheduling or
// capabilities (both per-thread on Linux) leaks into the test runner.
template <typename Fn>
void on_own_thread(Fn fn) {
  std::thread t(fn);
  t.join();
}

bool thread_has_cap(int cap) {
  __user_cap_header_struct hdr{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2]{};
  if (syscall(SYS_capget, &hdr, data) != 0) return false;
  return (data[cap / 32].effective & (1u << (cap % 32))) != 0;
}

// Clears `cap` from the calling thread's effective set only.
bool drop_effective_cap(int cap) {
  __user_cap_header_struct hdr{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2]{};
  if (syscall(SYS_capget, &hdr, data) != 0) return false;
  data[cap / 32].effective &= ~(1u << (cap % 32));
  return syscall(SYS_capset, &hdr, data) == 0;
}

int current_policy(int* prio) {
  int policy = -1;
  sched_param sp{};
  pthread_getschedparam(pthread_self(), &policy, &sp);
  if (prio != nullptr) *prio = sp.sched_priority;
  return policy;
}

}  // namespace

TEST(RtSetup, DisabledConfigIsANoOp) {
  on_own_thread([] {
    const int before = current_policy(nullptr);
    EXPECT_TRUE(rt::apply_thread_rt(rt::ThreadRtConfig{}).is_ok());
    EXPECT_EQ(current_policy(nullptr), before);
  });
}

TEST(RtSetup, FifoSucceedsWhenPrivilegedAndCanBeUndone) {
  if (!thread_has_cap(CAP_SYS_NICE)) GTEST_SKIP() << "no CAP_SYS_NICE here";
  on_own_thread([] {
    rt::ThreadRtConfig cfg;
    cfg.enable_fifo = true;
    cfg.priority = 5;
    const rapport::Status s = rt::apply_thread_rt(cfg);
    EXPECT_TRUE(s.is_ok()) << s.message();
    int prio = 0;
    EXPECT_EQ(current_policy(&prio), SCHED_FIFO);
    EXPECT_EQ(prio, 5);
    // Back to normal straight away: nothing runs at FIFO priority here.
    EXPECT_TRUE(rt::reset_thread_sched().is_ok());
    EXPECT_EQ(current_policy(nullptr), SCHED_OTHER);
  });
}

TEST(RtSetup, FifoNotPermittedGivesAClearStatus) {
  rlimit rl{};
  getrlimit(RLIMIT_RTPRIO, &rl);
  if (rl.rlim_cur != 0) GTEST_SKIP() << "RLIMIT_RTPRIO allows FIFO without privileges";
  on_own_thread([] {
    if (thread_has_cap(CAP_SYS_NICE) && !drop_effective_cap(CAP_SYS_NICE)) {
      ADD_FAILURE() << "could not drop CAP_SYS_NICE for this thread";
      return;
    }
    rt::ThreadRtConfig cfg;
    cfg.enable_fifo = true;
    cfg.priority = 20;
    const rapport::Status s = rt::apply_thread_rt(cfg);
    ASSERT_FALSE(s.is_ok());
    EXPECT_NE(s.message().find("SCHED_FIFO priority 20"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find(std::strerror(EPERM)), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("CAP_SYS_NICE"), std::string::npos) << s.message();
    EXPECT_EQ(current_policy(nullptr), SCHED_OTHER);  // unchanged, and we carry on
  });
}

TEST(RtSetup, BadPriorityAndMissingCpuAreReportedTogether) {
  on_own_thread([] {
    rt::ThreadRtConfig cfg;
    cfg.enable_fifo = true;
    cfg.priority = 1000;
    cfg.cpu = 4000;
    const rapport::Status s = rt::apply_thread_rt(cfg);
    ASSERT_FALSE(s.is_ok());
    EXPECT_NE(s.message().find("outside 1..99"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("CPU 4000 does not exist"), std::string::npos) << s.message();
    EXPECT_EQ(current_policy(nullptr), SCHED_OTHER);
  });
}

TEST(RtSetup, AffinityPinsTheThread) {
  on_own_thread([] {
    cpu_set_t allowed;
    CPU_ZERO(&allowed);
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof allowed, &allowed), 0);
    int cpu = -1;
    for (int i = 0; i < CPU_SETSIZE && cpu < 0; ++i)
      if (CPU_ISSET(i, &allowed)) cpu = i;
    ASSERT_GE(cpu, 0);
    rt::ThreadRtConfig cfg;
    cfg.cpu = cpu;
    const rapport::Status s = rt::apply_thread_rt(cfg);
    ASSERT_TRUE(s.is_ok()) << s.message();
    cpu_set_t now;
    CPU_ZERO(&now);
    ASSERT_EQ(pthread_getaffinity_np(pthread_self(), sizeof now, &now), 0);
    EXPECT_EQ(CPU_COUNT(&now), 1);
    EXPECT_TRUE(CPU_ISSET(cpu, &now));
  });
}

TEST(RtSetup, LockMemorySucceedsWhenPrivileged) {
  if (!thread_has_cap(CAP_IPC_LOCK)) GTEST_SKIP() << "no CAP_IPC_LOCK here";
  const rapport::Status s = rt::lock_memory();
  EXPECT_TRUE(s.is_ok()) << s.message();
  EXPECT_TRUE(rt::unlock_memory().is_ok());
  rt::prefault_stack(64 * 1024);
}

TEST(RtSetup, LockMemoryNotPermittedGivesAClearStatus) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "the sanitizer runtimes turn mlockall into a no-op";
#endif
  on_own_thread([] {
    if (thread_has_cap(CAP_IPC_LOCK) && !drop_effective_cap(CAP_IPC_LOCK)) {
      ADD_FAILURE() << "could not drop CAP_IPC_LOCK for this thread";
      return;
    }
    const rapport::Status s = rt::lock_memory();
    if (s.is_ok()) {
      (void)rt::unlock_memory();
      GTEST_SKIP() << "the whole test process fits in RLIMIT_MEMLOCK";
    }
    EXPECT_NE(s.message().find("mlockall"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("RLIMIT_MEMLOCK"), std::string::npos) << s.message();
  });
}

TEST(RtSetup, ThreadNameIsSetAndTruncated) {
  on_own_thread([] {
    ASSERT_TRUE(rt::set_thread_name("rapport-camera-thread-0").is_ok());
    char buf[32] = {};
    ASSERT_EQ(pthread_getname_np(pthread_self(), buf, sizeof buf), 0);
    EXPECT_STREQ(buf, "rapport-camera-");  // 15 characters kept
  });
}
