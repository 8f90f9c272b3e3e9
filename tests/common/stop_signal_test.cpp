// The stop signal's pipe stays off descriptors 0-2.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include "ultron/stop_signal.h"

namespace ultron {
namespace {

// QA: in a process started with stdin closed, pipe2() handed the signal its
// read end as fd 0, and `ultron decode -i -` read its own signal pipe for
// good. (The test closes stdin for a moment and puts it back.)
TEST(StopSignal, NeverTakesTheStandardStreams) {
  const int saved = ::fcntl(0, F_DUPFD_CLOEXEC, 10);
  ASSERT_GE(saved, 0);
  ASSERT_EQ(::close(0), 0);
  int fd = -1;
  {
    StopSignal stop;
    fd = stop.fd();
    stop.request();
    EXPECT_TRUE(stop.requested());
  }
  EXPECT_EQ(::fcntl(0, F_GETFD), -1);  // still free: the signal did not leave anything there
  ASSERT_EQ(::dup2(saved, 0), 0);
  ::close(saved);
  EXPECT_GT(fd, 2);
}

}  // namespace
}  // namespace ultron
