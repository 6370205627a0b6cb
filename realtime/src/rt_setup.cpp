#include "rapport/realtime/rt_setup.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace rapport::realtime {

namespace {

std::string errno_text(int err) {
  // strerror_r in its GNU form returns the message pointer.
  char buf[128];
  const char* s = strerror_r(err, buf, sizeof buf);
  return s;
}

void append(std::string& all, const std::string& part) {
  if (!all.empty()) all += "; ";
  all += part;
}

std::string fifo_failure(int err, int priority) {
  std::string m = "SCHED_FIFO priority " + std::to_string(priority) + ": " + errno_text(err);
  if (err == EPERM) {
    rlimit rl{};
    getrlimit(RLIMIT_RTPRIO, &rl);
    m += " (needs CAP_SYS_NICE or RLIMIT_RTPRIO >= " + std::to_string(priority) + ", have " +
         (rl.rlim_cur == RLIM_INFINITY ? std::string("unlimited") : std::to_string(rl.rlim_cur)) +
         "; continuing with normal scheduling)";
  }
  return m;
}

}  // namespace

Status apply_thread_rt(const ThreadRtConfig& cfg) { return apply_thread_rt(pthread_self(), cfg); }

Status apply_thread_rt(pthread_t thread, const ThreadRtConfig& cfg) {
  std::string problems;
  if (cfg.enable_fifo) {
    const int lo = sched_get_priority_min(SCHED_FIFO);
    const int hi = sched_get_priority_max(SCHED_FIFO);
    if (cfg.priority < lo || cfg.priority > hi) {
      append(problems, "SCHED_FIFO priority " + std::to_string(cfg.priority) + " outside " + std::to_string(lo) + ".." +
                           std::to_string(hi));
    } else {
      sched_param sp{};
      sp.sched_priority = cfg.priority;
      // pthread_* return the error instead of setting errno.
      if (const int err = pthread_setschedparam(thread, SCHED_FIFO, &sp); err != 0)
        append(problems, fifo_failure(err, cfg.priority));
    }
  }
  if (cfg.cpu >= 0) {
    const long ncpu = sysconf(_SC_NPROCESSORS_CONF);
    if (cfg.cpu >= CPU_SETSIZE || (ncpu > 0 && cfg.cpu >= ncpu)) {
      append(problems, "CPU affinity: CPU " + std::to_string(cfg.cpu) + " does not exist (" + std::to_string(ncpu) +
                           " configured)");
    } else {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(static_cast<std::size_t>(cfg.cpu), &set);
      if (const int err = pthread_setaffinity_np(thread, sizeof set, &set); err != 0)
        append(problems, "CPU affinity " + std::to_string(cfg.cpu) + ": " + errno_text(err) +
                             (err == EINVAL ? " (CPU offline or outside this cpuset)" : ""));
    }
  }
  return problems.empty() ? Status::ok() : Status::error(std::move(problems));
}

Status reset_thread_sched() {
  sched_param sp{};
  sp.sched_priority = 0;
  if (const int err = pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp); err != 0)
    return Status::error("SCHED_OTHER: " + errno_text(err));
  return Status::ok();
}

Status lock_memory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int err = errno;
    std::string m = "mlockall: " + errno_text(err);
    if (err == EPERM || err == ENOMEM) {
      rlimit rl{};
      getrlimit(RLIMIT_MEMLOCK, &rl);
      m += " (needs CAP_IPC_LOCK or a larger RLIMIT_MEMLOCK, have " +
           (rl.rlim_cur == RLIM_INFINITY ? std::string("unlimited") : std::to_string(rl.rlim_cur / 1024) + " KiB") +
           "; continuing with pageable memory)";
    }
    return Status::error(std::move(m));
  }
  return Status::ok();
}

Status unlock_memory() {
  if (munlockall() != 0) return Status::error("munlockall: " + errno_text(errno));
  return Status::ok();
}

void prefault_stack(std::size_t bytes) noexcept {
  // One stack allocation of `bytes`, one write per page; capped so a typo
  // cannot overflow the thread's stack.
  constexpr std::size_t kCap = 4u << 20;
  if (bytes > kCap) bytes = kCap;
  const long page = sysconf(_SC_PAGESIZE);
  const std::size_t step = page > 0 ? static_cast<std::size_t>(page) : 4096;
  auto* p = static_cast<volatile unsigned char*>(__builtin_alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += step) p[i] = 0;
}

Status set_thread_name(std::string_view name) { return set_thread_name(pthread_self(), name); }

Status set_thread_name(pthread_t thread, std::string_view name) {
  char buf[16] = {};  // the kernel's TASK_COMM_LEN, including the terminator
  const std::size_t n = name.size() < sizeof buf - 1 ? name.size() : sizeof buf - 1;
  std::memcpy(buf, name.data(), n);
  if (const int err = pthread_setname_np(thread, buf); err != 0)
    return Status::error("thread name '" + std::string(buf) + "': " + errno_text(err));
  return Status::ok();
}

}  // namespace rapport::realtime
