#include <sys/stat.h>
#include <sys/wait.h>

#include <fstream>
#include <memory>
#include <vector>

#include "rapport/daemon/snapshot.hpp"
#include "status_test_util.hpp"

using namespace status_test;
using namespace rapport::daemon;

TEST_F(StatusServerTest, VersionOnConnectAndOnRequest) {
  start();
  RawClient c(path);
  ASSERT_TRUE(c.connected());
  auto v = c.json();
  ASSERT_TRUE(v);
  EXPECT_EQ(v->dump(), R"({"class":"VERSION","release":"9.9.9-test","proto_major":1,"proto_minor":10})");
  c.send("?VERSION;");
  auto v2 = c.json();
  ASSERT_TRUE(v2);
  EXPECT_EQ(*v2, *v);
}

TEST_F(StatusServerTest, StatusReflectsLatestSnapshotAndClients) {
  StatusSnapshot s;
  s.processed = 77;
  s.dropped = 5;
  s.people.count = 2;
  s.start_mono_ns = rapport::hal::now().mono_ns - 3'000'000'000LL;
  pipe.set(s);
  start();
  auto c = client();
  auto c2 = client();
  c->send("?STATUS;");
  auto j = c->json();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["class"], "STATUS");
  for (const char* k : {"uptime_s", "source", "frames", "fps", "budget_ms", "frame_ms", "deadline_misses", "stages",
                        "allocations_per_frame", "tracker_budget_cuts", "people", "clients"})
    EXPECT_TRUE(j->contains(k)) << k;
  EXPECT_EQ((*j)["frames"]["processed"], 77);
  EXPECT_EQ((*j)["frames"]["dropped"], 5);
  EXPECT_EQ((*j)["people"], 2);
  EXPECT_GE((*j)["uptime_s"].get<double>(), 3.0);
  EXPECT_EQ((*j)["clients"]["connected"], 2);
  EXPECT_EQ((*j)["clients"]["dropped_updates"], 0);
  EXPECT_EQ((*j)["stages"].size(), static_cast<std::size_t>(kStageCount));

  s.processed = 78;  // the next request sees the new snapshot
  pipe.set(s);
  c->send("?STATUS;\n");
  j = c->json();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["frames"]["processed"], 78);
}

TEST_F(StatusServerTest, PeopleListsTrackedPeople) {
  start();
  auto c = client();
  c->send("?PEOPLE;");
  auto j = c->json();
  ASSERT_TRUE(j);
  EXPECT_EQ(j->dump(), R"({"class":"PEOPLE","sequence":0,"people":[]})");

  StatusSnapshot s;
  s.sequence = 12;
  s.people.count = 2;
  s.people.person[0].id = 4;
  s.people.person[1].id = 9;
  s.people.person[1].distance_m = 2.5f;
  pipe.set(s);
  c->send("?PEOPLE;");
  j = c->json();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["sequence"], 12);
  ASSERT_EQ((*j)["people"].size(), 2u);
  EXPECT_EQ((*j)["people"][1]["id"], 9);
  EXPECT_DOUBLE_EQ((*j)["people"][1]["distance_m"].get<double>(), 2.5);
  EXPECT_TRUE((*j)["people"][0].contains("human_response"));
}

TEST_F(StatusServerTest, DetectionsShowTheLastFramesVerdicts) {
  start();
  auto c = client();
  StatusSnapshot s;
  s.sequence = 40;
  s.detection_enabled = true;
  s.detection.faces_count = 1;
  s.detection.faces[0].outcome = rapport::perception::FaceOutcome::FailedFst2;  // fst2
  s.detection.faces[0].verdict.similar_depth = 0.3f;
  pipe.set(s);
  c->send("?DETECTIONS;");
  auto j = c->json();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["class"], "DETECTIONS");
  EXPECT_EQ((*j)["sequence"], 40);
  ASSERT_EQ((*j)["faces"].size(), 1u);
  EXPECT_EQ((*j)["faces"][0]["outcome"], "fst2");
  EXPECT_DOUBLE_EQ((*j)["faces"][0]["fst2"]["similar_depth"].get<double>(), 0.3);
  c->send("?DETECTIONS={\"bad json\";");
  j = c->json();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["class"], "ERROR");
}

TEST_F(StatusServerTest, ErrorsKeepTheConnectionUsable) {
  start();
  auto c = client();
  for (const std::string bad :
       {"?FOO;", "STATUS;", "?WATCH={\"enable\":tru;", "?WATCH=[1,2];", "?WATCH={\"max_hz\":-1};",
        "?WATCH={\"enable\":1};", "?STATUS=nonsense;", "?;", "?status;", "?VERSION x;"}) {
    c->send(bad);
    auto j = c->json();
    ASSERT_TRUE(j) << bad;
    EXPECT_EQ((*j)["class"], "ERROR") << bad;
    EXPECT_TRUE((*j)["message"].is_string() && !(*j)["message"].get<std::string>().empty());
  }
  c->send("?VERSION;");
  auto j = c->json();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["class"], "VERSION");
  // The failed WATCH requests changed nothing.
  c->send("?WATCH;");
  j = c->json();
  ASSERT_TRUE(j);
  EXPECT_EQ(j->dump(), R"({"class":"WATCH","enable":false,"max_hz":0.0})");
}

