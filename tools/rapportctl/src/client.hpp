// A blocking, line-oriented client of the status socket (daemon/PROTOCOL.md).
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace rapportctl {

class Connection {
 public:
  enum class Read { Ok, Timeout, Closed, Error };

  Connection() = default;
  ~Connection();
  Connection(Connection&& other) noexcept;
  Connection& operator=(Connection&& other) noexcept;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // False with `error` set ("cannot connect to PATH: REASON") on failure.
  bool connect(const std::string& path, std::string& error);
  bool send(std::string_view request, std::string& error);
  // Next line from the server, parsed (key order kept) and raw (without CR LF).
  // timeout_ms < 0 waits forever. A line that is not a JSON object is an Error.
  Read next(nlohmann::ordered_json& out, std::string& raw, int timeout_ms, std::string& error);
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  std::string buf_;
};

// $RAPPORT_STATUS_SOCKET, else /run/rapportd/status.sock.
std::string default_socket_path();

}  // namespace rapportctl
