#pragma once
// SIGINT/SIGTERM as a flag for long-running recorders. No SA_RESTART, so a blocking wait (LCM's
// Handle) returns early on the signal and the loop can close files cleanly.
#include <signal.h>

#include <csignal>

namespace pevsched {

inline volatile std::sig_atomic_t g_stop_requested = 0;

inline void InstallStopSignals() {
  struct sigaction sa {};
  sa.sa_handler = [](int) { g_stop_requested = 1; };
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

inline bool StopRequested() { return g_stop_requested != 0; }

}  // namespace pevsched