TEST_F(StatusServerTest, SplitAndPipelinedRequests) {
  start();
  auto c = client();
  // One request byte by byte, with pauses so the server sees separate reads.
  for (char ch : std::string("?STATUS;")) {
    c->send(std::string(1, ch));
    std::this_thread::sleep_for(3ms);
  }
  auto j = c->json();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["class"], "STATUS");
  // A ';' inside a JSON string does not end the request.
  c->send("?VERSION;?PEOPLE;\n?STATUS;  ?WATCH={\"note\":\"a;b\",\"enable\":false};?VER");
  c->send("SION;");
  for (const char* cls : {"VERSION", "PEOPLE", "STATUS", "WATCH", "VERSION"}) {
    j = c->json();
    ASSERT_TRUE(j) << cls;
    EXPECT_EQ((*j)["class"], cls);
  }
  // Newline-terminated requests (typed into nc) work too.
  c->send("?VERSION\n");
  j = c->json();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["class"], "VERSION");
}

TEST_F(StatusServerTest, OverlongRequestIsDiscarded) {
  start();
  auto c = client();
  c->send("?WATCH={\"x\":\"" + std::string(6000, 'a'));
  auto j = c->json();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["class"], "ERROR");
  EXPECT_NE((*j)["message"].get<std::string>().find("too long"), std::string::npos);
  c->send(std::string(3000, 'b') + "\"};?VERSION;");  // rest of the long one, then a good one
  j = c->json();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["class"], "VERSION");
}

TEST_F(StatusServerTest, LastRequestIsServedAfterHalfClose) {
  start();
  auto c = client();
  c->send("?VERSION");  // no terminator, then EOF
  c->shutdown_write();
  auto j = c->json();
  ASSERT_TRUE(j);
  EXPECT_EQ((*j)["class"], "VERSION");
  EXPECT_FALSE(c->line(2s));
  EXPECT_TRUE(c->eof());
  EXPECT_TRUE(wait_for([&] { return srv->server.clients() == 0; }));
}

TEST_F(StatusServerTest, TwentyClientsAtOnce) {
  start();
  std::vector<std::unique_ptr<RawClient>> cs;
  for (int i = 0; i < 20; ++i) cs.push_back(client());
  EXPECT_TRUE(wait_for([&] { return srv->server.clients() == 20; }));
  for (auto& c : cs) c->send("?STATUS;");
  for (auto& c : cs) {
    auto j = c->json();
    ASSERT_TRUE(j);
    EXPECT_EQ((*j)["clients"]["connected"], 20);
  }
  cs.resize(5);
  EXPECT_TRUE(wait_for([&] { return srv->server.clients() == 5; }));
}

TEST_F(StatusServerTest, WatchStreamsFramesAndStops) {
  start();
  auto c = client();
  c->send("?WATCH={\"enable\":true};");
  auto w = c->json();
  ASSERT_TRUE(w);
  EXPECT_EQ(w->dump(), R"({"class":"WATCH","enable":true,"max_hz":0.0})");
  const std::int64_t t0 = 1'797'106'669'000'000'000LL;
  for (int i = 1; i <= 5; ++i) pipe.push(make_report(static_cast<std::uint64_t>(i), t0 + i * 66'666'667LL, 2));
  for (int i = 1; i <= 5; ++i) {
    auto f = c->json();
    ASSERT_TRUE(f);
    EXPECT_EQ((*f)["class"], "FRAME");
    EXPECT_EQ((*f)["sequence"], i);
    EXPECT_EQ((*f)["people"].size(), 2u);
    EXPECT_EQ((*f)["time"].get<std::string>().substr(0, 20), "2026-12-12T20:17:49.");
    EXPECT_DOUBLE_EQ((*f)["frame_ms"].get<double>(), 8.25);
    EXPECT_DOUBLE_EQ((*f)["latency_ms"].get<double>(), 20.5);
  }
  c->send("?WATCH={\"enable\":false};");
  w = c->json();
  ASSERT_TRUE(w);
  EXPECT_EQ((*w)["enable"], false);
  for (int i = 6; i <= 10; ++i) pipe.push(make_report(static_cast<std::uint64_t>(i), t0 + i * 66'666'667LL));
  ASSERT_TRUE(pipe.wait_drained());
  c->send("?VERSION;");
  auto v = c->json();
  ASSERT_TRUE(v);
  EXPECT_EQ((*v)["class"], "VERSION");  // no FRAME in between
}

