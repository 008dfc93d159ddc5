// src/io/stop_signal.hpp: SIGINT and SIGTERM become a flag the recorders poll, instead of ending
// the process, and a blocking call is interrupted (no SA_RESTART) so the loop can see it. Each
// test is its own process under ctest, so the handlers installed here touch no other test.
#include "io/stop_signal.hpp"

#include <unistd.h>

#include <cerrno>
#include <csignal>

#include <gtest/gtest.h>

namespace pevsched {
namespace {

TEST(StopSignal, SigtermAndSigintSetTheFlagInsteadOfEndingTheProcess) {
  for (const int sig : {SIGTERM, SIGINT}) {
    g_stop_requested = 0;
    InstallStopSignals();
    EXPECT_FALSE(StopRequested());
    ASSERT_EQ(std::raise(sig), 0);  // without the handler this would end the test process
    EXPECT_TRUE(StopRequested()) << sig;
  }
}

// A read() blocked on a pipe that never gets data returns EINTR when the signal comes, as LCM's
// Handle() must for a recorder to stop.
TEST(StopSignal, ABlockedReadIsInterruptedNotRestarted) {
  g_stop_requested = 0;
  InstallStopSignals();
  struct sigaction to_term {};
  ASSERT_EQ(sigaction(SIGTERM, nullptr, &to_term), 0);
  ASSERT_EQ(to_term.sa_flags & SA_RESTART, 0) << "a restarted read would block the recorder (and this test) for ever";
  sigaction(SIGALRM, &to_term, nullptr);  // SIGALRM would end the process: SIGTERM's handler instead
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  ::alarm(1);
  char c;
  const ssize_t n = ::read(fds[0], &c, 1);
  EXPECT_EQ(n, -1);
  EXPECT_EQ(errno, EINTR);
  EXPECT_TRUE(StopRequested());
  ::close(fds[0]);
  ::close(fds[1]);
}

}  // namespace
}  // namespace pevsched
