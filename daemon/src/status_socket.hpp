// The status server's listening socket and its file: adopted from systemd
// (socket activation) or bound at a path, and on close the file removed only
// while it is still ours. Internal to the status server.
#pragma once

#include <sys/types.h>

#include <string>

#include "rapport/hal/status.hpp"

namespace rapport::daemon {

struct ListenSocket {
  int fd = -1;
  bool activated = false;     // passed by systemd
  bool created_file = false;  // we bound the path (and so unlink it)
  dev_t file_dev = 0;
  ino_t file_ino = 0;
};

// Adopts an AF_UNIX stream socket passed by systemd (one bound at `path`
// preferred), non-blocking and close-on-exec; `path` becomes the path it is
// really bound to. fd stays -1 when systemd passed none.
Status adopt_activated_socket(std::string& path, ListenSocket& out);

// Binds and listens at `path` with exactly `mode`: creates missing parent
// directories, replaces a stale socket file a dead process left, refuses a
// path a live process listens on or that is not a socket.
Status bind_socket_path(const std::string& path, unsigned mode, ListenSocket& out);

// Closes the socket; unlinks the file only if it is the one we created (a
// successor may have replaced it already).
void close_listen_socket(ListenSocket& s, const std::string& path);

}  // namespace rapport::daemon
