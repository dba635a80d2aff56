#include "interrupt.hpp"

#include <signal.h>

#include <atomic>
#include <csignal>
#include <mutex>

namespace sph::app {
namespace {

std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

std::mutex g_mutex;  // guards the count and the saved handlers (never taken in the handler)
int g_installed = 0;
struct sigaction g_previous_int, g_previous_term;

void set_default(int sig) {
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(sig, &dfl, nullptr);
}

extern "C" void on_signal(int sig) {
  g_signal.store(sig);
  // A second signal takes the default action (sigaction is async-signal-safe).
  set_default(SIGINT);
  set_default(SIGTERM);
}

}  // namespace

void request_interrupt() { g_signal.store(kInterruptRequest); }

int interrupt_signal() { return g_signal.load(); }

std::string interrupt_source(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  if (signal == kInterruptRequest) return "an interrupt request";
  return "signal " + std::to_string(signal);
}

InterruptHandlers::InterruptHandlers() {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_installed++ > 0) return;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  sa.sa_flags = SA_RESTART;  // file writes and waits in the step carry on
  sigaction(SIGINT, &sa, &g_previous_int);
  sigaction(SIGTERM, &sa, &g_previous_term);
}

InterruptHandlers::~InterruptHandlers() {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (--g_installed > 0) return;
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
  g_signal.store(0);
}

}  // namespace sph::app
