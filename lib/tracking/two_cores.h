// Runs two independent pieces of work at once, one on a new thread. The
// encoder has two cores to itself; the callers keep their results apart and
// combine them in a fixed order afterwards, so the bytes do not depend on
// which thread finished first.
#pragma once

#include <cstddef>
#include <exception>
#include <thread>
#include <utility>

namespace ultron::tracking {

// An exception from either piece (a failed allocation) reaches the caller
// once both are done: a std::thread left joinable, or a throw out of one,
// would end the process.
template <class A, class B>
void on_two_cores(A&& a, B&& b) {
  std::exception_ptr other_failed;
  std::thread other([&] {
    try {
      b();
    } catch (...) {
      other_failed = std::current_exception();
    }
  });
  try {
    a();
  } catch (...) {
    other.join();
    throw;
  }
  other.join();
  if (other_failed) std::rethrow_exception(other_failed);
}

// body(first, last) over [0, n) in two halves at once; for loops whose
// iterations read shared data and each write only their own entries.
template <class Body>
void split_on_two_cores(size_t n, Body&& body) {
  on_two_cores([&] { body(size_t(0), n / 2); }, [&] { body(n / 2, n); });
}

}  // namespace ultron::tracking
