// Who gets a slot on the status socket (daemon/PROTOCOL.md, "Clients and
// slots"): issue 18, defects 6 (idle clients locked monitoring out) and 7
// (at the descriptor limit the status thread spun).
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "status_test_util.hpp"

using namespace status_test;
using namespace rapport::daemon;

namespace {

// Set by the child's timer (a lock-free atomic store is async-signal-safe).
std::atomic<bool> g_child_stop{false};

ojson status_of(RawClient& c) {
  c.send("?STATUS;");
  auto j = c.expect("STATUS");
  return j ? *j : ojson();
}

}  // namespace

TEST_F(StatusServerTest, BusyClientsBeyondMaxAndTheReserveAreTurnedAway) {
  auto o = options(path);
  o.max_clients = 2;
  start(o);
  // Watching clients are busy: nobody replaces them.
  std::vector<std::unique_ptr<RawClient>> busy;
  for (int i = 0; i < 2 + kReservedSlots; ++i) {
    busy.push_back(client());
    busy.back()->send("?WATCH={\"enable\":true};");
    ASSERT_TRUE(busy.back()->expect("WATCH"));
  }
  // The last two took the reserved slots: the test runs as the daemon's user.
  RawClient extra(path);
  auto j = extra.json();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["class"], "ERROR");
  EXPECT_NE((*j)["message"].get<std::string>().find("too many clients"), std::string::npos) << j->dump();
  EXPECT_FALSE(extra.line(1s));
  EXPECT_TRUE(extra.eof());
  const ojson st = status_of(*busy[0]);
  EXPECT_EQ(st["clients"]["connected"], 2 + kReservedSlots);
  EXPECT_EQ(st["clients"]["max"], 2);
  EXPECT_EQ(st["clients"]["refused"], 1);
  EXPECT_EQ(st["clients"]["evicted"], 0);
}

TEST_F(StatusServerTest, ANewcomerReplacesTheOldestSilentClient) {
  auto o = options(path);
  o.max_clients = 2;
  start(o);
  auto old_silent = client();
  auto talker = client();
  talker->send("?VERSION;");
  ASSERT_TRUE(talker->expect("VERSION"));
  auto young_silent = client();  // every slot is taken: replaces the oldest silent client
  auto j = old_silent->json();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["class"], "ERROR");
  EXPECT_NE((*j)["message"].get<std::string>().find("sent no request"), std::string::npos) << j->dump();
  EXPECT_FALSE(old_silent->line(1s));
  EXPECT_TRUE(old_silent->eof());
  const ojson st = status_of(*young_silent);
  EXPECT_EQ(st["clients"]["connected"], 2);
  EXPECT_EQ(st["clients"]["evicted"], 1);
  EXPECT_EQ(st["clients"]["refused"], 0);
  EXPECT_EQ(talker->ask("?VERSION;")["class"], "VERSION") << "a client that asked keeps its slot";
}

TEST_F(StatusServerTest, SilentClientsAreClosedAfterTheIdleTimeout) {
  auto o = options(path);
  o.idle_timeout_s = 0.3;
  start(o);
  auto silent = client();
  auto talker = client();
  talker->send("?VERSION;");
  ASSERT_TRUE(talker->expect("VERSION"));
  auto j = silent->json(3s);
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["class"], "ERROR");
  EXPECT_NE((*j)["message"].get<std::string>().find("no request within"), std::string::npos) << j->dump();
  EXPECT_FALSE(silent->line(1s));
  EXPECT_TRUE(silent->eof());
  std::this_thread::sleep_for(400ms);
  const ojson st = status_of(*talker);
  EXPECT_EQ(st["clients"]["connected"], 1) << "a client that asked once is not idle";
  EXPECT_EQ(st["clients"]["idle_closed"], 1);
}

// The probe's case: 200 silent connections, then an operator asks.
TEST_F(StatusServerTest, TwoHundredSilentClientsDoNotLockTheOperatorOut) {
  start();  // max_clients 32
  std::vector<std::unique_ptr<RawClient>> silent;
  for (int i = 0; i < 200; ++i) {
    silent.push_back(std::make_unique<RawClient>(path));
    ASSERT_TRUE(silent.back()->connected()) << i;
  }
  ASSERT_TRUE(wait_for([&] { return srv->server.clients() == 32; }));
  RawClient op(path);
  ASSERT_TRUE(op.expect("VERSION"));
  const ojson st = status_of(op);
  EXPECT_EQ(st["clients"]["connected"], 32);
  EXPECT_EQ(st["clients"]["evicted"], 169);
  EXPECT_EQ(st["clients"]["refused"], 0);
}

