// Test harness: runs the real rapportd binary and talks to it through its
// real interfaces (status socket, NOTIFY_SOCKET, signals).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rapport::test {

std::string temp_dir(const std::string& tag);
std::string read_file(const std::string& path);

// A child process with its stderr captured to a file.
class Daemon {
 public:
  Daemon(std::vector<std::string> args, std::map<std::string, std::string> env = {},
         bool inherit_notify_pid_env = false);
  ~Daemon();
  pid_t pid() const { return pid_; }
  bool running();
  // Waits for exit; returns the exit code, or -signal, or nullopt on timeout.
  std::optional<int> wait(std::chrono::milliseconds timeout);
  void signal(int sig);
  std::string log() const { return read_file(log_path_); }

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
  std::string log_path_;
};

// Runs a command to completion; returns {exit code, stderr+stdout}.
std::pair<int, std::string> run_command(const std::vector<std::string>& args,
                                        std::chrono::milliseconds timeout = std::chrono::seconds(60));

// A status-protocol client: one JSON object per line.
class StatusClient {
 public:
  bool connect(const std::string& path, std::chrono::milliseconds timeout);
  ~StatusClient();
  bool send(const std::string& request);
  // The next object, or nullopt on timeout/close.
  std::optional<nlohmann::json> next(std::chrono::milliseconds timeout);
  // Sends `request` and returns the first reply of class `cls`.
  std::optional<nlohmann::json> query(const std::string& request, const std::string& cls,
                                      std::chrono::milliseconds timeout = std::chrono::seconds(5));

 private:
  int fd_ = -1;
  std::string buf_;
};

// Plays systemd's side of the notify protocol: a datagram socket at a path.
class NotifyListener {
 public:
  explicit NotifyListener(const std::string& path);
  ~NotifyListener();
  const std::string& path() const { return path_; }
  // Next datagram within the timeout.
  std::optional<std::string> next(std::chrono::milliseconds timeout);
  // Waits for a datagram containing `needle`; collects everything seen.
  bool wait_for(const std::string& needle, std::chrono::milliseconds timeout);
  const std::vector<std::pair<std::chrono::steady_clock::time_point, std::string>>& seen() const { return seen_; }

 private:
  int fd_ = -1;
  std::string path_;
  std::vector<std::pair<std::chrono::steady_clock::time_point, std::string>> seen_;
};

}  // namespace rapport::test
