// An approximation of an Engine for hot loops that can trade accuracy for
// speed: the engine's outputs tabulated on a regular grid over each input's
// range (at most 3 inputs) and evaluated by multilinear interpolation.
//
// Exact at the grid nodes; between them the error depends on the rule base
// (the max/mean errors of every config/fuzzy file are printed by the
// LookupTable tests and by bench_fuzzy). Outputs that are NaN at a node
// (DEFAULT := NAN, no rule fired) make the cells around it NaN.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "rapport/hal/status.hpp"
#include "rapport/perception/fuzzy/engine.hpp"

namespace rapport::fuzzy {

class LookupTable {
 public:
  static constexpr std::size_t kMaxInputs = 3;

  // `points_per_axis` (>= 2) grid points per input, over the input's RANGE
  // (or, if unbounded, the span of its terms' corner points). Evaluates the
  // engine at every node (allocates; start-up only).
  static Result<LookupTable> build(const Engine& engine, int points_per_axis = 33);
  static Result<LookupTable> build(const Engine& engine, std::span<const int> points_per_axis);

  // As Engine::evaluate: no allocation, lock or I/O; inputs outside the grid
  // are clamped (status clamped), a NaN input gives NaN outputs
  // (rejected_nan), wrong span sizes bad_arguments. Const: shareable by threads.
  EvalStatus evaluate(std::span<const double> inputs, std::span<double> outputs) const noexcept;

  std::size_t input_count() const noexcept { return axes_.size(); }
  std::size_t output_count() const noexcept { return output_count_; }
  std::size_t node_count() const noexcept { return values_.size() / output_count_; }
  std::size_t memory_bytes() const noexcept { return values_.size() * sizeof(double); }

 private:
  struct Axis {
    double minimum, maximum, step, inverse_step;
    std::uint32_t points;
    std::size_t stride;  // in nodes
  };
  LookupTable() = default;
  std::vector<Axis> axes_;
  std::size_t output_count_ = 0;
  std::vector<double> values_;  // node-major, output_count_ per node
};

}  // namespace rapport::fuzzy
