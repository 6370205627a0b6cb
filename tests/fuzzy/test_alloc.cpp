// evaluate() (engine and lookup table) must not touch the heap once the
// engine is loaded and the workspace made. Counted by the project's
// allocation hook (rapport_alloc_hook replaces the global operator new).
#include <gtest/gtest.h>

#include <cmath>

#include "rapport/perception/fuzzy/fcl.hpp"
#include "rapport/perception/fuzzy/lookup_table.hpp"
#include "rapport/realtime/alloc_counter.hpp"
#include "test_support.hpp"

using rapport::realtime::thread_allocations;

namespace rf = rapport::fuzzy;

TEST(Alloc, CounterWorks) {
  const std::uint64_t before = thread_allocations();
  auto* v = new std::vector<int>(100);
  asm volatile("" : : "g"(v) : "memory");  // keep GCC from eliding the new/delete pair
  delete v;
  EXPECT_GE(thread_allocations() - before, 2u);
}

TEST(Alloc, EvaluateAllocatesNothing) {
  for (const auto& file : rapport::fuzzy::testing::fcl_files()) {
    for (auto mode : {rf::Integration::sampled, rf::Integration::exact}) {
      SCOPED_TRACE(file.string());
      auto e = rf::load_fcl(file.string(), {mode, 100});
      ASSERT_TRUE(e) << e.message();
      const auto inputs = rapport::fuzzy::testing::input_vectors(e.value(), 2000);
      rf::Workspace ws = e->make_workspace();
      std::vector<double> out(e->outputs().size());
      std::vector<double> bad(e->inputs().size(), 1e9);  // clamped path
      std::vector<double> nan_in(e->inputs().size(), std::nan(""));
      const std::uint64_t before = thread_allocations();
      for (const auto& in : inputs) (void)e->evaluate(in, out, ws);
      (void)e->evaluate(bad, out, ws);
      (void)e->evaluate(nan_in, out, ws);
      EXPECT_EQ(thread_allocations() - before, 0u);
      EXPECT_EQ(ws.rejected, 1u);
      if (mode != rf::Integration::sampled || e->inputs().size() > rf::LookupTable::kMaxInputs) continue;
      auto lut = rf::LookupTable::build(e.value(), 9);
      ASSERT_TRUE(lut) << lut.message();
      const std::uint64_t lut_before = thread_allocations();
      for (const auto& in : inputs) (void)lut->evaluate(in, out);
      (void)lut->evaluate(bad, out);
      (void)lut->evaluate(nan_in, out);
      EXPECT_EQ(thread_allocations() - lut_before, 0u);
    }
  }
}
