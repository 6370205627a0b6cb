// Real-time setup of threads and of the process: SCHED_FIFO priority, CPU
// affinity, locked memory, thread names.
//
// These need privileges (CAP_SYS_NICE / RLIMIT_RTPRIO, CAP_IPC_LOCK /
// RLIMIT_MEMLOCK) that a developer's machine or a container often lacks. So
// nothing here aborts: each call returns a Status whose message says what
// failed and why, and the caller logs it once as a warning and carries on
// with a normal thread. Start-up only (may allocate for the message).
#pragma once

#include <pthread.h>

#include <cstddef>
#include <string_view>

#include "rapport/hal/status.hpp"

namespace rapport::realtime {

struct ThreadRtConfig {
  bool enable_fifo = false;  // SCHED_FIFO at `priority`; otherwise leave the policy alone
  int priority = 10;         // 1..99 for SCHED_FIFO
  int cpu = -1;              // pin to this CPU; -1 leaves the affinity alone
};

// Applies cfg to `thread` (default: the calling thread). Tries every part
// even if one fails; the message lists all failures, e.g.
// "SCHED_FIFO priority 10: Operation not permitted (needs CAP_SYS_NICE or RLIMIT_RTPRIO >= 10)".
Status apply_thread_rt(const ThreadRtConfig& cfg);
Status apply_thread_rt(pthread_t thread, const ThreadRtConfig& cfg);

// Back to SCHED_OTHER (nice unchanged) for the calling thread.
Status reset_thread_sched();

// mlockall(MCL_CURRENT | MCL_FUTURE): no page faults on the real-time path
// once the memory it touches was faulted in. Process-wide; call once, early.
Status lock_memory();
Status unlock_memory();

// Touches `bytes` of the calling thread's stack so those pages are resident
// (and, after lock_memory(), locked) before the real-time loop starts.
void prefault_stack(std::size_t bytes = 256 * 1024) noexcept;

// Names the calling thread (shown by top -H, ps -L, gdb); Linux keeps 15
// characters, longer names are truncated rather than rejected.
Status set_thread_name(std::string_view name);
Status set_thread_name(pthread_t thread, std::string_view name);

}  // namespace rapport::realtime
