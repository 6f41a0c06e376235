#include "cli/interrupt.h"

#include <csignal>

#include <fmt/format.h>

#include "cli/common.h"

namespace rb::cli {

namespace {
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "the signal handler needs lock-free atomics");

extern "C" void on_stop_signal(int sig) {
  int expected = 0;
  g_signal.compare_exchange_strong(expected, sig);
  g_stop.store(true);
}

std::string shell_quote(const std::string& arg) {
  if (!arg.empty() && arg.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./=:,+@%") ==
                          std::string::npos)
    return arg;
  std::string out = "'";
  for (char c : arg) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}  // namespace

const std::atomic<bool>* install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;  // a second signal takes the default action: the process ends at once
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return &g_stop;
}

int stop_signal() { return g_signal.load(); }

std::string resume_command_line() {
  std::string out;
  bool has_resume = false;
  for (const std::string& a : g_argv) {
    if (a == "--restart") continue;
    has_resume = has_resume || a == "--resume";
    if (!out.empty()) out += ' ';
    out += shell_quote(a);
  }
  if (!has_resume) out += " --resume";
  // A distributed run resumes with any number of ranks (docs/scaling.md).
  if (g_ranks->distributed()) out.insert(0, "mpirun -np N ").append("   (any N)");
  return out;
}

CheckpointPolicy checkpoint_policy(bool resume, bool restart) {
  if (resume && restart) throw BadInput("--resume and --restart exclude each other");
  return resume ? CheckpointPolicy::resume : restart ? CheckpointPolicy::restart : CheckpointPolicy::refuse;
}

CheckpointRequest make_checkpoint_request(bool resume, bool restart) {
  CheckpointRequest r;
  r.enabled = true;
  r.policy = checkpoint_policy(resume, restart);
  r.stop = install_stop_handlers();
  r.note = [](const std::string& msg) { fmt::print(stderr, "roadbrdf: {}\n", msg); };
  return r;
}

}  // namespace rb::cli
