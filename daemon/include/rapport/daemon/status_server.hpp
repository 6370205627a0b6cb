// The status socket: a gpsd-style JSON protocol over a Unix stream socket
// (daemon/PROTOCOL.md). One status thread serves every client with poll();
// it only reads what the pipeline publishes, through two callbacks, so a slow
// or stuck client can never hold up the pipeline: sockets are non-blocking,
// each client has a bounded output buffer, and FRAME updates that do not fit
// are dropped and counted.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "rapport/daemon/snapshot.hpp"
#include "rapport/hal/robot_link.hpp"
#include "rapport/hal/status.hpp"

namespace rapport::daemon {

// The robot link's side of the activity (the link thread implements it):
// the controller's requests, served beside ?ACTIVITY on the same activity
// (and its MOTION, as ?MOTION is), their answers, and the summary of every
// activity that stops, whoever stopped it. Called on the status thread only.
class ActivityPort {
 public:
  virtual ~ActivityPort() = default;
  virtual bool take_request(hal::ActivityRequest& out) noexcept = 0;
  virtual void answer(const hal::ActivityRequest& request, hal::RequestResult result) noexcept = 0;
  virtual bool send_summary(const hal::ActivitySummary& summary) noexcept = 0;
};

// Slots beyond max_clients for the daemon's own user and root (rapportctl,
// an operator), taken only when every regular slot is busy.
inline constexpr int kReservedSlots = 2;

struct StatusServerOptions {
  std::string socket_path;  // e.g. /run/rapportd/status.sock
  unsigned mode = 0660;     // of the socket file we create
  // Slots for clients; when all are taken a newcomer replaces the oldest
  // client that sent nothing, else the daemon's user (and root) gets one of
  // kReservedSlots more, else it is told ERROR and closed. Lowered by open()
  // to what RLIMIT_NOFILE allows.
  int max_clients = 32;
  double idle_timeout_s = 10.0;                  // a client that sends nothing is closed after it; 0: never
  std::size_t client_buffer_bytes = 256 * 1024;  // per-client output bound (min 8 KiB)
  std::string release = "0.1.0";                 // VERSION.release
  bool socket_activation = true;                 // adopt a socket passed by systemd
  int poll_timeout_ms = 10;                      // run()'s wake-up period
  // Where ?ACTIVITY's starts and summaries and motion changes go (the
  // daemon's log), one line per call; unset, nowhere.
  std::function<void(const std::string&)> log_notice;
  std::function<void(const std::string&)> log_warning;  // max_clients lowered to fit RLIMIT_NOFILE
  // ?EXPLAIN's rule bases (the daemon's [detection] fuzzy_dir; "" built in),
  // loaded by open().
  std::string fuzzy_dir;
  // The robot link's activity requests and summaries; null without a link.
  // Must outlive run().
  ActivityPort* activity_port = nullptr;
  // ?MOTION and the controller's MOTION: tell the pipeline that the robot
  // moves, and read it back (Pipeline::set_moving, moving). Unset: ?MOTION
  // is an ERROR and MOTION is refused.
  std::function<void(bool)> set_moving;
  std::function<bool()> moving;
};

// What open() would find wrong with binding `path`, short of binding it (for
// --check-config): too long for a Unix socket, a parent that is a file, a
// file of another kind at the path.
Status check_socket_path(const std::string& path);

class StatusServer {
 public:
  // read_snapshot copies the latest snapshot out (called on ?STATUS / ?PEOPLE);
  // pop_report pops one FrameReport, false when the queue is empty (drained
  // every loop iteration whether or not anyone watches). Both run on the
  // thread that calls run().
  StatusServer(StatusServerOptions opts, std::function<void(StatusSnapshot&)> read_snapshot,
               std::function<bool(FrameReport&)> pop_report);
  ~StatusServer();  // calls close()
  StatusServer(const StatusServer&) = delete;
  StatusServer& operator=(const StatusServer&) = delete;

  // Adopts a listening AF_UNIX stream socket from systemd (sd_listen_fds; one
  // whose path matches socket_path is preferred) or else binds socket_path:
  // creates the parent directory if missing, removes a stale socket file left
  // by a dead process, refuses (error) when a live process is listening on it
  // or the path is not a socket, and sets the file's mode to opts.mode.
  Status open();
  // The status thread's loop; returns soon (<= poll_timeout_ms) after `stop`
  // becomes true. Call after a successful open().
  void run(const std::atomic<bool>& stop);
  // Closes every client and the listening socket; unlinks the socket file if
  // this server created it (and it is still the same file). Idempotent. Call
  // after run() has returned.
  void close();

  // Safe from any thread.
  std::uint64_t dropped_updates() const;  // FRAME updates dropped, all clients, ever
  int clients() const;                    // currently connected
  bool socket_activated() const;          // open() adopted a systemd socket
  const std::string& socket_path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rapport::daemon
