// Running rapport-eval from a test: its exit code and standard output.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

namespace rapport::test {

struct EvalRun {
  int rc = -1;
  std::string out;
};

inline EvalRun run(const std::string& cmd) {
  EvalRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

inline bool have_genki() {
  return std::filesystem::exists(RAPPORT_SOURCE_DIR "/../shared/data/faces/genki4k/labels.csv");
}

inline const std::string kScenarios = RAPPORT_SOURCE_DIR "/tests/scenarios/";

}  // namespace rapport::test
