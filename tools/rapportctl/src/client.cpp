#include "client.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <system_error>

#include "rapport/daemon/protocol.hpp"

namespace rapportctl {
namespace {
std::string errno_text(int e) { return std::error_code(e, std::system_category()).message(); }
constexpr std::size_t kMaxLine = 1 << 20;  // a sane bound on one server line
}  // namespace

Connection::~Connection() {
  if (fd_ >= 0) ::close(fd_);
}
Connection::Connection(Connection&& other) noexcept : fd_(other.fd_), buf_(std::move(other.buf_)) { other.fd_ = -1; }
Connection& Connection::operator=(Connection&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    buf_ = std::move(other.buf_);
    other.fd_ = -1;
  }
  return *this;
}

bool Connection::connect(const std::string& path, std::string& error) {
  sockaddr_un addr{};
  if (path.empty() || path.size() >= sizeof addr.sun_path) {
    error = "cannot connect to " + path + ": invalid socket path";
    return false;
  }
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.data(), path.size());
  fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0 || ::connect(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    error = "cannot connect to " + path + ": " + errno_text(errno);
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    return false;
  }
  return true;
}

bool Connection::send(std::string_view request, std::string& error) {
  while (!request.empty()) {
    const ssize_t n = ::send(fd_, request.data(), request.size(), MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      error = "cannot send to rapportd: " + errno_text(errno);
      return false;
    }
    request.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

Connection::Read Connection::next(nlohmann::ordered_json& out, std::string& raw, int timeout_ms, std::string& error) {
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::milliseconds(timeout_ms < 0 ? 0 : timeout_ms);
  for (;;) {
    if (const auto nl = buf_.find('\n'); nl != std::string::npos) {
      raw.assign(buf_, 0, nl);
      buf_.erase(0, nl + 1);
      if (!raw.empty() && raw.back() == '\r') raw.pop_back();
      if (raw.empty()) continue;
      out = nlohmann::ordered_json::parse(raw, nullptr, false);
      if (out.is_discarded() || !out.is_object()) {
        error = "rapportd sent something that is not a JSON object: " + raw.substr(0, 80);
        return Read::Error;
      }
      return Read::Ok;
    }
    if (buf_.size() > kMaxLine) {
      error = "rapportd sent an over-long line";
      return Read::Error;
    }
    int wait = -1;
    if (timeout_ms >= 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock::now()).count();
      if (left <= 0) return Read::Timeout;
      wait = static_cast<int>(left);
    }
    pollfd p{fd_, POLLIN, 0};
    const int rc = ::poll(&p, 1, wait);
    if (rc < 0) {
      if (errno == EINTR) {
        error = "interrupted";
        return Read::Timeout;  // let the caller check its signal flag
      }
      error = "poll: " + errno_text(errno);
      return Read::Error;
    }
    if (rc == 0) continue;  // recompute; returns Timeout at the deadline
    char chunk[8192];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
    if (n == 0) return Read::Closed;
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      error = "cannot read from rapportd: " + errno_text(errno);
      return Read::Error;
    }
    buf_.append(chunk, static_cast<std::size_t>(n));
  }
}

std::string default_socket_path() {
  const char* env = std::getenv("RAPPORT_STATUS_SOCKET");
  return (env != nullptr && *env != '\0') ? std::string(env) : std::string(rapport::protocol::kDefaultSocket);
}

}  // namespace rapportctl
