// The settings pipeline (cli/settings.h): the binding table against the settings types'
// defaults and limits, scene settings below the command line, and the four commands that read a
// scene's settings (render, info, bench solver, bench compare) agreeing on them.
#include "run_cli.h"

#include "metrolux/cli/settings.h"

#include <nlohmann/json.hpp>

#include <regex>

namespace metrolux {
namespace {

using cli::RunSettings;
using test::run_metrolux;

// Parses `args` (after the program name) with the render command's rows bound to `s`.
cli::SettingsBinding parse_render_args(RunSettings& s, CLI::App& app, std::vector<std::string> args) {
  cli::SettingsBinding b = cli::bind_settings(app, s, cli::kRenderKeys);
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments in reverse order
  app.parse(args);
  return b;
}

TEST(Settings, DefaultsAreTheSettingsTypesDefaults) {
  RunSettings s;
  CLI::App app;
  parse_render_args(s, app, {});
  const SolverOptions so = s.solver_options();
  const SolverOptions defaults;
  EXPECT_EQ(so.rays, defaults.rays);
  EXPECT_EQ(so.chains, defaults.chains);
  EXPECT_EQ(so.large_step_probability, defaults.large_step_probability);
  EXPECT_EQ(so.small_step_size, defaults.small_step_size);
  EXPECT_EQ(so.burn_in, defaults.burn_in);
  EXPECT_EQ(so.large_step_mis, defaults.large_step_mis);
  const ImagePassOptions io = s.image_pass_options();
  EXPECT_EQ(io.spp, ImagePassOptions{}.spp);
  EXPECT_EQ(io.glossy_spp, ImagePassOptions{}.glossy_spp);
  EXPECT_EQ(io.direct_samples, ImagePassOptions{}.direct_samples);
  EXPECT_EQ(s.effective_spp(/*preview=*/true), cli::kDefaultPreviewSpp);
  s.method = "path";
  EXPECT_EQ(s.effective_spp(), cli::kDefaultPathSpp);
  // --help shows them.
  const std::string help = app.help();
  EXPECT_NE(help.find(fmt::format("={}", defaults.small_step_size)), std::string::npos) << help;
  EXPECT_NE(help.find(fmt::format("[1 - {}]", SolverOptions::kMaxChains)), std::string::npos) << help;
}

TEST(Settings, CommandLineReachesEveryComponent) {
  RunSettings s;
  CLI::App app;
  parse_render_args(s, app,
                    {"--seed",
                     "9",
                     "--threads",
                     "2",
                     "--step-size",
                     "0.25",
                     "--large-step",
                     "0.3",
                     "--chains",
                     "7",
                     "--burn-in",
                     "3",
                     "--no-large-step-mis",
                     "--spp",
                     "5",
                     "--glossy-spp",
                     "2",
                     "--direct-samples",
                     "3",
                     "--patches",
                     "1234",
                     "--method",
                     "shooting",
                     "--rays",
                     "4321",
                     "--no-contacts"});
  const SolverOptions so = s.solver_options();
  EXPECT_EQ(so.method, SolverMethod::shooting);
  EXPECT_EQ(so.seed, 9u);
  EXPECT_EQ(so.threads, 2);
  EXPECT_EQ(so.small_step_size, 0.25);
  EXPECT_EQ(so.large_step_probability, 0.3);
  EXPECT_EQ(so.chains, 7);
  EXPECT_EQ(so.burn_in, BurnIn::fixed(3));
  EXPECT_FALSE(so.large_step_mis);
  EXPECT_EQ(so.rays, 4321);
  EXPECT_FALSE(s.world_options().contacts.enabled);
  RunSettings d;
  EXPECT_TRUE(d.world_options().contacts.enabled) << "on by default";
  d.method = "path";
  EXPECT_FALSE(d.world_options().contacts.enabled) << "the path tracer needs no patches";
  const ImagePassOptions io = s.image_pass_options();
  EXPECT_EQ(io.spp, 5);
  EXPECT_EQ(io.seed, 9u);
  EXPECT_EQ(io.threads, 2);
  EXPECT_EQ(io.glossy_spp, 2);
  EXPECT_EQ(io.direct_samples, 3);
  EXPECT_EQ(s.world_options().tessellation.target_patches, 1234);
  EXPECT_FALSE(s.auto_patches);
}

// --patches auto is the default of render; "auto" or a count from the command line and from a
// scene's render block; anything else is refused naming the option or the key.
TEST(Settings, PatchesAutoOrACount) {
  {
    RunSettings s;
    CLI::App app;
    parse_render_args(s, app, {});
    EXPECT_TRUE(s.auto_patches);
    EXPECT_EQ(cli::settings_to_json(s)["patches"], "auto");
  }
  {
    RunSettings s;
    CLI::App app;
    parse_render_args(s, app, {"--patches", "0"});
    EXPECT_FALSE(s.auto_patches);
    EXPECT_EQ(s.tessellation.target_patches, 0);
    SceneSettings scene;
    scene.file = "scene.json";
    scene.values = {{"patches", "auto"}};
    RunSettings t;
    CLI::App app2;
    auto b = parse_render_args(t, app2, {});
    t.auto_patches = false;
    cli::apply_scene_settings(t, scene, b);
    EXPECT_TRUE(t.auto_patches);
    scene.values = {{"patches", "many"}};
    EXPECT_THROW(cli::apply_scene_settings(t, scene, b), Error);
  }
  for (const char* bad : {"many", "-3", "12x"}) {
    RunSettings s;
    CLI::App app;
    EXPECT_THROW(parse_render_args(s, app, {"--patches", bad}), CLI::ParseError) << bad;
  }
}

TEST(Settings, BurnInAutoOrACount) {
  auto parsed = [](std::vector<std::string> args) {
    RunSettings s;
    CLI::App app;
    parse_render_args(s, app, std::move(args));
    return s.solver.burn_in;
  };
  EXPECT_TRUE(parsed({}).automatic) << "automatic by default";
  EXPECT_EQ(cli::settings_to_json(RunSettings{})["burn_in"], "auto");
  EXPECT_TRUE(parsed({"--burn-in", "auto"}).automatic);
  EXPECT_TRUE(parsed({"--burn-in", "-1"}).automatic) << "the earlier spelling of auto";
  EXPECT_EQ(parsed({"--burn-in", "0"}), BurnIn::fixed(0));
  EXPECT_EQ(parsed({"--burn-in", "7"}), BurnIn::fixed(7));
  for (const char* bad : {"-2", "many", "1000001", "3x"}) {
    RunSettings s;
    CLI::App app;
    EXPECT_THROW(parse_render_args(s, app, {"--burn-in", bad}), CLI::ParseError) << bad;
  }
  SceneSettings scene;
  scene.file = "scene.json";
  for (const nlohmann::json& v : {nlohmann::json("auto"), nlohmann::json(-1)}) {
    RunSettings t;
    t.solver.burn_in = BurnIn::fixed(2);
    scene.values = {{"burn_in", v}};
    cli::apply_scene_settings(t, scene, cli::SettingsBinding{});
    EXPECT_TRUE(t.solver.burn_in.automatic) << v.dump();
  }
  for (const nlohmann::json& v : {nlohmann::json("soon"), nlohmann::json(-5), nlohmann::json(2.5)}) {
    RunSettings t;
    scene.values = {{"burn_in", v}};
    EXPECT_THROW(cli::apply_scene_settings(t, scene, cli::SettingsBinding{}), Error) << v.dump();
  }
  SolverOptions negative;
  negative.burn_in = BurnIn::fixed(-1);
  EXPECT_THROW(negative.validate(), Error) << "a fixed count is >= 0";
}

TEST(Settings, CommandLineRangesPrintTheLimit) {
  struct Case {
    std::string flag, value, limit;
  };
  for (const Case& c : std::vector<Case>{{"--chains", "5000", std::to_string(SolverOptions::kMaxChains)},
                                         {"--patches", "100000000", std::to_string(TessellationOptions::kMaxPatches)},
                                         {"--width", "20000", std::to_string(Camera::kMaxImageSize)},
                                         {"--spp", "0", std::to_string(ImagePassOptions::kMaxSpp)},
                                         {"--step-size", "0", "(0, 1]"},
                                         {"--seed", "-1", "[0, "},
                                         {"--rays", "0", std::to_string(SolverOptions::kMaxRays)}}) {
    RunSettings s;
    CLI::App app;
    try {
      parse_render_args(s, app, {c.flag, c.value});
      ADD_FAILURE() << c.flag << " " << c.value << " was accepted";
    } catch (const CLI::ParseError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(c.flag), std::string::npos) << msg;
      EXPECT_NE(msg.find(c.limit), std::string::npos) << msg;
    }
  }
}

TEST(Settings, SceneSettingsBelowTheCommandLine) {
  SceneSettings scene;
  scene.file = "scene.json";
  scene.values = {{"rays", 5000}, {"seed", 3}, {"step_size", 0.2}, {"patches", 800}, {"glossy_spp", 0}};
  {
    RunSettings s;
    CLI::App app;
    auto b = parse_render_args(s, app, {});
    cli::apply_scene_settings(s, scene, b);
    EXPECT_EQ(s.solver.rays, 5000);
    EXPECT_EQ(s.seed, 3u);
    EXPECT_EQ(s.solver.small_step_size, 0.2);
    EXPECT_EQ(s.tessellation.target_patches, 800);
    EXPECT_EQ(s.image.glossy_spp, 0);
  }
  {
    RunSettings s;
    CLI::App app;
    auto b = parse_render_args(s, app, {"--seed", "11", "--step-size", "0.05"});
    cli::apply_scene_settings(s, scene, b);
    EXPECT_EQ(s.seed, 11u);
    EXPECT_EQ(s.solver.small_step_size, 0.05);
    EXPECT_EQ(s.solver.rays, 5000);  // not given: the scene's
  }
  {
    // --time and the scene's rays are one budget: the command line's wins as a whole.
    RunSettings s;
    CLI::App app;
    auto b = parse_render_args(s, app, {"--time", "2"});
    cli::apply_scene_settings(s, scene, b);
    EXPECT_EQ(s.solver.rays, SolverOptions{}.rays);
    EXPECT_EQ(s.solver.time_seconds, 2.0);
  }
}

TEST(Settings, SceneValuesAreCheckedNamingFileAndKey) {
  struct Case {
    nlohmann::json values;
    std::string expected;
  };
  for (const Case& c : std::vector<Case>{{{{"chains", 5000}}, "[1, 4096]"},
                                         {{{"rays", "many"}}, "expected a number"},
                                         {{{"spp", 2.5}}, "expected an integer"},
                                         {{{"seed", -1}}, "render.seed"},
                                         {{{"method", "radiosity"}}, "radiosity"},
                                         {{{"large_step_mis", 1}}, "true or false"},
                                         {{{"patches", 1e9}}, std::to_string(TessellationOptions::kMaxPatches)}}) {
    SceneSettings scene;
    scene.file = "dir/s.json";
    scene.values = c.values;
    RunSettings s;
    CLI::App app;
    auto b = parse_render_args(s, app, {});
    try {
      cli::apply_scene_settings(s, scene, b);
      ADD_FAILURE() << c.values.dump() << " was accepted";
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("dir/s.json"), std::string::npos) << msg;
      EXPECT_NE(msg.find("render." + c.values.begin().key()), std::string::npos) << msg;
      EXPECT_NE(msg.find(c.expected), std::string::npos) << msg;
    }
  }
}

