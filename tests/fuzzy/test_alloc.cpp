// evaluate() must not touch the heap once the engine is loaded and the
// workspace made. The global operator new is replaced in this executable to
// count allocations on the calling thread (a local stand-in until the
// realtime allocation hook library is available).
#include <gtest/gtest.h>

#include <cstdlib>
#include <new>

#include "rapport/fuzzy/fcl.hpp"
#include "test_support.hpp"

namespace {
thread_local std::size_t g_allocations = 0;
}

void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++g_allocations;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace rf = rapport::fuzzy;

TEST(Alloc, CounterWorks) {
  const std::size_t before = g_allocations;
  auto* v = new std::vector<int>(100);
  delete v;
  EXPECT_GE(g_allocations - before, 2u);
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
      const std::size_t before = g_allocations;
      for (const auto& in : inputs) (void)e->evaluate(in, out, ws);
      (void)e->evaluate(bad, out, ws);
      (void)e->evaluate(nan_in, out, ws);
      EXPECT_EQ(g_allocations - before, 0u);
      EXPECT_EQ(ws.rejected, 1u);
    }
  }
}
