// rapportd under a hostile load on its status socket (issue 18): 100 000 bad
// requests, 50 WATCH clients that never read and 200 clients that never
// speak, at once. The pipeline must not notice, and an operator must still
// get `rapportctl status`.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "harness.hpp"

using namespace rapport::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

int connect_unix(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Sends `total` bad requests in batches and reads every answer; returns the
// ERROR lines received. `speaking` turns true once the first bytes are sent:
// until then the daemon may rightly take this client for a silent one.
long flood(const std::string& path, int total, const std::atomic<bool>& stop, std::atomic<bool>& speaking) {
  const int fd = connect_unix(path);
  if (fd < 0) return -1;
  const char* const kinds[] = {"?NOPE;",
                               "garbage;",
                               "?STATUS=[;",
                               "?WATCH=7;",
                               "?WATCH={\"max_hz\":-1};",
                               "?EXPLAIN={\"id\":\"x\"};",
                               "?ACTIVITY={\"stop\":1};",
                               "?lower;"};
  long errors = 0, lines = 0;
  std::string batch, in;
  char buf[65536];
  for (int sent = 0; sent < total && !stop.load();) {
    batch.clear();
    const int n = std::min(500, total - sent);
    for (int i = 0; i < n; ++i) batch += kinds[(sent + i) % 8];
    const long want = lines + n;
    std::size_t off = 0;
    while ((off < batch.size() || lines < want) && !stop.load()) {
      pollfd p{fd, static_cast<short>(POLLIN | (off < batch.size() ? POLLOUT : 0)), 0};
      if (::poll(&p, 1, 2000) <= 0) break;
      if (p.revents & POLLOUT) {
        const ssize_t w = ::send(fd, batch.data() + off, batch.size() - off, MSG_NOSIGNAL | MSG_DONTWAIT);
        if (w > 0) {
          off += static_cast<std::size_t>(w);
          speaking.store(true);
        }
      }
      if (p.revents & POLLIN) {
        const ssize_t r = ::recv(fd, buf, sizeof buf, MSG_DONTWAIT);
        if (r <= 0) break;
        in.append(buf, static_cast<std::size_t>(r));
        for (std::size_t nl; (nl = in.find('\n')) != std::string::npos; in.erase(0, nl + 1)) {
          ++lines;
          if (nl >= 16 && in.compare(0, 16, "{\"class\":\"ERROR\"") == 0) ++errors;
        }
      }
    }
    if (lines < want) break;
    sent += n;
  }
  ::close(fd);
  return errors;
}

}  // namespace

TEST(RapportdLoad, BadRequestsStalledWatchersAndSilentClientsLeaveThePipelineAndTheOperatorAlone) {
  const std::string dir = temp_dir("load");
  const std::string sock = dir + "/s.sock";
  const std::string cfg = dir + "/r.toml";
  // Room for the 50 watchers beside the flood and the operator; the silent
  // clients take what is left, and replace each other.
  std::ofstream(cfg) << "[detection]\nfuzzy_dir = \"" RAPPORT_SOURCE_DIR "/config/fuzzy\"\n"
                     << "[status]\nmax_clients = 64\n";
  Daemon d({RAPPORTD_BIN, "--config", cfg, "--status-socket", sock});
  StatusClient monitor;
  ASSERT_TRUE(monitor.connect(sock, 10s)) << d.log();
  // Past the start-up frames, so the rate is the steady one.
  std::optional<nlohmann::json> before;
  for (int i = 0; i < 100; ++i) {
    before = monitor.query("?STATUS;", "STATUS");
    ASSERT_TRUE(before) << d.log();
    if ((*before)["frames"]["processed"].get<int>() >= 30) break;
    std::this_thread::sleep_for(100ms);
  }
  const auto t0 = std::chrono::steady_clock::now();

  std::vector<int> watchers, silent;
  for (int i = 0; i < 50; ++i) {
    watchers.push_back(connect_unix(sock));
    ASSERT_GE(watchers.back(), 0);
    const std::string w = "?WATCH={\"enable\":true};";
    ASSERT_EQ(::send(watchers.back(), w.data(), w.size(), MSG_NOSIGNAL), static_cast<ssize_t>(w.size()));
  }
  std::atomic<bool> stop{false}, speaking{false};
  long flood_errors = 0;
  std::thread flooder([&] { flood_errors = flood(sock, 100'000, stop, speaking); });
  // A flooder that has not spoken yet is the oldest silent client, and the
  // first silent one to connect past the limit would rightly replace it.
  for (int i = 0; i < 1000 && !speaking.load(); ++i) std::this_thread::sleep_for(10ms);
  if (!speaking.load()) {
    stop.store(true);
    flooder.join();
    FAIL() << "the flooder never sent\n" << d.log();
  }
  for (int i = 0; i < 200; ++i) {
    silent.push_back(connect_unix(sock));
    ASSERT_GE(silent.back(), 0) << i;
  }
  const auto [ctl_rc, ctl_out] = run_command({RAPPORTCTL_BIN, "--socket", sock, "status"}, 10s);
  EXPECT_EQ(ctl_rc, 0) << ctl_out;
  EXPECT_NE(ctl_out.find("processed"), std::string::npos) << ctl_out;
  flooder.join();
  EXPECT_EQ(flood_errors, 100'000) << "every bad request answered with ERROR";
  // At least 6 s under load, so the rate has two whole windows in it.
  std::this_thread::sleep_until(t0 + 6s);
  const auto after = monitor.query("?STATUS;", "STATUS");
  const auto t1 = std::chrono::steady_clock::now();
  ASSERT_TRUE(after) << d.log();
  const double seconds = std::chrono::duration<double>(t1 - t0).count();
  const double fps = ((*after)["frames"]["processed"].get<double>() - (*before)["frames"]["processed"].get<double>()) /
                     seconds;
#ifndef RAPPORT_SANITIZER
  EXPECT_NEAR(fps, 15.0, 0.75) << "frames per second over the load (15 +- 5%)";
#else  // instrumented code on a loaded machine: only that the load does not stop it
  EXPECT_NEAR(fps, 15.0, 1.5) << "frames per second over the load";
#endif
  EXPECT_GE((*after)["clients"]["evicted"].get<int>(), 100) << after->dump();
  EXPECT_EQ((*after)["clients"]["refused"], 0) << after->dump();
#ifndef RAPPORT_SANITIZER  // sanitizer builds on a loaded machine may miss deadlines of their own
  EXPECT_EQ((*after)["deadline_misses"], (*before)["deadline_misses"]) << after->dump();
#endif
  std::cout << "load: " << fps << " fps over " << seconds << " s, deadline misses "
            << (*after)["deadline_misses"].get<int>() - (*before)["deadline_misses"].get<int>() << ", "
            << (*after)["clients"]["evicted"] << " silent clients replaced, " << (*after)["clients"]["dropped_updates"]
            << " FRAME updates dropped\n";
  for (int fd : watchers) ::close(fd);
  for (int fd : silent) ::close(fd);
  d.signal(SIGTERM);
  const auto rc = d.wait(5s);
  ASSERT_TRUE(rc) << d.log();
  EXPECT_EQ(*rc, 0);
  fs::remove_all(dir);
}
