// Waiting for another thread in a test: on a condition, never on a fixed sleep.
//
// A test that sleeps N ms and then asserts that a thread has made progress tests the machine's speed. These
// helpers poll a condition instead, with a bound only there so that a broken build fails rather than hangs.
// The bound (kPatience) is far beyond anything a correct run needs on a slow, fully loaded machine running
// sanitizer code; a correct run returns as soon as the condition holds, so it costs nothing.
#pragma once

#include <chrono>
#include <thread>

namespace naowalk::test {

/// How long a test waits for a condition that a correct program reaches in milliseconds.
inline constexpr double kPatience = 30.0;  // s

/// Poll `done()` every millisecond until it returns true (→ true) or `seconds` have passed (→ false).
template <class Condition>
bool waitUntil(Condition done, double seconds = kPatience) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

}  // namespace naowalk::test
