// Runs two independent pieces of work at once, one on a new thread. The
// encoder has two cores to itself; the callers keep their results apart and
// combine them in a fixed order afterwards, so the bytes do not depend on
// which thread finished first.
#pragma once

#include <thread>
#include <utility>

namespace ultron::tracking {

template <class A, class B>
void on_two_cores(A&& a, B&& b) {
  std::thread other(std::forward<B>(b));
  a();
  other.join();
}

}  // namespace ultron::tracking