// Every row reads back what it wrote: to_json -> a scene's render block -> from_json.
TEST(Settings, EveryKeyRoundTripsThroughASceneBlock) {
  RunSettings changed;
  changed.method = "shooting";
  changed.seed = 42;
  changed.threads = 3;
  changed.spp = 6;
  changed.width = 100;
  changed.height = 50;
  changed.fov = 30;
  changed.solver.rays = 777;
  changed.solver.time_seconds = 1.5;
  changed.solver.chains = 9;
  changed.solver.large_step_probability = 0.7;
  changed.solver.small_step_size = 0.3;
  changed.solver.burn_in = BurnIn::fixed(5);
  changed.solver.large_step_mis = false;
  changed.solver.connection_share = 0.3;
  changed.solver.gathering_share = 0.1;
  changed.solver.area_floor_quantile = 0.25;
  changed.solver.local_small_steps = false;
  changed.solver.stratified_independent_steps = false;
  changed.image.direct_samples = 2;
  changed.image.glossy_spp = 1;
  changed.image.gather_rays = 3;
  changed.image.gather_short_factor = 2.5f;
  changed.image.guide.fraction = 0.25f;
  changed.image.guide.rays_per_cell = 64;
  changed.image.guide.grid = 8;
  changed.image.gather = false;
  changed.image_noise = 0.03;
  changed.image_time = 2;
  changed.max_spp = 64;
  changed.tessellation.target_patches = 99;
  changed.auto_patches = false;  // "patches": 99 instead of "auto"
  changed.contacts.enabled = false;
  changed.sky_rotate = 30;
  changed.sky_scale = 2;
  changed.sun = "0,1,0,3";
  changed.portal = "0,0,0,1,0,0,1,1,0,0,1,0";
  changed.portal_fallback = 0.2f;
  changed.denoise = true;
  changed.denoiser = "oidn";  // a scene may name it; render refuses it where the build lacks it
  const nlohmann::json written = cli::settings_to_json(changed);
  EXPECT_EQ(written.size(), cli::settings_keys().size());
  const nlohmann::json defaults = cli::settings_to_json(RunSettings{});
  SceneSettings scene;
  scene.file = "s.json";
  scene.values = written;
  RunSettings read;
  cli::apply_scene_settings(read, scene, cli::SettingsBinding{});
  EXPECT_EQ(cli::settings_to_json(read), written);
  for (const std::string& key : cli::settings_keys())
    EXPECT_NE(written[key], defaults[key]) << key << ": the test must change every setting";
}