TEST_F(StatusServerTest, WatchRateLimitFollowsCaptureTime) {
  start();
  auto limited = client();
  auto full = client();
  limited->send("?WATCH={\"enable\":true,\"max_hz\":5};");
  auto w = limited->json();
  ASSERT_TRUE(w);
  EXPECT_DOUBLE_EQ((*w)["max_hz"].get<double>(), 5.0);
  full->send("?WATCH={};");  // an object enables, like gpsd
  ASSERT_TRUE(full->expect("WATCH"));
  // 2 s of frames at 30 fps, pushed all at once: the limit is on capture time.
  const std::int64_t t0 = 1'797'106'669'000'000'000LL;
  for (int i = 0; i < 60; ++i) pipe.push(make_report(static_cast<std::uint64_t>(i), t0 + i * 33'333'333LL));
  for (int i = 0; i < 60; ++i) {
    auto f = full->json();
    ASSERT_TRUE(f);
    ASSERT_EQ((*f)["sequence"], i);
  }
  limited->send("?VERSION;");
  std::vector<int> got;
  for (;;) {
    auto j = limited->json();
    ASSERT_TRUE(j);
    if ((*j)["class"] == "VERSION") break;
    got.push_back((*j)["sequence"].get<int>());
  }
  EXPECT_EQ(got, (std::vector<int>{0, 6, 12, 18, 24, 30, 36, 42, 48, 54}));
  EXPECT_EQ(srv->server.dropped_updates(), 0u);
}

// The heart of it: a client that never reads must not stall the pipeline's
// queue, nor other clients; its missed FRAMEs are dropped and counted, and a
// request it sends is still answered once it reads again.
TEST_F(StatusServerTest, StuckClientDoesNotBlockOthersAndItsDropsAreCounted) {
  auto o = options(path);
  o.client_buffer_bytes = 32 * 1024;
  start(o);
  auto stuck = client();
  auto good = client();
  stuck->send("?WATCH={\"enable\":true};");
  good->send("?WATCH={\"enable\":true};");
  ASSERT_TRUE(good->expect("WATCH"));

  std::atomic<std::uint64_t> good_last{0};
  std::atomic<int> good_frames{0};
  std::atomic<bool> good_ok{true};
  std::thread reader([&] {
    for (;;) {
      auto j = good->json(10s);
      if (!j) break;
      if ((*j)["class"] != "FRAME") continue;
      const auto seq = (*j)["sequence"].get<std::uint64_t>();
      if (seq != good_last.load() + 1) good_ok = false;
      good_last.store(seq);
      if (++good_frames == 1000) break;
    }
  });
  const std::int64_t t0 = 1'797'106'669'000'000'000LL;
  bool paced = true;
  for (std::uint64_t i = 1; i <= 1000 && paced; i += 5) {
    for (std::uint64_t k = i; k < i + 5; ++k)
      pipe.push(make_report(k, t0 + static_cast<std::int64_t>(k) * 66'666'667LL, 4));
    paced = wait_for([&] { return good_last.load() >= i + 4; }, 10s);
  }
  reader.join();
  ASSERT_TRUE(paced) << "good client stalled at " << good_last.load();
  EXPECT_TRUE(good_ok.load());
  EXPECT_EQ(good_frames.load(), 1000);
  EXPECT_EQ(pipe.queued(), 0u);  // the pipeline's queue kept draining

  const std::uint64_t dropped = srv->server.dropped_updates();
  EXPECT_GT(dropped, 0u);
  // The good client can query while the stuck one is stuck.
  good->send("?STATUS;");
  auto st = good->expect("STATUS");
  ASSERT_TRUE(st);
  EXPECT_EQ((*st)["clients"]["dropped_updates"], dropped);

  // The stuck client asks something, then finally reads: an unbroken prefix of
  // frames, then (after any gap) later frames only, and the reply at the end.
  stuck->send("?VERSION;");
  std::this_thread::sleep_for(50ms);
  int received = 0;
  std::uint64_t last = 0;
  bool saw_reply = false;
  stuck->expect("WATCH");
  for (;;) {
    auto j = stuck->json(2s);
    ASSERT_TRUE(j) << "after " << received << " frames";
    if ((*j)["class"] == "VERSION") {
      saw_reply = true;
      break;
    }
    ASSERT_EQ((*j)["class"], "FRAME");
    const auto seq = (*j)["sequence"].get<std::uint64_t>();
    EXPECT_GT(seq, last);
    last = seq;
    ++received;
  }
  EXPECT_TRUE(saw_reply);
  EXPECT_EQ(static_cast<std::uint64_t>(received) + dropped, 1000u);
}

// --- the socket file ---------------------------------------------------------