// In a child process, so its descriptor limit is its own.
TEST(StatusSlots, AtTheDescriptorLimitConnectionsAreAnsweredWithoutSpinning) {
#ifdef RAPPORT_SANITIZER
  // UBSan checks a pointer's memory through a pipe of its own: with every
  // descriptor taken, its vptr check fails on sound objects.
  if (std::string_view(RAPPORT_SANITIZER) == "asan")
    GTEST_SKIP() << "the sanitizer runtime needs descriptors of its own; run in the release and TSan builds";
#endif
  TempDir dir;
  const std::string path = dir.file("status.sock");
  int report[2];
  ASSERT_EQ(::pipe(report), 0);
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(report[0]);
    ::close(ready[0]);
    // Room for 50 more descriptors than are open now.
    long open_now = 0;
    for (int fd = 0; fd < 4096; ++fd)
      if (::fcntl(fd, F_GETFD) >= 0) ++open_now;
    const rlimit lim{static_cast<rlim_t>(open_now + 50), static_cast<rlim_t>(open_now + 50)};
    if (::setrlimit(RLIMIT_NOFILE, &lim) != 0) ::_exit(3);
    std::string warning;
    FakePipeline pipe;
    auto o = options(path);
    o.log_warning = [&](const std::string& w) { warning = w; };
    // No thread in the child (TSan does not follow threads across a fork):
    // the server runs here until a timer stops it.
    StatusServer server(o, pipe.reader(), pipe.popper());
    if (!server.open()) ::_exit(4);
    // The rest of the process takes every descriptor left.
    std::vector<int> hogs;
    for (int fd; (fd = ::dup(report[1])) >= 0;) hogs.push_back(fd);
    rusage before{};
    ::getrusage(RUSAGE_SELF, &before);
    (void)!::write(ready[1], "r", 1);
    std::signal(SIGALRM, [](int) { g_child_stop.store(true); });
    const itimerval run_for{{0, 0}, {1, 500'000}};
    ::setitimer(ITIMER_REAL, &run_for, nullptr);
    server.run(g_child_stop);
    rusage after{};
    ::getrusage(RUSAGE_SELF, &after);
    const auto us = [](const timeval& t) { return static_cast<long long>(t.tv_sec) * 1000000 + t.tv_usec; };
    const long long cpu_us = us(after.ru_utime) + us(after.ru_stime) - us(before.ru_utime) - us(before.ru_stime);
    const std::string msg = std::to_string(cpu_us) + "\n" + warning + "\n";
    (void)!::write(report[1], msg.data(), msg.size());
    ::_exit(0);
  }
  ::close(report[1]);
  ::close(ready[1]);
  char r = 0;
  ASSERT_EQ(::read(ready[0], &r, 1), 1) << "the child's server did not start";
  for (int i = 0; i < 20; ++i) {
    RawClient c(path);
    ASSERT_TRUE(c.connected()) << i;
    auto j = c.json(2s);
    ASSERT_TRUE(j) << "client " << i << " got no answer";
    EXPECT_EQ((*j)["class"], "ERROR");
    EXPECT_NE((*j)["message"].get<std::string>().find("out of file descriptors"), std::string::npos) << j->dump();
  }
  std::string out;
  char buf[512];
  for (ssize_t n; (n = ::read(report[0], buf, sizeof buf)) > 0;) out.append(buf, static_cast<std::size_t>(n));
  ::close(report[0]);
  ::close(ready[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  const auto nl = out.find('\n');
  ASSERT_NE(nl, std::string::npos) << out;
  const long long cpu_us = std::stoll(out.substr(0, nl));
  // A spinning status thread burns the whole 1.5 s.
  EXPECT_LT(cpu_us, 300'000) << "CPU over 1.5 s at the limit: " << cpu_us << " us";
  std::cout << "at the descriptor limit: 20 connections answered, status thread CPU " << cpu_us / 1000
            << " ms in 1.5 s\n";
  EXPECT_NE(out.find("max_clients 32 lowered to"), std::string::npos) << out;
}
