#include "metrolux/cli/cli.h"

#include "metrolux/cli/common.h"
#include "metrolux/util/input_file.h"
#include "metrolux/util/version.h"

#include <cstdio>
#include <exception>
#include <new>

namespace metrolux::cli {

int run(int argc, char** argv) {
  CLI::App app{"Metrolux: global illumination by Metropolis iteration (Szirmay-Kalos et al. 2004)",
               "metrolux"};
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
      std::fprintf(stderr, "metrolux: error: unknown command '%s' (expected render, bake, info, compare, bench or convert)\n"
                           "Run with --help for more information.\n", argv[1]);
      return 2;
    }
  }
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
    std::fprintf(stderr, "metrolux: error: %s\nRun with --help for more information.\n", e.what());
    return 2;
  }
  try {
    for (const Command& command : commands)
      if (command.app->parsed()) return command.run();
    std::fprintf(stderr, "metrolux: error: no command given\n");
    return 2;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "metrolux: error: %s\nRun with --help for more information.\n", e.what());
    return 2;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "metrolux: error: %s\n", e.what());
    return 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "metrolux: error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "metrolux: error: out of memory (a memory estimate fell short; METROLUX_MEMORY_BUDGET "
                         "sets the budget the checks use)\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "metrolux: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace metrolux::cli
