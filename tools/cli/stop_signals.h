// SIGINT (Ctrl-C) and SIGTERM (what a scheduler or a supervisor sends) stop
// `balins run` cleanly: the handler only records the signal; the read loop
// polls stopRequested(), stops feeding, and the run ends as usual (finish()
// flushes the window, every result file is written, marked interrupted).
// The handler is one-shot (SA_RESETHAND): a second signal of the same kind
// ends the process at once, as the user asked twice.
#pragma once

namespace balins::cli {

// Installs the handlers for SIGINT and SIGTERM (restarting interrupted
// system calls, so reads in progress go on).
void installStopHandlers();
bool stopRequested();
// The signal received (0 if none).
int stopSignal();
// The exit status of a process ended by that signal: 128 + its number
// (130 for SIGINT, 143 for SIGTERM), the shell's convention.
int stopExitStatus();

}  // namespace balins::cli
