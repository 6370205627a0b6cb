// Time to render one stereo pair plus ground truth, by resolution and crowd size.
#include <string>

#include <benchmark/benchmark.h>

#include "rapport/drivers/camera/synthetic/synthetic_source.hpp"

namespace {

using namespace rapport;
using namespace rapport::drivers::synthetic;

// The default room and distractors with `people` walkers spread across it,
// partly occluding each other, arms moving.
Scenario make_scenario(int width, int people) {
  std::string toml = std::string(default_scenario_toml());
  toml = toml.substr(0, toml.find("[[person]]"));
  const char* arms[] = {"waving", "raised", "extended", "down"};
  for (int i = 0; i < people; ++i) {
    const double x = -1.2 + 0.8 * i, z = 1.8 + 0.7 * i;
    toml += "[[person]]\nid = " + std::to_string(i + 1) + "\nskin_tone = " + std::to_string(i % 6) +
            "\npath = [[0.0, " + std::to_string(x) + ", " + std::to_string(z) + "], [20.0, " + std::to_string(-x) +
            ", " + std::to_string(z + 0.5) + "], [40.0, " + std::to_string(x) + ", " + std::to_string(z) +
            "]]\nyaw = [[0.0, -30.0], [20.0, 30.0], [40.0, -30.0]]\nmotion = [[0.0, \"nod\"]]\n" +
            "right_arm = [[0.0, \"" + arms[i % 4] + "\"]]\n";
  }
  auto sc = parse_scenario(toml, "bench", ".");
  if (!sc) {
    fprintf(stderr, "%s\n", sc.message().c_str());
    std::abort();
  }
  Scenario s = sc.value();
  s.camera.width = width;
  s.camera.height = width * 3 / 4;
  return s;
}

void BM_RenderStereoPair(benchmark::State& state) {
  const Scenario sc = make_scenario(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  SyntheticSource src(sc, {Pacing::AsFastAsPossible, {}, 0});
  if (!src.open()) {
    state.SkipWithError("open failed");
    return;
  }
  hal::StereoFrame f;
  std::uint64_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(src.render(i, f));
    i += 7;  // walk through the scenario
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderStereoPair)
    ->ArgNames({"width", "people"})
    ->Args({320, 1})
    ->Args({320, 4})
    ->Args({640, 1})
    ->Args({640, 4})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
