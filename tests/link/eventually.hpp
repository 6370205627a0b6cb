// Polls a condition another thread makes true: the link tests' wait.
#pragma once

#include <chrono>
#include <thread>

namespace rapport::test {

// True as soon as pred() is, false if it still is not after `limit`.
template <typename Pred>
bool eventually(Pred pred, std::chrono::steady_clock::duration limit = std::chrono::seconds(3)) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace rapport::test
