// rapport-fuzzy: evaluate an FCL rule base from the command line.
//   rapport-fuzzy FILE.fcl --fld IN.fld      table in, table out (FLD layout)
//   rapport-fuzzy FILE.fcl NAME=VALUE ...    one point
// Output is fuzzylite's FLD layout on stdout: a header of variable names,
// then inputs and outputs per row. --explain adds rule strengths as '#' lines.
#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "rapport/perception/fuzzy/explain.hpp"
#include "rapport/perception/fuzzy/fcl.hpp"

namespace rf = rapport::fuzzy;

namespace {

bool parse_double(std::string_view s, double& out) {
  if (s == "nan" || s == "NaN" || s == "NAN") return out = rf::kNaN, true;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

std::vector<std::string> split(const std::string& line) {
  std::istringstream ss(line);
  std::vector<std::string> w;
  for (std::string t; ss >> t;) w.push_back(t);
  return w;
}

struct Printer {
  const rf::Engine& engine;
  int decimals;
  void header() const {
    const char* sep = "";
    for (const auto& v : engine.inputs()) std::printf("%s%s", sep, v.name.c_str()), sep = " ";
    for (const auto& v : engine.outputs()) std::printf("%s%s", sep, v.name.c_str()), sep = " ";
    std::printf("\n");
  }
  void row(const std::vector<double>& in, const std::vector<double>& out) const {
    const char* sep = "";
    for (double x : in) std::printf("%s%.*f", sep, decimals, x), sep = " ";
    for (double y : out) std::printf("%s%.*f", sep, decimals, y), sep = " ";
    std::printf("\n");
  }
};

void print_explanation(const rf::Engine& engine, const std::vector<double>& in) {
  auto ex = rf::explain(engine, in);
  if (!ex) return;
  for (const auto& r : ex->rules)
    std::printf("# rule %s%s: %.6f %s\n", r.label.c_str(), r.fired ? "" : " (not fired)", r.strength, r.text.c_str());
  for (const auto& o : ex->outputs) {
    std::printf("# %s = %.6f%s;", o.name.c_str(), o.value, o.used_default ? " (DEFAULT)" : "");
    for (const auto& [t, d] : o.activations) std::printf(" %s:%.6f", t.c_str(), d);
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Evaluate an FCL (IEC 61131-7) fuzzy rule base with rapport's engine"};
  std::string fcl, fld;
  std::vector<std::string> assignments;
  bool explain = false, exact = false;
  int resolution = 100, decimals = 6;
  app.add_option("file", fcl, "FCL file")->required();
  app.add_option("assignments", assignments, "NAME=VALUE for every input (one point)");
  app.add_option("--fld", fld, "FLD table of inputs: a header of input names, then rows ('-' = stdin)");
  app.add_flag("--explain", explain, "print each rule's strength and each output's activations ('#' lines)");
  app.add_flag("--exact", exact, "exact (analytic) integration instead of fuzzylite-compatible sampling");
  app.add_option("--resolution", resolution, "samples per output for sampled integration")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--decimals", decimals, "decimals in the output table")->check(CLI::Range(0, 17));
  CLI11_PARSE(app, argc, argv);

  auto loaded = rf::load_fcl(fcl, {exact ? rf::Integration::exact : rf::Integration::sampled, resolution});
  if (!loaded) {
    std::fprintf(stderr, "rapport-fuzzy: %s\n", loaded.message().c_str());
    return 2;
  }
  const rf::Engine& engine = loaded.value();
  // Valid FCL, but not a rule base rapportd would load.
  if (const std::string why = rf::non_numeric_default(engine); !why.empty())
    std::fprintf(stderr, "rapport-fuzzy: warning: %s: %s; rapportd refuses such a rule base\n", fcl.c_str(),
                 why.c_str());
  rf::Workspace ws = engine.make_workspace();
  const Printer print{engine, decimals};
  const std::size_t n_in = engine.inputs().size();
  std::vector<double> in(n_in), out(engine.outputs().size());

  if (fld.empty() == assignments.empty()) {
    std::fprintf(stderr, "rapport-fuzzy: give either --fld FILE or NAME=VALUE for every input\n");
    return 2;
  }
  if (!assignments.empty()) {
    std::vector<bool> seen(n_in, false);
    for (const std::string& a : assignments) {
      const std::size_t eq = a.find('=');
      const int i = eq == std::string::npos ? -1 : engine.input_index(a.substr(0, eq));
      if (i < 0 || !parse_double(std::string_view(a).substr(eq + 1), in[static_cast<std::size_t>(i)])) {
        std::fprintf(stderr, "rapport-fuzzy: bad assignment '%s' (expected INPUT=NUMBER)\n", a.c_str());
        return 2;
      }
      seen[static_cast<std::size_t>(i)] = true;
    }
    for (std::size_t i = 0; i < n_in; ++i)
      if (!seen[i]) {
        std::fprintf(stderr, "rapport-fuzzy: no value for input '%s'\n", engine.inputs()[i].name.c_str());
        return 2;
      }
    const rf::EvalStatus st = engine.evaluate(in, out, ws);
    if (st == rf::EvalStatus::rejected_nan) {
      std::fprintf(stderr, "rapport-fuzzy: NaN input rejected\n");
      return 1;
    }
    if (st == rf::EvalStatus::clamped) std::fprintf(stderr, "rapport-fuzzy: warning: input clamped into its RANGE\n");
    print.header();
    print.row(in, out);
    if (explain) print_explanation(engine, in);
    return 0;
  }

  std::ifstream file;
  std::istream* is = &std::cin;
  if (fld != "-") {
    file.open(fld);
    if (!file) {
      std::fprintf(stderr, "rapport-fuzzy: %s: cannot open\n", fld.c_str());
      return 2;
    }
    is = &file;
  }
  std::vector<std::size_t> column_to_input;
  std::string line;
  int line_no = 0, status = 0;
  while (std::getline(*is, line)) {
    ++line_no;
    const auto words = split(line);
    if (words.empty() || words[0][0] == '#') continue;
    if (column_to_input.empty()) {
      std::vector<bool> seen(n_in, false);
      for (const std::string& w : words) {
        const int i = engine.input_index(w);
        if (i < 0 || seen[static_cast<std::size_t>(i)]) {
          std::fprintf(stderr, "rapport-fuzzy: %s:%d: '%s' is not an input variable (or repeated)\n", fld.c_str(),
                       line_no, w.c_str());
          return 2;
        }
        seen[static_cast<std::size_t>(i)] = true;
        column_to_input.push_back(static_cast<std::size_t>(i));
      }
      if (column_to_input.size() != n_in) {
        std::fprintf(stderr, "rapport-fuzzy: %s:%d: header must name all %zu inputs\n", fld.c_str(), line_no, n_in);
        return 2;
      }
      print.header();
      continue;
    }
    if (words.size() != n_in) {
      std::fprintf(stderr, "rapport-fuzzy: %s:%d: expected %zu values, found %zu\n", fld.c_str(), line_no, n_in,
                   words.size());
      return 2;
    }
    for (std::size_t c = 0; c < n_in; ++c)
      if (!parse_double(words[c], in[column_to_input[c]])) {
        std::fprintf(stderr, "rapport-fuzzy: %s:%d: bad number '%s'\n", fld.c_str(), line_no, words[c].c_str());
        return 2;
      }
    const rf::EvalStatus st = engine.evaluate(in, out, ws);
    if (st == rf::EvalStatus::rejected_nan) {
      std::fprintf(stderr, "rapport-fuzzy: %s:%d: NaN input rejected\n", fld.c_str(), line_no);
      status = 1;
      continue;
    }
    if (st == rf::EvalStatus::clamped)
      std::fprintf(stderr, "rapport-fuzzy: %s:%d: warning: input clamped into its RANGE\n", fld.c_str(), line_no);
    print.row(in, out);
    if (explain) print_explanation(engine, in);
  }
  if (column_to_input.empty()) {
    std::fprintf(stderr, "rapport-fuzzy: %s: no header line\n", fld.c_str());
    return 2;
  }
  return status;
}
