// rapportctl end to end, against a server on a thread of this process.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <memory>
#include <sstream>
#include <vector>

#include "rapport/hal/clock.hpp"
#include "status_test_util.hpp"

using namespace status_test;
using namespace rapport::daemon;

namespace {

struct CtlRun {
  int exit_code = -1;
  std::string out, err;
};

// Runs rapportctl with `args`; `env` entries (NAME=VALUE) are added to ours.
// Everything is prepared before fork(): the child only dup2()s and exec()s.
CtlRun rapportctl(const std::vector<std::string>& args, const std::vector<std::string>& env = {},
                  bool stdout_is_tty = false, std::chrono::seconds timeout = 20s) {
  std::vector<std::string> argv_s{RAPPORTCTL_PATH};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_s;
  for (char** e = environ; *e != nullptr; ++e)
    if (std::strncmp(*e, "RAPPORT_STATUS_SOCKET=", 22) != 0) env_s.emplace_back(*e);
  env_s.insert(env_s.end(), env.begin(), env.end());
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);

  int out_pipe[2], err_pipe[2];
  CtlRun r;
  if (stdout_is_tty) {
    // A pseudo-terminal as stdout: out_pipe[0] is the master, [1] the slave.
    if (::openpty(&out_pipe[0], &out_pipe[1], nullptr, nullptr, nullptr) != 0) return r;
    ::fcntl(out_pipe[0], F_SETFD, FD_CLOEXEC);
    ::fcntl(out_pipe[1], F_SETFD, FD_CLOEXEC);
  } else if (::pipe2(out_pipe, O_CLOEXEC) != 0) {
    return r;
  }
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) return r;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out_pipe[1], 1);
    ::dup2(err_pipe[1], 2);
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&r.out, &r.err};
  const auto end = std::chrono::steady_clock::now() + timeout;
  int open_fds = 2;
  while (open_fds > 0 && std::chrono::steady_clock::now() < end) {
    if (::poll(fds, 2, 100) <= 0) continue;
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      char buf[4096];
      const ssize_t n = ::read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[i]->append(buf, static_cast<std::size_t>(n));
      } else {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  if (open_fds > 0) ::kill(pid, SIGKILL);
  for (auto& f : fds)
    if (f.fd >= 0) ::close(f.fd);
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

class RapportctlTest : public StatusServerTest {
 protected:
  void SetUp() override {
    StatusSnapshot s;
    s.sequence = 321;
    s.processed = 1230;
    s.captured = 1240;
    // 15 fps, the last frame just now (STATUS is asked within a few ms).
    const std::int64_t now = rapport::hal::mono_ns();
    for (int i = 0; i < 64; ++i) s.frame_times.add(now - (63 - i) * 66'666'667LL);
    std::strcpy(s.source_kind, "synthetic");
    s.source_state = rapport::hal::SourceState::Running;
    s.stages[1].p99_ms = 4.5f;
    s.people.count = 2;
    s.people.person[0].id = 1;
    s.people.person[0].distance_m = 1.25f;
    s.people.person[1].id = 2;
    s.people.person[1].interest = 0.875f;
    s.detection_enabled = true;
    s.totals.faces = 9;
    s.detection.foreground = rapport::perception::ForegroundKind::Background;
    s.detection.faces_count = 2;
    s.detection.accepted = 1;
    s.detection.faces[0].rect.width = 30;
    s.detection.faces[0].depth_m = 2.25f;
    s.detection.faces[0].outcome = rapport::perception::FaceOutcome::Accepted;  // accepted
    s.detection.faces[0].verdict.visible_person = 0.91f;
    s.detection.faces[1].depth_m = 4.5f;
    s.detection.faces[1].outcome = rapport::perception::FaceOutcome::FailedFst1;  // fst1
    s.detection.faces[1].verdict.visible_person = 0.25f;
    pipe.set(s);
    start();
  }

  // Feeds frames at ~200 Hz while `body` runs rapportctl.
  CtlRun with_frames(const std::function<CtlRun()>& body) {
    std::atomic<bool> done{false};
    std::thread feeder([&] {
      std::uint64_t seq = 1;
      while (!done.load()) {
        pipe.push(make_report(seq, 1'797'106'669'000'000'000LL + static_cast<std::int64_t>(seq) * 5'000'000LL, 1));
        ++seq;
        std::this_thread::sleep_for(5ms);
      }
    });
    CtlRun r = body();
    done = true;
    feeder.join();
    return r;
  }
};

}  // namespace

