#include "riskplan/sim/interrupt.h"

#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

extern char** environ;

namespace riskplan {

namespace {

// Shared with the handler, hence plain fixed storage.
volatile sig_atomic_t g_child_pid = 0;
char g_message[2048] = "";
std::size_t g_message_length = 0;
char g_pending_file[4096] = "";

void blockSignals(sigset_t* previous) {
  sigset_t block;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &block, previous);
}

void writeAll(const char* text, std::size_t length) {
  while (length > 0) {
    const ssize_t n = ::write(STDERR_FILENO, text, length);
    if (n <= 0) return;
    text += n;
    length -= static_cast<std::size_t>(n);
  }
}

void stopChild() {
  const pid_t child = g_child_pid;
  if (child <= 0) return;
  ::kill(-child, SIGTERM);
  const struct timespec tick = {0, 50 * 1000 * 1000};
  for (int i = 0; i < 60; ++i) {  // 3 s for the child to go
    if (::waitpid(child, nullptr, WNOHANG) == child) return;
    ::nanosleep(&tick, nullptr);
  }
  ::kill(-child, SIGKILL);
  ::waitpid(child, nullptr, 0);
}

void onSignal(int signal_number) {
  stopChild();
  if (g_pending_file[0] != '\0') ::unlink(g_pending_file);
  const char* name =
      signal_number == SIGINT ? "riskplan: interrupted (SIGINT)" : "riskplan: terminated (SIGTERM)";
  writeAll("\n", 1);
  writeAll(name, std::strlen(name));
  if (g_message_length > 0) {
    writeAll("; ", 2);
    writeAll(g_message, g_message_length);
  }
  writeAll("\n", 1);
  ::_exit(128 + signal_number);
}

}  // namespace

void installInterruptHandlers() {
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  // A second signal while the handler waits for the child must not start it again.
  sigaddset(&action.sa_mask, SIGINT);
  sigaddset(&action.sa_mask, SIGTERM);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

void setInterruptMessage(const std::string& line) {
  sigset_t block, previous;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &block, &previous);
  const std::size_t n = std::min(line.size(), sizeof(g_message) - 1);
  std::memcpy(g_message, line.data(), n);
  g_message[n] = '\0';
  g_message_length = n;
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
}

void setPendingFile(const std::string& path) {
  sigset_t previous;
  blockSignals(&previous);
  const std::size_t n = path.size() < sizeof(g_pending_file) ? path.size() : 0;
  std::memcpy(g_pending_file, path.data(), n);
  g_pending_file[n] = '\0';
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
}

int runChildProcess(const std::vector<std::string>& argv, std::string* error) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes,
                           POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  posix_spawnattr_setpgroup(&attributes, 0);
  sigset_t defaults, empty;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  sigemptyset(&empty);
  posix_spawnattr_setsigmask(&attributes, &empty);

  // Block the signals until the pid is recorded, so the handler always knows the child.
  sigset_t block, previous;
  sigemptyset(&block);
  sigaddset(&block, SIGINT);
  sigaddset(&block, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &block, &previous);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, args[0], nullptr, &attributes, args.data(), environ);
  posix_spawnattr_destroy(&attributes);
  if (spawned != 0) {
    pthread_sigmask(SIG_SETMASK, &previous, nullptr);
    if (error) *error = std::string("cannot start ") + argv[0] + ": " + std::strerror(spawned);
    return -1;
  }
  g_child_pid = pid;
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);

  int status = 0;
  pid_t waited = 0;
  do {
    waited = ::waitpid(pid, &status, 0);
  } while (waited < 0 && errno == EINTR);
  pthread_sigmask(SIG_BLOCK, &block, &previous);
  g_child_pid = 0;
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  if (waited < 0) {
    if (error) *error = std::string("waitpid: ") + std::strerror(errno);
    return -1;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

}  // namespace riskplan
