// Runs Aravis' fake GigE Vision camera (arv-fake-gv-camera-0.8) on the
// loopback interface for the duration of one test. It listens on the fixed
// GVCP port 3956, so these tests carry a CTest RESOURCE_LOCK.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

extern char** environ;

namespace rapport::test {

inline std::string find_in_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  std::size_t pos = 0;
  while (pos <= dirs.size()) {
    std::size_t end = dirs.find(':', pos);
    if (end == std::string::npos) end = dirs.size();
    const std::string candidate = dirs.substr(pos, end - pos) + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    pos = end + 1;
  }
  return {};
}

// True when something is bound to 127.0.0.1:3956/udp (or 0.0.0.0:3956):
// read from /proc, so checking sends nothing on the network.
inline bool gvcp_port_bound() {
  std::FILE* f = std::fopen("/proc/net/udp", "r");
  if (f == nullptr) return false;
  char line[512];
  bool bound = false;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strstr(line, " 0100007F:0F74 ") != nullptr || std::strstr(line, " 00000000:0F74 ") != nullptr)
      bound = true;
  }
  std::fclose(f);
  return bound;
}

class FakeCamera {
 public:
  static constexpr const char* kBinary = "arv-fake-gv-camera-0.8";
  static constexpr const char* kAddress = "127.0.0.1";

  FakeCamera() = default;
  FakeCamera(const FakeCamera&) = delete;
  FakeCamera& operator=(const FakeCamera&) = delete;
  ~FakeCamera() { stop(); }

  // Empty on success, else why the camera is unavailable (a reason to skip).
  std::string start() {
    const std::string bin = find_in_path(kBinary);
    if (bin.empty()) return std::string(kBinary) + " not found (install aravis-tools)";
    if (gvcp_port_bound()) return "UDP port 3956 on loopback is already in use";
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    std::string a0 = bin, a1 = "-i", a2 = kAddress;
    char* argv[] = {a0.data(), a1.data(), a2.data(), nullptr};
    const int rc = posix_spawn(&pid_, bin.c_str(), &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) {
      pid_ = -1;
      return "cannot start " + bin + ": " + std::strerror(rc);
    }
    // Ready when its GVCP socket is bound.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!gvcp_port_bound()) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return std::string(kBinary) + " exited at start";
      }
      if (std::chrono::steady_clock::now() > deadline) {
        stop();
        return std::string(kBinary) + " did not bind port 3956 within 10 s";
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return {};
  }

  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 300; ++i) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

  bool running() const { return pid_ > 0; }

 private:
  pid_t pid_ = -1;
};

}  // namespace rapport::test
