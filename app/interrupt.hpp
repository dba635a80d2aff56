// Clean stops on SIGINT and SIGTERM: the run loop asks interrupt_signal() after every step.
//
// While an InterruptHandlers object is alive, SIGINT and SIGTERM only set a flag (the handler
// touches a lock-free atomic and nothing else but sigaction). The first of them also puts back the
// default action of both, so that a second signal during the shutdown (writing the checkpoint)
// kills the process as usual. The handlers are process-wide and counted: the first object
// installs them, the last one restores the handlers found before and clears the flag, so runs may
// nest or go on in several threads at once (sph sweep); one signal stops all of them.
#pragma once

#include <string>

namespace sph::app {

// The value of interrupt_signal() after request_interrupt().
inline constexpr int kInterruptRequest = -1;

// Asks the run in progress, or the next one, to stop after the current step as a signal would
// (for tests and for callers that run sph in-process). Safe from any thread.
void request_interrupt();

// 0 while no stop was asked for; else the signal that asked (SIGINT, SIGTERM) or
// kInterruptRequest.
int interrupt_signal();

// "SIGINT", "SIGTERM", "an interrupt request" (kInterruptRequest), "signal N".
std::string interrupt_source(int signal);

class InterruptHandlers {
 public:
  InterruptHandlers();
  ~InterruptHandlers();
  InterruptHandlers(const InterruptHandlers&) = delete;
  InterruptHandlers& operator=(const InterruptHandlers&) = delete;
};

}  // namespace sph::app
