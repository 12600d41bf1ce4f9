#pragma once
// SIGINT/SIGTERM for the command-line tool, and the plotting child it runs.
//
// On a signal the handler stops the child (SIGTERM to its process group, SIGKILL after 3 s),
// prints one line and exits with 128 + signal (130 for SIGINT, 143 for SIGTERM). It does only
// async-signal-safe work; what it leaves is consistent because every file is written under a
// temporary name and renamed into place, and run.json says "complete" only at the end.

#include <string>
#include <vector>

namespace riskplan {

// Installs the handlers (the CLI's main calls this once).
void installInterruptHandlers();

// The line printed on interruption, e.g. naming the run directory left incomplete; the
// signal name is put in front of it.
void setInterruptMessage(const std::string& line);

// The temporary file being written (AtomicFile), which the handler unlinks so that an
// interrupted run leaves no stray .tmp; empty when none is.
void setPendingFile(const std::string& path);

// Runs argv (argv[0] a path) as a child in its own process group, so a terminal's Ctrl-C
// reaches riskplan alone (which then stops the child) rather than raising a Python traceback
// in the child. Returns the child's exit status, 128 + signal if it was killed, or -1 with
// *error set when it could not be started.
int runChildProcess(const std::vector<std::string>& argv, std::string* error);

}  // namespace riskplan
