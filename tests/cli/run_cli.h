#pragma once
// Runs the built metrolux executable in a child process (fork/exec, stdout and stderr captured
// through files) and gives back its exit status and output.
#include "support/test_paths.h"

#include <gtest/gtest.h>

#include <csignal>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace metrolux::test {

struct CliResult {
  int exit_code = -1;  // exit status, or -1 if killed by a signal
  int signal = 0;      // the signal that killed it, 0 if it exited
  std::string out, err;
  double seconds = 0;
};

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// A fresh directory for one test's files.
inline std::filesystem::path temp_dir_for_test() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             (std::string("metrolux_") + info->test_suite_name() + "_" + info->name() + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// A signal sent to the child `after_seconds` after the previous signal (the first: after the
// child started), or with `after_file`, that long after that file first exists, or with
// `after_stderr`, that long after the child's stderr first contains that text.
struct TimedSignal {
  double after_seconds = 0;
  int signal = SIGINT;
  std::string after_file;
  std::string after_stderr;
};

// An address-space limit (RLIMIT_AS, bytes) for the children run_metrolux forks; 0: none.
inline uint64_t& child_address_space_limit() {
  static uint64_t bytes = 0;
  return bytes;
}

// Runs metrolux with args, sending `signals` in order; a child still running after
// timeout_seconds is killed (SIGKILL; the result then has signal == SIGKILL). `last_signal_at`,
// if given, receives the seconds since start when the last signal was sent.
CliResult run_metrolux_signals(const std::vector<std::string>& args, const std::vector<TimedSignal>& signals,
                               double timeout_seconds = 600, double* last_signal_at = nullptr);

// Runs metrolux with args. If interrupt_after_seconds > 0, sends SIGINT once after that long.
inline CliResult run_metrolux(const std::vector<std::string>& args, double interrupt_after_seconds = 0) {
  std::vector<TimedSignal> signals;
  if (interrupt_after_seconds > 0) signals.push_back({interrupt_after_seconds, SIGINT, "", ""});
  return run_metrolux_signals(args, signals);
}

// The same for any program (e.g. mpirun running metrolux: cluster_test.cpp).
CliResult run_program_signals(const std::string& program, const std::vector<std::string>& args,
                              const std::vector<TimedSignal>& signals, double timeout_seconds = 600,
                              double* last_signal_at = nullptr);

inline CliResult run_metrolux_signals(const std::vector<std::string>& args, const std::vector<TimedSignal>& signals,
                                      double timeout_seconds, double* last_signal_at) {
  return run_program_signals(metrolux_binary(), args, signals, timeout_seconds, last_signal_at);
}

inline CliResult run_program_signals(const std::string& program, const std::vector<std::string>& args,
                                     const std::vector<TimedSignal>& signals, double timeout_seconds,
                                     double* last_signal_at) {
  static int counter = 0;
  auto base = std::filesystem::temp_directory_path() /
              ("metrolux_cli_" + std::to_string(getpid()) + "_" + std::to_string(counter++));
  const std::string out_path = base.string() + ".out", err_path = base.string() + ".err";
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = fork();
  if (pid == 0) {
    int out = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, 1);
    dup2(err, 2);
    std::vector<std::string> storage = args;
    std::string binary = program;
    std::vector<char*> argv;
    argv.push_back(binary.data());
    for (auto& a : storage) argv.push_back(a.data());
    argv.push_back(nullptr);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    if (const uint64_t limit = child_address_space_limit()) {
      const struct rlimit as { limit, limit };
      setrlimit(RLIMIT_AS, &as);
    }
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  CliResult r;
  if (pid < 0) return r;
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  int status = 0;
  bool done = false;
  auto poll = [&] {
    if (!done && waitpid(pid, &status, WNOHANG) == pid) done = true;
    return done;
  };
  double from = 0;
  for (const TimedSignal& s : signals) {
    if (!s.after_file.empty()) {
      while (!poll() && !std::filesystem::exists(s.after_file) && elapsed() < timeout_seconds)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      from = elapsed();
    }
    if (!s.after_stderr.empty()) {
      while (!poll() && read_text(err_path).find(s.after_stderr) == std::string::npos && elapsed() < timeout_seconds)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      from = elapsed();
    }
    while (!poll() && elapsed() < from + s.after_seconds) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    if (poll()) break;
    kill(pid, s.signal);
    from = elapsed();
    if (last_signal_at) *last_signal_at = from;
  }
  while (!poll()) {
    if (elapsed() > timeout_seconds) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      done = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.out = read_text(out_path);
  r.err = read_text(err_path);
  std::filesystem::remove(out_path);
  std::filesystem::remove(err_path);
  return r;
}

}  // namespace metrolux::test