// The components' own checks (for callers other than the command line) name keys, not flags.
TEST(Settings, LibraryMessagesNameKeysAndLimits) {
  auto message = [](auto&& validate) {
    try {
      validate();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  SolverOptions so;
  so.chains = 5000;
  std::string m = message([&] { so.validate(); });
  EXPECT_NE(m.find("solver.chains"), std::string::npos) << m;
  EXPECT_NE(m.find(std::to_string(SolverOptions::kMaxChains)), std::string::npos) << m;
  EXPECT_EQ(m.find("--"), std::string::npos) << m;
  so = SolverOptions{};
  so.rays = 0;
  EXPECT_NE(message([&] { so.validate(); }).find("solver.rays"), std::string::npos);
  so.time_seconds = 2;  // a time budget: the ray count is not the budget
  EXPECT_EQ(message([&] { so.validate(); }), "accepted");
  EXPECT_EQ(message([] { SolverOptions{}.validate(); }), "accepted");
  ImagePassOptions io;
  io.glossy_spp = -1;
  m = message([&] { io.validate(); });
  EXPECT_NE(m.find("image.glossy_spp"), std::string::npos) << m;
  EXPECT_NE(m.find(std::to_string(ImagePassOptions::kMaxGlossySpp)), std::string::npos) << m;
}

// Comma-separated lists: CLI11 splits (->delimiter), counts (->expected) and checks each item.
TEST(CliLists, ItemsAreCheckedAndCounted) {
  auto parse_times = [](std::vector<std::string> args) {
    CLI::App app;
    std::vector<double> times;
    app.add_option("--times", times)->delimiter(',')->check(cli::PositiveUpTo(100));
    std::reverse(args.begin(), args.end());
    app.parse(args);
    return times;
  };
  EXPECT_EQ(parse_times({"--times", "1,4,16"}), (std::vector<double>{1, 4, 16}));
  EXPECT_EQ(parse_times({"--times", "2.5,1e1"}), (std::vector<double>{2.5, 10}));
  for (const char* bad : {"", "1,0,2", "0", "-1", "abc", "1x", "1,nan", "inf", "101"})
    EXPECT_THROW(parse_times({"--times", bad}), CLI::ParseError) << "accepted '" << bad << "'";

  auto parse_eye = [](std::vector<std::string> args) {
    CLI::App app;
    std::vector<float> eye;
    cli::add_vec3_option(app, "--eye", eye, "");
    std::reverse(args.begin(), args.end());
    app.parse(args);
    return eye;
  };
  EXPECT_EQ(parse_eye({"--eye=-1,2,3.5"}), (std::vector<float>{-1, 2, 3.5f}));
  for (const char* bad : {"1,2", "1,2,3,4", "1,x,3", "1,nan,3", ""})
    EXPECT_THROW(parse_eye({"--eye", bad}), CLI::ParseError) << "accepted '" << bad << "'";
}

// --- the commands, as a user runs them -------------------------------------------------------

TEST(SettingsCli, ChainsOutOfRangeIsAUsageError) {
  auto dir = test::temp_dir_for_test();
  auto r = run_metrolux({"render", "--chains", "5000", "-o", (dir / "x.exr").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--chains"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("4096"), std::string::npos) << r.err;
  r = run_metrolux({"render", "--stats", "", "-o", (dir / "x.exr").string()});
  EXPECT_EQ(r.exit_code, 2) << "an empty value is not 'not given': " << r.err;
  EXPECT_NE(r.err.find("--stats"), std::string::npos) << r.err;
  r = run_metrolux({"render", "--rays", "", "-o", (dir / "x.exr").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_metrolux({"bench", "solver", "--chains", "0"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = run_metrolux({"bench", "compare", "--step-size", "2"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

TEST(SettingsCli, SceneFileOutOfRangeExitsOneNamingFileAndKey) {
  auto dir = test::temp_dir_for_test();
  auto scene = (dir / "bad.json").string();
  std::ofstream(scene) << R"({"meshes": [{"builtin": "cornell"}], "render": {"chains": 5000}})";
  for (std::vector<std::string> args :
       {std::vector<std::string>{"render", scene, "-o", (dir / "x.exr").string()},
        std::vector<std::string>{"info", scene}, std::vector<std::string>{"bench", "solver", scene}}) {
    auto r = run_metrolux(args);
    EXPECT_EQ(r.exit_code, 1) << args[0] << ": " << r.err;
    EXPECT_NE(r.err.find(scene), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("render.chains"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("4096"), std::string::npos) << r.err;
  }
}

// render, info, bench solver and bench compare tessellate a scene the same way: by its render
// block's patches unless --patches is given (the built-in cornell box suggests 6000 the same way).
TEST(SettingsCli, CommandsAgreeOnTheScenesSettings) {
  auto dir = test::temp_dir_for_test();
  auto scene = (dir / "s.json").string();
  std::ofstream(scene) << R"({"meshes": [{"builtin": "cornell"}], "render": {"patches": 700, "step_size": 0.2}})";

  auto render_patches = [&](std::vector<std::string> extra) {
    auto stats = (dir / "stats.json").string();
    std::vector<std::string> args = {"render",  scene,      "--rays", "20000", "--width",
                                     "8",       "--height", "8",      "-o",    (dir / "a.exr").string(),
                                     "--stats", stats,      "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto r = run_metrolux(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(test::read_text(stats));
    EXPECT_EQ(j["options"]["step_size"].get<double>(), extra.empty() ? 0.2 : 0.5);
    return j["scene_info"]["patches"].get<long long>();
  };
  auto info_patches = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"info", scene, "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto r = run_metrolux(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out)["patches"].get<long long>();
  };
  auto bench_solver_patches = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"bench", "solver", scene, "--rays", "20000", "--json", "-q"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto r = run_metrolux(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["rows"][0]["solver"].is_object(), true);
    return j["rows"][0]["patches"].get<long long>();
  };
  auto bench_compare_patches = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = {"bench",   "compare", scene,
                                     "--width", "8",       "--height",
                                     "8",       "--times", "0.05",
                                     "--rays",  "5000",    "--reference-spp",
                                     "2",       "--cache", (dir / "cache").string()};
    args.insert(args.end(), extra.begin(), extra.end());
    auto r = run_metrolux(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::smatch m;
    EXPECT_TRUE(std::regex_search(r.err, m, std::regex("\\((\\d+) patches, 8x8\\)"))) << r.err;
    return m.size() > 1 ? std::stoll(m[1]) : -1;
  };

  const long long from_scene = render_patches({});
  EXPECT_NEAR(from_scene, 700, 70);
  EXPECT_EQ(info_patches({}), from_scene);
  EXPECT_EQ(bench_solver_patches({}), from_scene);
  EXPECT_EQ(bench_compare_patches({}), from_scene);

  const long long from_cli = render_patches({"--patches", "300", "--step-size", "0.5"});
  EXPECT_NEAR(from_cli, 300, 30);
  EXPECT_EQ(info_patches({"--patches", "300"}), from_cli);
  EXPECT_EQ(bench_solver_patches({"--patches", "300"}), from_cli);
  EXPECT_EQ(bench_compare_patches({"--patches", "300"}), from_cli);

  // --patches auto (render's default for a scene without a patches setting, and info's): info runs
  // the same pilot for the same budget, so it reports the patches render solves on.
  const long long auto_render = render_patches({"--patches", "auto", "--step-size", "0.5"});
  EXPECT_GT(auto_render, 1000);  // the budget's minimum is 2000 patches (auto_patches.h)
  EXPECT_EQ(info_patches({"--patches", "auto", "--rays", "20000"}), auto_render);
}

}  // namespace
}  // namespace metrolux