namespace {

// Leaves a socket file behind as a crashed daemon would: bound, then closed.
void make_stale_socket(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  ::close(fd);
}

mode_t file_mode(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return 0;
  return st.st_mode;
}

}  // namespace

TEST_F(StatusServerTest, SocketIsCreatedWithModeInNewParentDirectory) {
  const std::string nested = dir.file("run/rapportd/status.sock");
  // A restrictive umask must not change the result: the mode is set explicitly.
  const mode_t old = ::umask(077);
  auto o = options(nested);
  StatusServer server(o, pipe.reader(), pipe.popper());
  const rapport::Status s = server.open();
  ::umask(old);
  ASSERT_TRUE(s) << s.message();
  EXPECT_TRUE(S_ISSOCK(file_mode(nested)));
  EXPECT_EQ(file_mode(nested) & 07777, 0660u);
  EXPECT_TRUE(S_ISDIR(file_mode(dir.file("run/rapportd"))));
  EXPECT_FALSE(server.socket_activated());
  server.close();
  EXPECT_EQ(file_mode(nested), 0u) << "close() removes the socket file it created";

  o.mode = 0600;
  StatusServer server2(o, pipe.reader(), pipe.popper());
  ASSERT_TRUE(server2.open());
  EXPECT_EQ(file_mode(nested) & 07777, 0600u);
}

TEST_F(StatusServerTest, StaleSocketIsReplaced) {
  make_stale_socket(path);
  ASSERT_TRUE(S_ISSOCK(file_mode(path)));
  start();
  auto c = client();
  c->send("?VERSION;");
  EXPECT_TRUE(c->expect("VERSION"));
}

TEST_F(StatusServerTest, RefusesToStealALiveSocket) {
  start();
  {
    StatusServer second(options(path), pipe.reader(), pipe.popper());
    const rapport::Status s = second.open();
    ASSERT_FALSE(s);
    EXPECT_NE(s.message().find("already listening"), std::string::npos) << s.message();
    second.close();  // must not unlink the first server's socket
  }
  EXPECT_TRUE(S_ISSOCK(file_mode(path)));
  auto c = client();
  c->send("?VERSION;");
  EXPECT_TRUE(c->expect("VERSION"));
}

TEST_F(StatusServerTest, RefusesToReplaceANonSocket) {
  { std::ofstream(path) << "precious"; }
  StatusServer server(options(path), pipe.reader(), pipe.popper());
  const rapport::Status s = server.open();
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("not a socket"), std::string::npos) << s.message();
  server.close();
  std::ifstream in(path);
  std::string content;
  in >> content;
  EXPECT_EQ(content, "precious");
}

TEST_F(StatusServerTest, CloseLeavesASuccessorsSocketAlone) {
  StatusServer first(options(path), pipe.reader(), pipe.popper());
  ASSERT_TRUE(first.open());
  ASSERT_EQ(::unlink(path.c_str()), 0);  // e.g. an operator removed it and a new daemon bound
  make_stale_socket(path);
  first.close();
  EXPECT_TRUE(S_ISSOCK(file_mode(path)));
}

// systemd passes the listening socket as fd 3 with LISTEN_FDS/LISTEN_PID. Done
// in a child process so fd 3 and the environment of the test runner stay intact.
TEST(StatusServerActivation, AdoptsSocketFromSystemd) {
  TempDir dir;
  const std::string path = dir.file("activated.sock");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof addr.sun_path - 1);
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, 4) != 0) ::_exit(10);
    if (::dup2(fd, 3) != 3) ::_exit(11);
    if (fd != 3) ::close(fd);
    ::setenv("LISTEN_FDS", "1", 1);
    ::setenv("LISTEN_PID", std::to_string(::getpid()).c_str(), 1);
    FakePipeline pipe;
    auto o = options(dir.file("configured-elsewhere.sock"));
    o.socket_activation = true;
    StatusServer server(o, pipe.reader(), pipe.popper());
    if (!server.open()) ::_exit(12);
    if (!server.socket_activated()) ::_exit(13);
    if (file_mode(dir.file("configured-elsewhere.sock")) != 0) ::_exit(14);  // did not bind its own
    if (server.socket_path() != path) ::_exit(18);                           // reports the socket it really serves
    // Serve one iteration: a client connecting to the activated path gets VERSION.
    RawClient c(path);
    if (!c.connected()) ::_exit(15);
    std::atomic<bool> stop{false};
    std::thread t([&] { server.run(stop); });
    auto v = c.json(5s);
    stop = true;
    t.join();
    if (!v || (*v)["class"] != "VERSION") ::_exit(16);
    server.close();
    if (!S_ISSOCK(file_mode(path))) ::_exit(17);  // systemd's socket file is not ours to remove
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "child failed at step " << WEXITSTATUS(status);
}
