// Evaluations per second of every rule base, rapport_fuzzy (sampled =
// fuzzylite-identical, exact = analytic) beside fuzzylite 6.0 on the same file
// and inputs, and the time of one frame's 1000 evaluations (4 trackers x 50
// particles x FSRI, FSFI, FSC, FSPPDI, FSTI). Prints the speed-up table last
// (medians when run with --benchmark_repetitions).
//
// lut~/X is NOT the engine: it is rapport::fuzzy::LookupTable, an
// approximation (multilinear interpolation on a grid) of the sampled engine
// for systems of <= 3 inputs; its max/mean error against the engine on the
// benchmark's random inputs is printed beside its speed.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <memory>
#include <set>

#include "fuzzylite_peer.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"
#include "rapport/perception/fuzzy/lookup_table.hpp"
#include "test_support.hpp"

namespace rf = rapport::fuzzy;
namespace rt = rapport::fuzzy::testing;

namespace {

struct System {
  std::string name;
  std::unique_ptr<rf::Engine> sampled, exact;
  std::unique_ptr<fl::Engine> fuzzylite;
  std::unique_ptr<rf::LookupTable> lut;  // <= 3 inputs only
  int lut_points = 0;
  double lut_max_error = 0.0, lut_mean_error = 0.0;
  std::vector<std::vector<double>> inputs;
};

// Grid points per axis: 65 for 1-2 inputs, 33 for 3 (~290 KiB per output).
int lut_points(std::size_t inputs) { return inputs <= 2 ? 65 : 33; }

// The table's error against the sampled engine on the benchmark's inputs.
void measure_lut_error(System& s) {
  rf::Workspace ws = s.sampled->make_workspace();
  std::vector<double> a(s.sampled->outputs().size()), b(a.size());
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& in : s.inputs) {
    (void)s.sampled->evaluate(in, a, ws);
    (void)s.lut->evaluate(in, b);
    for (std::size_t o = 0; o < a.size(); ++o)
      if (!std::isnan(a[o]) && !std::isnan(b[o]))
        s.lut_max_error = std::max(s.lut_max_error, std::abs(a[o] - b[o])), sum += std::abs(a[o] - b[o]), ++n;
  }
  s.lut_mean_error = n ? sum / static_cast<double>(n) : 0.0;
}

std::vector<std::unique_ptr<System>> g_systems;
// Benchmark name -> CPU ns per iteration: the machine is shared, and CPU
// time is what one core spends.
std::map<std::string, double> g_ns;
std::set<std::string> g_median;

