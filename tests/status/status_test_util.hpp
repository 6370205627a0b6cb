// Test fixtures for the status server: a fake pipeline behind the two
// callbacks, the server on its own thread, and a raw line-oriented client.
#pragma once

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rapport/daemon/status_server.hpp"

namespace status_test {

using ojson = nlohmann::ordered_json;
using namespace std::chrono_literals;

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    char tmpl[] = "/tmp/rapport-st-XXXXXX";
    const char* p = ::mkdtemp(tmpl);
    if (p == nullptr) std::abort();
    path = p;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

// What the pipeline would publish: a snapshot and a queue of frame reports.
struct FakePipeline {
  std::mutex mu;
  rapport::daemon::StatusSnapshot snap{};
  std::deque<rapport::daemon::FrameReport> queue;

  void set(const rapport::daemon::StatusSnapshot& s) {
    std::lock_guard lk(mu);
    snap = s;
  }
  void push(const rapport::daemon::FrameReport& r) {
    std::lock_guard lk(mu);
    queue.push_back(r);
  }
  std::size_t queued() {
    std::lock_guard lk(mu);
    return queue.size();
  }
  bool wait_drained(std::chrono::milliseconds timeout = 5s) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (queued() != 0) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(1ms);
    }
    return true;
  }
  std::function<void(rapport::daemon::StatusSnapshot&)> reader() {
    return [this](rapport::daemon::StatusSnapshot& out) {
      std::lock_guard lk(mu);
      out = snap;
    };
  }
  std::function<bool(rapport::daemon::FrameReport&)> popper() {
    return [this](rapport::daemon::FrameReport& out) {
      std::lock_guard lk(mu);
      if (queue.empty()) return false;
      out = queue.front();
      queue.pop_front();
      return true;
    };
  }
};

inline rapport::daemon::FrameReport make_report(std::uint64_t seq, std::int64_t wall_ns, int people = 0) {
  rapport::daemon::FrameReport r;
  r.sequence = seq;
  r.capture_wall_ns = wall_ns;
  r.frame_ms = 8.25f;
  r.latency_ms = 20.5f;
  r.people.count = people;
  for (int i = 0; i < people && i < rapport::daemon::kMaxPeople; ++i) {
    auto& p = r.people.person[static_cast<std::size_t>(i)];
    p.id = i + 1;
    p.distance_m = 1.5f + static_cast<float>(i);
    p.interest = 0.75f;
    p.human_response = 0.5f;
  }
  return r;
}

// The server on its own thread, stopped and closed on destruction.
struct ServerThread {
  FakePipeline& pipe;
  rapport::daemon::StatusServer server;
  std::atomic<bool> stop{false};
  std::thread thread;

  ServerThread(FakePipeline& p, rapport::daemon::StatusServerOptions opts)
      : pipe(p), server(std::move(opts), p.reader(), p.popper()) {}
  rapport::Status start() {
    rapport::Status s = server.open();
    if (s) thread = std::thread([this] { server.run(stop); });
    return s;
  }
  ~ServerThread() {
    stop.store(true, std::memory_order_release);
    if (thread.joinable()) thread.join();
    server.close();
  }
};

inline rapport::daemon::StatusServerOptions options(const std::string& path) {
  rapport::daemon::StatusServerOptions o;
  o.socket_path = path;
  o.release = "9.9.9-test";
  o.socket_activation = false;
  o.poll_timeout_ms = 2;
  return o;
}

// A raw client: sends bytes, reads CR LF terminated JSON lines.
class RawClient {
 public:
  explicit RawClient(const std::string& path) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
    connected_ = ::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0;
  }
  ~RawClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;

  bool connected() const { return connected_; }
  int fd() const { return fd_; }
  void send(const std::string& s) {
    ASSERT_EQ(::send(fd_, s.data(), s.size(), MSG_NOSIGNAL), static_cast<ssize_t>(s.size()));
  }
  void shutdown_write() { ::shutdown(fd_, SHUT_WR); }

  // The next raw line (without CR LF); nullopt on timeout or EOF (eof() tells).
  std::optional<std::string> line(std::chrono::milliseconds timeout = 5s) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      if (const auto nl = buf_.find('\n'); nl != std::string::npos) {
        std::string l = buf_.substr(0, nl);
        buf_.erase(0, nl + 1);
        if (!l.empty() && l.back() == '\r') l.pop_back();
        return l;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
      char chunk[16384];
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n <= 0) {
        eof_ = true;
        return std::nullopt;
      }
      buf_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  std::optional<ojson> json(std::chrono::milliseconds timeout = 5s) {
    auto l = line(timeout);
    if (!l) return std::nullopt;
    ojson j = ojson::parse(*l, nullptr, false);
    if (j.is_discarded()) {
      ADD_FAILURE() << "not JSON: " << *l;
      return std::nullopt;
    }
    return j;
  }
  // Sends a request and returns the next object (an empty one, and a test
  // failure, when none comes).
  ojson ask(const std::string& request) {
    send(request);
    auto j = json();
    EXPECT_TRUE(j) << request;
    return j ? *j : ojson();
  }
  // Skips FRAME objects until one of class `cls` arrives.
  std::optional<ojson> expect(const std::string& cls, std::chrono::milliseconds timeout = 5s) {
    for (;;) {
      auto j = json(timeout);
      if (!j) return std::nullopt;
      if ((*j)["class"] == cls) return j;
      if ((*j)["class"] != "FRAME") {
        ADD_FAILURE() << "expected " << cls << ", got " << j->dump();
        return std::nullopt;
      }
    }
  }
  bool eof() const { return eof_; }

 private:
  int fd_ = -1;
  bool connected_ = false;
  bool eof_ = false;
  std::string buf_;
};

// A server on its own thread, at a socket in a fresh directory.
class StatusServerTest : public ::testing::Test {
 protected:
  TempDir dir;
  FakePipeline pipe;
  std::string path = dir.file("status.sock");
  std::unique_ptr<ServerThread> srv;

  void start(rapport::daemon::StatusServerOptions o) {
    srv = std::make_unique<ServerThread>(pipe, std::move(o));
    const rapport::Status s = srv->start();
    ASSERT_TRUE(s) << s.message();
  }
  void start() { start(options(path)); }

  // A connected client whose VERSION greeting has been consumed.
  std::unique_ptr<RawClient> client() {
    auto c = std::make_unique<RawClient>(path);
    EXPECT_TRUE(c->connected());
    auto v = c->json();
    EXPECT_TRUE(v && (*v)["class"] == "VERSION");
    return c;
  }
};

inline bool wait_for(const std::function<bool()>& cond, std::chrono::milliseconds timeout = 5s) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!cond()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

}  // namespace status_test
