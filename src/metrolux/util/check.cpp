#include "metrolux/util/check.h"

#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string_view>
#include <utility>

namespace metrolux {

namespace {

struct Context {
  std::mutex mutex;
  std::string command;      // the process's command line, arguments quoted where needed
  std::string description;  // the work in progress
  int iteration = -1;
};

Context& context() {
  static Context c;
  return c;
}

// "a b" -> 'a b'; plain words stay as they are.
std::string shell_quoted(std::string_view arg) {
  if (!arg.empty() && arg.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
                                            "-_=.,/:+@%") == std::string_view::npos)
    return std::string(arg);
  std::string out = "'";
  for (char ch : arg) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return out + "'";
}

// The path from "src/" or "tests/" on: the repository path, whatever the build directory.
std::string_view short_path(std::string_view file) {
  for (std::string_view root : {"src/metrolux/", "tests/"}) {
    const size_t at = file.rfind(root);
    if (at != std::string_view::npos) return file.substr(at);
  }
  return file;
}

}  // namespace

void set_reproduction_command(int argc, const char* const* argv) {
  std::string command;
  for (int i = 0; i < argc; ++i) {
    if (i > 0) command += ' ';
    command += shell_quoted(i == 0 ? std::string_view("metrolux") : std::string_view(argv[i]));
  }
  Context& c = context();
  std::lock_guard lock(c.mutex);
  c.command = std::move(command);
}

ReproductionScope::ReproductionScope(std::string description) {
  Context& c = context();
  std::lock_guard lock(c.mutex);
  previous_ = std::exchange(c.description, std::move(description));
  previous_iteration_ = std::exchange(c.iteration, -1);
}

ReproductionScope::~ReproductionScope() {
  Context& c = context();
  std::lock_guard lock(c.mutex);
  c.description = std::move(previous_);
  c.iteration = previous_iteration_;
}

void ReproductionScope::set_iteration(int iteration) {
  Context& c = context();
  std::lock_guard lock(c.mutex);
  c.iteration = iteration;
}

std::string reproduction_context() {
  Context& c = context();
  std::lock_guard lock(c.mutex);
  std::string out;
  if (!c.description.empty()) {
    out += "  while " + c.description;
    if (c.iteration >= 0) out += fmt::format(", iteration {}", c.iteration);
    out += '\n';
  }
  if (!c.command.empty()) out += "  to reproduce: " + c.command + '\n';
  return out;
}

void check_failed(const char* file, int line, const char* condition, const std::string& message) {
  std::string text =
      fmt::format("metrolux: internal error: CHECK failed at {}:{}: {}", short_path(file), line, condition);
  if (!message.empty()) text += " (" + message + ")";
  text += '\n';
  text += reproduction_context();
  text += "  This is a bug in metrolux, not a problem with the input; please report it with the lines above.\n";
  std::fputs(text.c_str(), stderr);
  std::fflush(stderr);
  std::_Exit(kInvariantExitCode);
}

}  // namespace metrolux