void bench_ours(benchmark::State& state, const System* s, const rf::Engine* e) {
  rf::Workspace ws = e->make_workspace();
  std::vector<double> out(e->outputs().size());
  std::size_t i = 0;
  for (auto _ : state) {
    (void)e->evaluate(s->inputs[i], out, ws);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    if (++i == s->inputs.size()) i = 0;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void bench_lut(benchmark::State& state, const System* s) {
  std::vector<double> out(s->lut->output_count());
  std::size_t i = 0;
  for (auto _ : state) {
    (void)s->lut->evaluate(s->inputs[i], out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    if (++i == s->inputs.size()) i = 0;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void bench_fuzzylite(benchmark::State& state, const System* s) {
  std::vector<double> out;
  std::size_t i = 0;
  for (auto _ : state) {
    rt::evaluate_fuzzylite(*s->fuzzylite, s->inputs[i], out);
    benchmark::DoNotOptimize(out.data());
    if (++i == s->inputs.size()) i = 0;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// One frame: 4 trackers x 50 particles x the five particle systems (or all
// systems round-robin when the thesis files are absent) = 1000 evaluations.
void bench_frame(benchmark::State& state, bool exact) {
  std::vector<const System*> mix;
  for (const char* n : {"FSRI", "FSFI", "FSC", "FSPPDI", "FSTI"})
    for (const auto& s : g_systems)
      if (s->name == n) mix.push_back(s.get());
  if (mix.size() != 5) {
    mix.clear();
    for (const auto& s : g_systems) mix.push_back(s.get());
  }
  std::vector<rf::Workspace> ws;
  for (const System* s : mix) ws.push_back((exact ? s->exact : s->sampled)->make_workspace());
  std::vector<double> out(16);
  std::size_t k = 0;
  for (auto _ : state) {
    for (int e = 0; e < 1000; ++e) {
      const std::size_t m = static_cast<std::size_t>(e) % mix.size();
      const System* s = mix[m];
      const rf::Engine& eng = exact ? *s->exact : *s->sampled;
      (void)eng.evaluate(s->inputs[(k + static_cast<std::size_t>(e)) % s->inputs.size()],
                         std::span<double>(out.data(), eng.outputs().size()), ws[m]);
      benchmark::DoNotOptimize(out.data());
    }
    k += 7;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * 1000);
}

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    // The median aggregate when there are repetitions (it replaces the
    // last repetition's time), else the single run.
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Iteration && !g_median.count(r.run_name.str()))
        g_ns[r.run_name.str()] = r.GetAdjustedCPUTime();
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median")
        g_ns[r.run_name.str()] = r.GetAdjustedCPUTime(), g_median.insert(r.run_name.str());
    }
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  for (const auto& file : rt::fcl_files()) {
    auto s = std::make_unique<System>();
    s->name = file.stem().string();
    const std::string text = rt::read_text(file);
    auto a = rf::parse_fcl(text, file.string(), {rf::Integration::sampled, 100});
    auto b = rf::parse_fcl(text, file.string(), {rf::Integration::exact, 100});
    if (!a || !b) {
      std::fprintf(stderr, "skipping %s: %s\n", file.c_str(), a ? b.message().c_str() : a.message().c_str());
      continue;
    }
    s->sampled = std::make_unique<rf::Engine>(std::move(a).value());
    s->exact = std::make_unique<rf::Engine>(std::move(b).value());
    std::string error;
    s->fuzzylite = rt::load_fuzzylite(rt::adapt_for_fuzzylite(text, nullptr), *s->sampled, &error);
    if (!s->fuzzylite) {
      std::fprintf(stderr, "skipping %s: fuzzylite: %s\n", file.c_str(), error.c_str());
      continue;
    }
    s->inputs = rt::input_vectors(*s->sampled, 1024);
    if (s->sampled->inputs().size() <= rf::LookupTable::kMaxInputs) {
      s->lut_points = lut_points(s->sampled->inputs().size());
      auto lut = rf::LookupTable::build(*s->sampled, s->lut_points);
      if (lut) {
        s->lut = std::make_unique<rf::LookupTable>(std::move(lut).value());
        measure_lut_error(*s);
      }
    }
    g_systems.push_back(std::move(s));
  }
  for (const auto& s : g_systems) {
    const System* p = s.get();
    benchmark::RegisterBenchmark(("sampled/" + s->name).c_str(), bench_ours, p, p->sampled.get());
    benchmark::RegisterBenchmark(("exact/" + s->name).c_str(), bench_ours, p, p->exact.get());
    benchmark::RegisterBenchmark(("fuzzylite/" + s->name).c_str(), bench_fuzzylite, p);
    if (s->lut) benchmark::RegisterBenchmark(("lut~/" + s->name).c_str(), bench_lut, p);
  }
  benchmark::RegisterBenchmark("frame_1000/sampled", bench_frame, false)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("frame_1000/exact", bench_frame, true)->Unit(benchmark::kMicrosecond);
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\n%-20s %14s %14s %14s %9s %9s\n", "system", "sampled ev/s", "exact ev/s", "fuzzylite ev/s", "x sampled",
              "x exact");
  for (const auto& s : g_systems) {
    const double ns_s = g_ns["sampled/" + s->name], ns_e = g_ns["exact/" + s->name],
                 ns_f = g_ns["fuzzylite/" + s->name];
    if (ns_s <= 0 || ns_e <= 0 || ns_f <= 0) continue;
    std::printf("%-20s %14.0f %14.0f %14.0f %8.1fx %8.1fx\n", s->name.c_str(), 1e9 / ns_s, 1e9 / ns_e, 1e9 / ns_f,
                ns_f / ns_s, ns_f / ns_e);
  }
  std::printf("\nlut~ = LookupTable, an APPROXIMATION of the sampled engine (multilinear on a grid);\n"
              "error = |lut - sampled engine| over the benchmark inputs, all outputs\n");
  std::printf("%-20s %7s %14s %9s %9s %11s %11s\n", "system", "points", "lut~ ev/s", "x fl", "x sampled", "max error",
              "mean error");
  for (const auto& s : g_systems) {
    if (!s->lut) continue;
    const double ns_l = g_ns["lut~/" + s->name], ns_s = g_ns["sampled/" + s->name], ns_f = g_ns["fuzzylite/" + s->name];
    if (ns_l <= 0 || ns_s <= 0 || ns_f <= 0) continue;
    std::printf("%-20s %7d %14.0f %8.1fx %8.1fx %11.3g %11.3g\n", s->name.c_str(), s->lut_points, 1e9 / ns_l,
                ns_f / ns_l, ns_s / ns_l, s->lut_max_error, s->lut_mean_error);
  }
  for (const char* f : {"frame_1000/sampled", "frame_1000/exact"})
    if (g_ns.count(f)) std::printf("%s: %.3f ms per frame of 1000 evaluations\n", f, g_ns[f] / 1000.0);
  benchmark::Shutdown();
  return 0;
}
