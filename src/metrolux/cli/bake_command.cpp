// `metrolux bake SCENE OUT.glb|.gltf|.ply [render options]`: the bake-only workflow, the same as
// `metrolux render SCENE --bake OUT --no-image [render options]` (solve, no image pass, no
// image). The render options go after SCENE and OUT.
#include "metrolux/cli/common.h"

#include <memory>

namespace metrolux::cli {
namespace {

struct BakeArgs {
  std::string scene, output;
  CLI::App* app = nullptr;
};

int run_bake(const BakeArgs& a) {
  std::vector<std::string> words = {"metrolux", "render", a.scene, "--bake", a.output, "--no-image"};
  for (const std::string& extra : a.app->remaining()) words.push_back(extra);
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  // The render command itself, parsed from these words (a command line error in them is a usage
  // error of this command, reported by the dispatch as any other).
  CLI::App app{"metrolux", "metrolux"};
  Command render = add_render_command(app);
  try {
    app.parse(static_cast<int>(words.size()), argv.data());
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    usage_fail("{}", e.what());
  }
  return render.run();
}

}  // namespace

Command add_bake_command(CLI::App& app) {
  auto args = std::make_shared<BakeArgs>();
  CLI::App* sub = app.add_subcommand(
      "bake", "Solve a scene and write only its bake (= render SCENE --bake OUT --no-image [options])");
  sub->add_option("scene", args->scene, "Built-in scene name, mesh file or JSON scene")->required();
  sub->add_option("output", args->output, "The bake: .glb, .gltf or .ply")->required()->check(NonEmpty);
  sub->allow_extras();
  sub->footer(
      "Any `metrolux render` option may follow SCENE and OUT (--patches, --rays, --exposure, --scale, --sky, "
      "--light, --stats, ...); see `metrolux render --help`.");
  args->app = sub;
  return {sub, [args] { return run_bake(*args); }};
}

}  // namespace metrolux::cli
