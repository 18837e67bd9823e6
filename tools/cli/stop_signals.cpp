#include "tools/cli/stop_signals.h"

#include <csignal>

namespace balins::cli {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void recordStopSignal(int signal_number) { g_stop_signal = signal_number; }

}  // namespace

void installStopHandlers() {
  struct sigaction action {};
  action.sa_handler = recordStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART | SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

bool stopRequested() { return g_stop_signal != 0; }
int stopSignal() { return g_stop_signal; }
int stopExitStatus() { return g_stop_signal != 0 ? 128 + g_stop_signal : 0; }

}  // namespace balins::cli
