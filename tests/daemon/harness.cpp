#include "harness.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace rapport::test {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string temp_dir(const std::string& tag) {
  std::string tmpl = (fs::temp_directory_path() / ("rapport-" + tag + "-XXXXXX")).string();
  if (!mkdtemp(tmpl.data())) return {};
  return tmpl;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {
pid_t spawn(const std::vector<std::string>& args, const std::map<std::string, std::string>& env, bool notify_pid,
            const std::string& log_path) {
  pid_t pid = fork();
  if (pid != 0) return pid;
  int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    dup2(fd, STDERR_FILENO);
    dup2(fd, STDOUT_FILENO);
    close(fd);
  }
  for (const auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
  if (notify_pid) setenv("WATCHDOG_PID", std::to_string(getpid()).c_str(), 1);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execv(argv[0], argv.data());
  _exit(127);
}
}  // namespace

Daemon::Daemon(std::vector<std::string> args, std::map<std::string, std::string> env, bool notify_pid) {
  log_path_ = temp_dir("log") + "/daemon.log";
  pid_ = spawn(args, env, notify_pid, log_path_);
}

Daemon::~Daemon() {
  if (running()) {
    ::kill(pid_, SIGKILL);
    wait(std::chrono::seconds(5));
  }
}

bool Daemon::running() {
  if (status_) return false;
  int st = 0;
  pid_t r = waitpid(pid_, &st, WNOHANG);
  if (r == pid_) {
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : -WTERMSIG(st);
    return false;
  }
  return r == 0;
}

std::optional<int> Daemon::wait(std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (running()) {
    if (Clock::now() > end) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return status_;
}

void Daemon::signal(int sig) { ::kill(pid_, sig); }

std::pair<int, std::string> run_command(const std::vector<std::string>& args, std::chrono::milliseconds timeout) {
  Daemon d(args);
  auto rc = d.wait(timeout);
  return {rc.value_or(-1000), d.log()};
}

bool StatusClient::connect(const std::string& path, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    fd_ = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) return true;
    close(fd_);
    fd_ = -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

StatusClient::~StatusClient() {
  if (fd_ >= 0) close(fd_);
}

bool StatusClient::send(const std::string& request) {
  return ::send(fd_, request.data(), request.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(request.size());
}

std::optional<nlohmann::json> StatusClient::next(std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  for (;;) {
    if (auto nl = buf_.find('\n'); nl != std::string::npos) {
      std::string line = buf_.substr(0, nl);
      buf_.erase(0, nl + 1);
      return nlohmann::json::parse(line, nullptr, false);
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()).count();
    if (left <= 0) return std::nullopt;
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left)) <= 0) return std::nullopt;
    char chunk[65536];
    ssize_t n = recv(fd_, chunk, sizeof chunk, 0);
    if (n <= 0) return std::nullopt;
    buf_.append(chunk, static_cast<size_t>(n));
  }
}

std::optional<nlohmann::json> StatusClient::query(const std::string& request, const std::string& cls,
                                                  std::chrono::milliseconds timeout) {
  if (!send(request)) return std::nullopt;
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    auto j = next(std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()));
    if (!j) return std::nullopt;
    if (j->is_object() && j->value("class", "") == cls) return j;
  }
  return std::nullopt;
}

NotifyListener::NotifyListener(const std::string& path) : path_(path) {
  fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path.c_str());
  unlink(path.c_str());
  if (bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) ::perror("notify listener: bind");
}

NotifyListener::~NotifyListener() {
  close(fd_);
  unlink(path_.c_str());
}

std::optional<std::string> NotifyListener::next(std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  if (poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return std::nullopt;
  char buf[4096];
  ssize_t n = recv(fd_, buf, sizeof buf, 0);
  if (n < 0) return std::nullopt;
  std::string msg(buf, static_cast<size_t>(n));
  seen_.emplace_back(Clock::now(), msg);
  return msg;
}

bool NotifyListener::wait_for(const std::string& needle, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (Clock::now() < end) {
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now());
    auto m = next(left);
    if (m && m->find(needle) != std::string::npos) return true;
  }
  return false;
}

}  // namespace rapport::test