TEST(RapportctlNoDaemon, ClearErrorAndExitCode1) {
  TempDir dir;
  const std::string path = dir.file("nothing-here.sock");
  for (const char* cmd : {"status", "people", "version", "watch"}) {
    const CtlRun r = rapportctl({"--socket", path, cmd});
    EXPECT_EQ(r.exit_code, 1) << cmd;
    EXPECT_EQ(r.err, "rapportctl: cannot connect to " + path + ": No such file or directory — is rapportd running?\n")
        << cmd;
    EXPECT_TRUE(r.out.empty());
  }
}

TEST_F(RapportctlTest, StatusHumanAndJson) {
  CtlRun r = rapportctl({"--socket", path, "status"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("processed 1230"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("synthetic (running)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("15.00 fps"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("detect"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("4.500"), std::string::npos) << r.out;

  r = rapportctl({"status", "--json"}, {"RAPPORT_STATUS_SOCKET=" + path});  // path from the environment
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(lines(r.out).size(), 1u);
  const ojson j = ojson::parse(r.out);
  EXPECT_EQ(j["class"], "STATUS");
  EXPECT_EQ(j["frames"]["processed"], 1230);
  EXPECT_EQ(j["clients"]["connected"], 1);
}

TEST_F(RapportctlTest, PeopleHumanAndJson) {
  CtlRun r = rapportctl({"--socket", path, "people", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ojson j = ojson::parse(r.out);
  EXPECT_EQ(j["class"], "PEOPLE");
  EXPECT_EQ(j["sequence"], 321);
  ASSERT_EQ(j["people"].size(), 2u);
  r = rapportctl({"--socket", path, "people"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ls = lines(r.out);
  ASSERT_EQ(ls.size(), 4u) << r.out;  // sequence, header, two people
  EXPECT_NE(ls[1].find("interest"), std::string::npos);
  EXPECT_NE(ls[2].find("1.25"), std::string::npos) << ls[2];
  EXPECT_NE(ls[3].find("0.88"), std::string::npos) << ls[3];
}

TEST_F(RapportctlTest, DetectionsHumanAndJson) {
  CtlRun r = rapportctl({"--socket", path, "detections", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ojson j = ojson::parse(r.out);
  EXPECT_EQ(j["class"], "DETECTIONS");
  ASSERT_EQ(j["faces"].size(), 2u);
  r = rapportctl({"--socket", path, "detections"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ls = lines(r.out);
  ASSERT_EQ(ls.size(), 5u) << r.out;  // summary, timings, header, two faces
  EXPECT_NE(ls[3].find("accepted"), std::string::npos) << ls[3];
  EXPECT_NE(ls[3].find("0.91"), std::string::npos) << ls[3];
  EXPECT_NE(ls[4].find("fst1"), std::string::npos) << ls[4];
  EXPECT_NE(ls[4].find("4.50"), std::string::npos) << ls[4];
  r = rapportctl({"--socket", path, "status"});
  EXPECT_NE(r.out.find("detection  ready  last frame 2 faces, 1 accepted  totals: 9 faces"), std::string::npos)
      << r.out;
}

TEST_F(RapportctlTest, Version) {
  CtlRun r = rapportctl({"--socket", path, "version"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("rapportd 9.9.9-test (protocol 1.10)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.rfind("rapportctl ", 0), 0u) << r.out;
}

TEST_F(RapportctlTest, WatchJsonCountsFrames) {
  const CtlRun r = with_frames([&] { return rapportctl({"--socket", path, "watch", "--json", "--count", "3"}); });
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int frames = 0;
  std::uint64_t last = 0;
  for (const auto& l : lines(r.out)) {
    const ojson j = ojson::parse(l, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << l;
    if (j["class"] == "FRAME") {
      ++frames;
      EXPECT_GT(j["sequence"].get<std::uint64_t>(), last);
      last = j["sequence"].get<std::uint64_t>();
    }
  }
  EXPECT_EQ(frames, 3);
  EXPECT_EQ(ojson::parse(lines(r.out).front())["class"], "VERSION");
}

TEST_F(RapportctlTest, WatchPlainLinesWhenNotATerminal) {
  const CtlRun r = with_frames([&] {
    return rapportctl({"--socket", path, "watch", "--count", "2", "--max-hz", "50"});
  });
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << "no ANSI codes into a pipe";
  int frames = 0, statuses = 0;
  for (const auto& l : lines(r.out)) {
    if (l.rfind("FRAME ", 0) == 0) ++frames;
    if (l.rfind("STATUS ", 0) == 0) ++statuses;
  }
  EXPECT_EQ(frames, 2) << r.out;
  EXPECT_LE(statuses, 1);
}

TEST_F(RapportctlTest, WatchRedrawsInPlaceOnATerminal) {
  const CtlRun r = with_frames([&] { return rapportctl({"--socket", path, "watch", "--count", "3"}, {}, true); });
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Cleared once, then each update homes the cursor and redraws the table.
  EXPECT_EQ(r.out.rfind("\x1b[2J", 0), 0u);
  std::size_t homes = 0;
  for (auto pos = r.out.find("\x1b[H"); pos != std::string::npos; pos = r.out.find("\x1b[H", pos + 1)) ++homes;
  EXPECT_GE(homes, 3u);
  EXPECT_NE(r.out.find("3 frames seen"), std::string::npos);
  EXPECT_NE(r.out.find("stage ms"), std::string::npos);
  EXPECT_NE(r.out.find("interest"), std::string::npos);
}

TEST_F(RapportctlTest, DaemonErrorIsReported) {
  // A server that goes away mid-watch: rapportctl says so and exits 1.
  const CtlRun r = with_frames([&] {
    std::thread killer([&] {
      std::this_thread::sleep_for(300ms);
      srv.reset();
    });
    CtlRun run = rapportctl({"--socket", path, "watch", "--json"});
    killer.join();
    return run;
  });
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("closed the connection"), std::string::npos) << r.err;
}

TEST_F(RapportctlTest, ActivityStartShowAndStop) {
  CtlRun r = rapportctl({"--socket", path, "activity"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "no activity yet\n");
  r = rapportctl({"--socket", path, "activity", "stop"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no activity is running"), std::string::npos) << r.err;
  r = rapportctl({"--socket", path, "activity", "start", "greeting"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("activity greeting: running"), std::string::npos) << r.out;
  r = with_frames([&] {
    std::this_thread::sleep_for(100ms);
    return rapportctl({"--socket", path, "activity", "stop", "--json"});
  });
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ojson j = ojson::parse(r.out);
  EXPECT_EQ(j["class"], "ACTIVITY");
  EXPECT_EQ(j["active"], false);
  ASSERT_GE(j["frames"].get<int>(), 1);
  ASSERT_EQ(j["people"].size(), 1u);
  EXPECT_NEAR(j["people"][0]["mean"].get<double>(), 0.5, 1e-3);  // make_report's HR
  r = rapportctl({"--socket", path, "activity"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("activity greeting: ended"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0.500"), std::string::npos) << r.out;
}

TEST_F(RapportctlTest, ExplainShowsEachSystemsRules) {
  CtlRun r = rapportctl({"--socket", path, "explain", "1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("person 1, frame 321"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Interest: Attention="), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  rule "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("RAM:"), std::string::npos) << r.out;
  r = rapportctl({"--socket", path, "explain", "99"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no person 99"), std::string::npos) << r.err;
}

// rapportctl motion: shows, starts and stops what the pipeline is told.
class RapportctlMotionTest : public StatusServerTest {
 protected:
  std::atomic<bool> moving{false};
  void SetUp() override {
    StatusSnapshot s;
    s.detection.foreground = rapport::perception::ForegroundKind::Background;
    pipe.set(s);
    StatusServerOptions o = options(path);
    o.set_moving = [this](bool m) { moving.store(m); };
    o.moving = [this] { return moving.load(); };
    start(std::move(o));
  }
};

TEST_F(RapportctlMotionTest, ShowsStartsAndStops) {
  CtlRun r = rapportctl({"--socket", path, "motion"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "robot still; last frame's foreground: background\n");
  r = rapportctl({"--socket", path, "motion", "start"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "robot moving; last frame's foreground: background\n");
  EXPECT_TRUE(moving.load());
  r = rapportctl({"--socket", path, "motion", "stop", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(ojson::parse(r.out)["moving"], false) << r.out;
  EXPECT_FALSE(moving.load());
}
