#include "metrolux/app/dispatch.h"

#include "metrolux/benchcli/bench_command.h"
#include "metrolux/cli/common.h"
#include "metrolux/util/cluster.h"
#include "metrolux/util/input_file.h"
#include "metrolux/util/log.h"
#include "metrolux/util/version.h"

#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include <fcntl.h>
#include <unistd.h>

namespace metrolux::cli {

namespace {

// A rank other than 0 of a job (docs/DESIGN.md §13) prints nothing of its own: its stdout goes to
// /dev/null, its info messages are dropped and its warnings carry its rank. Rank 0 alone prints
// progress and results (and writes the outputs: util/atomic_file.h).
void quiet_other_ranks() {
  if (cluster::root()) return;
  const int null_fd = open("/dev/null", O_WRONLY);
  if (null_fd >= 0) {
    std::fflush(stdout);
    dup2(null_fd, STDOUT_FILENO);
    close(null_fd);
  }
  log::set_sink(
      [](log::Level kind, const std::string& message, void*) {
        if (kind != log::Level::quiet) return;
        std::fprintf(stderr, "metrolux: rank %d: warning: %s\n", cluster::rank(), message.c_str());
      },
      nullptr);
}

// Prints "metrolux: error: <what><suffix>" and returns code; in a job of several processes ends
// the whole job instead, naming the rank (cluster::abort_job), since the other ranks would wait
// for this one forever.
int report_error(const std::string& what, int code, const char* suffix = "") {
  if (cluster::distributed()) cluster::abort_job(what, code);
  std::fprintf(stderr, "metrolux: error: %s%s\n", what.c_str(), suffix);
  return code;
}

}  // namespace

int run(int argc, char** argv) {
  CLI::App app{"Metrolux: global illumination by Metropolis iteration (Szirmay-Kalos et al. 2004)", "metrolux"};
  app.set_version_flag("--version", std::string("metrolux ") + kVersion);
  app.require_subcommand(1);
  app.footer("Run `metrolux <command> --help` for the options of a command.");
  std::vector<Command> commands;
  try {
    commands.push_back(add_render_command(app));
    commands.push_back(add_info_command(app));
    commands.push_back(add_compare_command(app));
    commands.push_back(add_bench_command(app));
    commands.push_back(add_convert_command(app));
    commands.push_back(add_bake_command(app));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "metrolux: internal error setting up the command line: %s\n", e.what());
    return 1;
  }
  // An unknown first word would otherwise read "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const Command& command : commands) known = known || command.app->get_name() == argv[1];
    if (!known) {
      std::fprintf(stderr,
                   "metrolux: error: unknown command '%s' (expected render, bake, info, compare, bench or convert)\n"
                   "Run with --help for more information.\n",
                   argv[1]);
      return 2;
    }
  }
  quiet_other_ranks();
  set_command_line(argc, argv);
  clear_noted_input_files();  // the inputs of this command only (outputs are compared with them)
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return report_error(e.what(), 2, "\nRun with --help for more information.");
  }
  try {
    for (const Command& command : commands)
      if (command.app->parsed()) return command.run();
    return report_error("no command given", 2);
  } catch (const UsageError& e) {
    return report_error(e.what(), 2, "\nRun with --help for more information.");
  } catch (const CLI::ParseError& e) {
    return report_error(e.what(), 2);
  } catch (const Error& e) {
    return report_error(e.what(), 1);
  } catch (const std::bad_alloc&) {
    return report_error(
        "out of memory (a memory estimate fell short; METROLUX_MEMORY_BUDGET sets the budget the "
        "checks use)",
        1);
  } catch (const std::exception& e) {
    return report_error(e.what(), 1);
  }
}

}  // namespace metrolux::cli
