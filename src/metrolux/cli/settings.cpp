// The binding table: every setting a command line, a scene's "render" block, the stats record
// and the bench commands know, in one place (see settings.h, "HOW TO ADD AN OPTION").
#include "metrolux/cli/settings.h"

#include "metrolux/util/log.h"

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <type_traits>

namespace metrolux::cli {

int RunSettings::effective_spp(bool preview) const {
  if (spp > 0) return spp;
  if (path()) return kDefaultPathSpp;
  return preview ? kDefaultPreviewSpp : kDefaultImageSpp;
}

SolverOptions RunSettings::solver_options() const {
  SolverOptions o = solver;
  o.method = parse_solver_method(method);
  o.seed = seed;
  o.threads = threads;
  return o;
}

ImagePassOptions RunSettings::image_pass_options() const {
  ImagePassOptions o = image;
  o.spp = effective_spp();
  o.seed = seed;
  o.threads = threads;
  return o;
}

void RunSettings::apply_image_budget(ImagePassOptions& o) const {
  o.spp = kImagePassSpp;
  o.passes = std::max(1, max_spp / kImagePassSpp);
  o.time_budget_seconds = image_time;
  o.target_noise = image_time > 0 ? 0.0 : image_noise;
}

WorldOptions RunSettings::world_options() const {
  WorldOptions o;
  o.tessellation = tessellation;
  o.contacts = contacts;
  o.contacts.enabled = contacts.enabled && !path();
  return o;
}

CLI::Option* SettingsBinding::option(const std::string& key) const {
  auto it = options_.find(key);
  return it == options_.end() ? nullptr : it->second;
}

bool SettingsBinding::given(const std::string& key) const {
  if (marked_.count(key)) return true;
  CLI::Option* o = option(key);
  return o && o->count() > 0;
}

namespace {

using nlohmann::json;

// One row of the table. `add` binds the field to a CLI11 option (with the range as its
// validator and the current value as the default shown by --help); `from_json` checks and sets a
// scene-file value, `to_json` reads the field for the stats record.
struct Row {
  const char* key;
  const char* flag;
  std::string help;
  const char* group;  // rows of one group are overridden together (nullptr: none)
  std::function<CLI::Option*(CLI::App&, RunSettings&, const std::string& flag, const std::string& help)> add;
  std::function<void(RunSettings&, const json&, const std::string& where)> from_json;
  std::function<json(const RunSettings&)> to_json;
};

template <typename Access>
using FieldOf = std::remove_reference_t<std::invoke_result_t<Access, RunSettings&>>;

// A number in `bound`, bound to the field `access` returns.
template <typename Access, typename T = FieldOf<Access>>
Row number_row(const char* key, const char* flag, std::string help, Access access, Bound<T> bound,
               const char* group = nullptr) {
  Row r{key, flag, std::move(help), group, {}, {}, {}};
  r.add = [access, bound](CLI::App& app, RunSettings& s, const std::string& f, const std::string& h) {
    return app.add_option(f, access(s), h)->check(bound_validator(bound))->capture_default_str();
  };
  r.from_json = [access, bound, key](RunSettings& s, const json& v, const std::string& where) {
    if (!v.is_number()) fail("{}: key 'render.{}': expected a number", where, key);
    T value{};
    if constexpr (std::is_integral_v<T>) {
      const double d = v.get<double>();
      if (!v.is_number_integer() && !(std::isfinite(d) && d == std::floor(d)))
        fail("{}: key 'render.{}': expected an integer (got {})", where, key, v.dump());
      if constexpr (std::is_unsigned_v<T>) {
        if (v.is_number_integer() ? v.get<long long>() < 0 && !v.is_number_unsigned() : d < 0)
          fail("{}: key 'render.{}': must be in {} (got {})", where, key, bound.text(), v.dump());
      }
      if (!(d >= static_cast<double>(std::numeric_limits<T>::lowest()) &&
            d <= static_cast<double>(std::numeric_limits<T>::max())))
        fail("{}: key 'render.{}': must be in {} (got {})", where, key, bound.text(), v.dump());
      value = v.is_number_integer() ? v.get<T>() : static_cast<T>(d);
    } else {
      value = v.get<T>();
    }
    if (!bound.contains(value)) fail("{}: key 'render.{}': must be in {} (got {})", where, key, bound.text(), v.dump());
    access(s) = value;
  };
  r.to_json = [access](const RunSettings& s) { return json(access(const_cast<RunSettings&>(s))); };
  return r;
}

// One of `choices`.
template <typename Access>
Row choice_row(const char* key, const char* flag, std::string help, Access access, std::vector<std::string> choices) {
  Row r{key, flag, std::move(help), nullptr, {}, {}, {}};
  r.add = [access, choices](CLI::App& app, RunSettings& s, const std::string& f, const std::string& h) {
    return app.add_option(f, access(s), h)->check(CLI::IsMember(choices))->capture_default_str();
  };
  r.from_json = [access, choices, key](RunSettings& s, const json& v, const std::string& where) {
    if (!v.is_string()) fail("{}: key 'render.{}': expected a string", where, key);
    const std::string value = v.get<std::string>();
    if (std::find(choices.begin(), choices.end(), value) == choices.end())
      fail("{}: key 'render.{}': unknown value '{}' (expected {})", where, key, value, fmt::join(choices, ", "));
    access(s) = value;
  };
  r.to_json = [access](const RunSettings& s) { return json(access(const_cast<RunSettings&>(s))); };
  return r;
}

// A bool the command line sets to `flag_value` with a flag.
template <typename Access>
Row flag_row(const char* key, const char* flag, std::string help, Access access, bool flag_value) {
  Row r{key, flag, std::move(help), nullptr, {}, {}, {}};
  r.add = [access, flag_value](CLI::App& app, RunSettings& s, const std::string& f, const std::string& h) {
    bool& field = access(s);
    return app.add_flag_callback(
        f, [&field, flag_value] { field = flag_value; }, h);
  };
  r.from_json = [access, key](RunSettings& s, const json& v, const std::string& where) {
    if (!v.is_boolean()) fail("{}: key 'render.{}': expected true or false", where, key);
    access(s) = v.get<bool>();
  };
  r.to_json = [access](const RunSettings& s) { return json(access(const_cast<RunSettings&>(s))); };
  return r;
}

// A text checked where it is applied ("" = not set).
template <typename Access>
Row text_row(const char* key, const char* flag, std::string help, Access access) {
  Row r{key, flag, std::move(help), nullptr, {}, {}, {}};
  r.add = [access](CLI::App& app, RunSettings& s, const std::string& f, const std::string& h) {
    return app.add_option(f, access(s), h);
  };
  r.from_json = [access, key](RunSettings& s, const json& v, const std::string& where) {
    if (!v.is_string()) fail("{}: key 'render.{}': expected a string", where, key);
    access(s) = v.get<std::string>();
  };
  r.to_json = [access](const RunSettings& s) { return json(access(const_cast<RunSettings&>(s))); };
  return r;
}

// "patches": "auto" (RunSettings::auto_patches) or a count in TessellationOptions::kPatchesRange.
Row patches_row(const char* key, const char* flag, std::string help) {
  Row r{key, flag, std::move(help), nullptr, {}, {}, {}};
  r.add = [](CLI::App& app, RunSettings& s, const std::string& f, const std::string& h) {
    CLI::Option* o = app.add_option_function<std::string>(
        f,
        [&s](const std::string& v) {
          s.auto_patches = v == "auto";
          if (!s.auto_patches) s.tessellation.target_patches = std::stoll(v);
        },
        h);
    o->check(CLI::Validator(
        [](std::string& input) {
          if (input == "auto") return std::string();
          long long n = 0;
          if (!CLI::detail::lexical_cast(input, n)) return "expected 'auto' or a patch count (got '" + input + "')";
          if (!TessellationOptions::kPatchesRange.contains(n))
            return fmt::format("must be 'auto' or in {} (got {})", TessellationOptions::kPatchesRange.text(), input);
          return std::string();
        },
        "auto|" + TessellationOptions::kPatchesRange.text()));
    o->default_str(s.auto_patches ? "auto" : std::to_string(s.tessellation.target_patches));
    return o;
  };
  r.from_json = [key](RunSettings& s, const json& v, const std::string& where) {
    if (v.is_string() && v.get<std::string>() == "auto") {
      s.auto_patches = true;
      return;
    }
    if (!v.is_number_integer())
      fail("{}: key 'render.{}': expected \"auto\" or an integer (got {})", where, key, v.dump());
    const long long n = v.get<long long>();
    if (!TessellationOptions::kPatchesRange.contains(n))
      fail("{}: key 'render.{}': must be \"auto\" or in {} (got {})", where, key,
           TessellationOptions::kPatchesRange.text(), n);
    s.auto_patches = false;
    s.tessellation.target_patches = n;
  };
  r.to_json = [](const RunSettings& s) { return s.auto_patches ? json("auto") : json(s.tessellation.target_patches); };
  return r;
}

// "burn_in": "auto" (BurnIn automatic) or a fixed count in SolverOptions::kBurnInRange; -1, the
// earlier spelling of auto, is read as auto.
Row burn_in_row(const char* key, const char* flag, std::string help) {
  Row r{key, flag, std::move(help), nullptr, {}, {}, {}};
  r.add = [](CLI::App& app, RunSettings& s, const std::string& f, const std::string& h) {
    CLI::Option* o = app.add_option_function<std::string>(
        f,
        [&s](const std::string& v) {
          s.solver.burn_in = v == "auto" || v == "-1" ? BurnIn{} : BurnIn::fixed(std::stoi(v));
        },
        h);
    o->check(CLI::Validator(
        [](std::string& input) {
          if (input == "auto" || input == "-1") return std::string();
          int n = 0;
          if (!CLI::detail::lexical_cast(input, n))
            return "expected 'auto' or an iteration count (got '" + input + "')";
          if (!SolverOptions::kBurnInRange.contains(n))
            return fmt::format("must be 'auto' or in {} (got {})", SolverOptions::kBurnInRange.text(), input);
          return std::string();
        },
        "auto|" + SolverOptions::kBurnInRange.text()));
    o->default_str(s.solver.burn_in.automatic ? "auto" : std::to_string(s.solver.burn_in.iterations));
    return o;
  };
  r.from_json = [key](RunSettings& s, const json& v, const std::string& where) {
    if ((v.is_string() && v.get<std::string>() == "auto") || (v.is_number_integer() && v.get<long long>() == -1)) {
      s.solver.burn_in = BurnIn{};
      return;
    }
    if (!v.is_number_integer())
      fail("{}: key 'render.{}': expected \"auto\" or an integer (got {})", where, key, v.dump());
    const long long n = v.get<long long>();
    if (!(n >= 0 && n <= SolverOptions::kMaxBurnIn))
      fail("{}: key 'render.{}': must be \"auto\" or in {} (got {})", where, key, SolverOptions::kBurnInRange.text(),
           n);
    s.solver.burn_in = BurnIn::fixed(static_cast<int>(n));
  };
  r.to_json = [](const RunSettings& s) {
    return s.solver.burn_in.automatic ? json("auto") : json(s.solver.burn_in.iterations);
  };
  return r;
}

// Seconds of a time budget: (0, SolverOptions::kMaxSeconds] when given (0, the default, means
// "no time budget").
constexpr Bound<double> kTimeBudget{0, SolverOptions::kMaxSeconds, true, false};
constexpr Bound<uint64_t> kSeedRange{0, std::numeric_limits<uint64_t>::max()};

// THE TABLE. One row per setting: key (JSON scene "render" block, stats record), CLI flag, help
// (--help appends the default), accessor of the field in RunSettings, range (a named constant
// of the settings type that owns the field). See settings.h for how to add an option.
const std::vector<Row>& table() {
  static const std::vector<Row> rows = {
      choice_row("method", "--method",
                 "metropolis (Metropolis iteration), shooting (plain stochastic shooting) or path (reference path "
                 "tracer)",
                 [](RunSettings & s) -> auto& { return s.method; }, {"metropolis", "shooting", "path"}),
      number_row(
          "rays", "--rays", "Solver budget in transfer rays", [](RunSettings & s) -> auto& { return s.solver.rays; },
          SolverOptions::kRaysRange, "budget"),
      number_row(
          "time_seconds", "--time", "Solver (or path tracer) budget in seconds instead of rays (0: none)",
          [](RunSettings & s) -> auto& { return s.solver.time_seconds; }, kTimeBudget, "budget"),
      number_row(
          "seed", "--seed", "Random seed (results depend on seed and chain count only)",
          [](RunSettings & s) -> auto& { return s.seed; }, kSeedRange),
      number_row(
          "threads", "--threads", "Worker threads (0: all cores)", [](RunSettings & s) -> auto& { return s.threads; },
          SolverOptions::kThreadsRange),
      number_row(
          "spp", "--spp",
          fmt::format("Camera samples per pixel (default: the image pass by --image-noise, {} for --method "
                      "path, {} for --preview)",
                      kDefaultPathSpp, kDefaultPreviewSpp),
          [](RunSettings & s) -> auto& { return s.spp; }, ImagePassOptions::kSppRange),
      patches_row("patches", "--patches",
                  "auto: patches from the scene and the budget, refined where a pilot solve shows contrast "
                  "(solver/auto_patches.h); N: tessellate to about N patches; 0: the mesh's triangles as they are"),
      number_row(
          "width", "--width", "Image width in pixels", [](RunSettings & s) -> auto& { return s.width; },
          Camera::kSizeRange),
      number_row(
          "height", "--height", "Image height in pixels", [](RunSettings & s) -> auto& { return s.height; },
          Camera::kSizeRange),
      number_row(
          "fov", "--fov", "Vertical field of view in degrees", [](RunSettings & s) -> auto& { return s.fov; },
          Camera::kFovRange),
      number_row(
          "chains", "--chains", "Independent Metropolis chains",
          [](RunSettings & s) -> auto& { return s.solver.chains; }, SolverOptions::kChainsRange),
      number_row(
          "large_step_probability", "--large-step", "Metropolis large-step probability",
          [](RunSettings & s) -> auto& { return s.solver.large_step_probability; }, SolverOptions::kProbabilityRange),
      number_row(
          "step_size", "--step-size", "Edge of the small-step perturbation box",
          [](RunSettings & s) -> auto& { return s.solver.small_step_size; }, SolverOptions::kProbabilityRange),
      burn_in_row("burn_in", "--burn-in",
                  "Burn-in iterations whose averages are discarded: auto (from the scene's albedo and the budget, "
                  "docs/DESIGN.md §7.4) or a count (-1: the earlier spelling of auto)"),
      number_row(
          "connection_share", "--connection-share",
          "Share of the independent steps that connect a chosen receiver to a source (docs/DESIGN.md §6.5)",
          [](RunSettings & s) -> auto& { return s.solver.connection_share; }, SolverOptions::kShareRange),
      number_row(
          "gathering_share", "--gathering-share",
          "Share of the independent steps that gather from a chosen receiver (docs/DESIGN.md §6.5)",
          [](RunSettings & s) -> auto& { return s.solver.gathering_share; }, SolverOptions::kShareRange),
      number_row(
          "area_floor", "--area-floor",
          "Quantile of patch areas below which the Metropolis target falls with the area (0: off)",
          [](RunSettings & s) -> auto& { return s.solver.area_floor_quantile; }, SolverOptions::kShareRange),
      flag_row(
          "local_steps", "--no-local-steps",
          "Small steps may change the source patch (the paper's), instead of moving only within it",
          [](RunSettings & s) -> auto& { return s.solver.local_small_steps; }, false),
      flag_row(
          "stratified", "--no-stratified",
          "Independent Metropolis steps from the chains' pseudo-random numbers instead of a scrambled Sobol "
          "sequence per chain (docs/DESIGN.md §6.6)",
          [](RunSettings & s) -> auto& { return s.solver.stratified_independent_steps; }, false),
      flag_row(
          "large_step_mis", "--no-large-step-mis",
          "Deposit the paper's plain b F / I instead of combining large steps by MIS",
          [](RunSettings & s) -> auto& { return s.solver.large_step_mis; }, false),
      flag_row(
          "contacts", "--no-contacts",
          "Treat every patch as open: no detection of the parts buried under resting objects (for comparison)",
          [](RunSettings & s) -> auto& { return s.contacts.enabled; }, false),
      number_row(
          "gather", "--gather",
          "Final-gather rays per camera sample (stratified BRDF samples beside one emitter sample)",
          [](RunSettings & s) -> auto& { return s.image.gather_rays; }, ImagePassOptions::kGatherRaysRange),
      number_row(
          "gather_distance", "--gather-distance",
          "Gather rays shorter than this times the size (sqrt area) of the patch they hit bounce on instead "
          "of reading the solution",
          [](RunSettings & s) -> auto& { return s.image.gather_short_factor; }, ImagePassOptions::kGatherDistanceRange),
      number_row(
          "gather_guide", "--gather-guide",
          "Share of the gather rays drawn from a directional guide learnt from the patch solution, combined "
          "with BRDF sampling by MIS (0: BRDF sampling only; docs/DESIGN.md §8.9)",
          [](RunSettings & s) -> auto& { return s.image.guide.fraction; }, GatherGuideOptions::kFractionRange),
      number_row(
          "gather_guide_rays", "--gather-guide-rays",
          "Rays per cell with which the gather guide learns the solution's directional light",
          [](RunSettings & s) -> auto& { return s.image.guide.rays_per_cell; }, GatherGuideOptions::kRaysRange),
      number_row(
          "gather_guide_grid", "--gather-guide-grid",
          "Gather-guide cells along the largest extent of the visible surfaces (each also split by the "
          "normal's dominant axis)",
          [](RunSettings & s) -> auto& { return s.image.guide.grid; }, GatherGuideOptions::kGridRange),
      flag_row(
          "final_gather", "--no-gather",
          "Image pass without final gather: smooth Ld_ind + per-pixel glossy G-buffer term (--glossy-spp)",
          [](RunSettings & s) -> auto& { return s.image.gather; }, false),
      number_row(
          "image_noise", "--image-noise",
          "Without --spp: image passes of 4 spp until the relative pixel noise is below this",
          [](RunSettings & s) -> auto& { return s.image_noise; }, kImageNoiseRange, "image_budget"),
      number_row(
          "image_time", "--image-time", "Without --spp: image passes for this many seconds instead (0: none)",
          [](RunSettings & s) -> auto& { return s.image_time; }, kTimeBudget, "image_budget"),
      number_row(
          "max_spp", "--max-spp", "Without --spp: at most this many camera samples per pixel",
          [](RunSettings & s) -> auto& { return s.max_spp; }, ImagePassOptions::kSppRange),
      number_row(
          "direct_samples", "--direct-samples",
          "With --no-gather: emitter + BRDF sample pairs (MIS) per camera sample for the direct light",
          [](RunSettings & s) -> auto& { return s.image.direct_samples; }, ImagePassOptions::kDirectSamplesRange),
      number_row(
          "glossy_spp", "--glossy-spp",
          "With --no-gather: representative snapshots per glossy side for the per-pixel glossy indirect term (0: none)",
          [](RunSettings & s) -> auto& { return s.image.glossy_spp; }, ImagePassOptions::kGlossySppRange),
      number_row(
          "sky_rotate", "--sky-rotate",
          "Turn the sky (a --sky image) about +Y by this many degrees, counter-clockwise seen from above",
          [](RunSettings & s) -> auto& { return s.sky_rotate; }, kSkyRotateRange),
      number_row(
          "sky_scale", "--sky-scale", "Multiply the sky's radiance (a --sky image or R,G,B) by this",
          [](RunSettings & s) -> auto& { return s.sky_scale; }, kSkyScaleRange),
      text_row(
          "sun", "--sun",
          "A sun DX,DY,DZ,R,G,B[,DEG]: direction toward it, its irradiance on a surface facing it (W/m^2, "
          "as Blender's and glTF's sun strength), angular diameter in degrees (default 0.53)",
          [](RunSettings & s) -> auto& { return s.sun; }),
      text_row(
          "portal", "--portal",
          "Sky portals: X,Y,Z of four corners in order around each opening the sky lights the interior "
          "through (12 numbers per portal, several portals one after another); the solver's sky rays start "
          "through them, and the portals are taken as the only openings to the sky (see --portal-fallback)",
          [](RunSettings & s) -> auto& { return s.portal; }),
      number_row(
          "portal_fallback", "--portal-fallback",
          "With --portal: the share of the sky's solver rays still shot from the whole sky (0: the "
          "portals are the only openings; > 0 also lights what the sky reaches elsewhere)",
          [](RunSettings & s) -> auto& { return s.portal_fallback; }, kPortalFallbackRange),
      flag_row(
          "denoise", "--denoise",
          "Filter the image with an edge-aware denoiser guided by the albedo, normal and depth and the "
          "film's per-pixel variance before writing it (biased; --aov noisy keeps the unbiased image)",
          [](RunSettings & s) -> auto& { return s.denoise; }, true),
      choice_row("denoiser", "--denoiser",
                 "The --denoise method: atrous (built in) or oidn (Intel Open Image Denoise, where the build found it)",
                 [](RunSettings & s) -> auto& { return s.denoiser; }, {"atrous", "oidn"}),
  };
  return rows;
}

const Row* find_row(const std::string& key) {
  for (const Row& r : table())
    if (key == r.key) return &r;
  return nullptr;
}

}  // namespace

bool SettingsBinding::overrides(const std::string& key) const {
  if (given(key)) return true;
  const Row* row = find_row(key);
  if (!row || !row->group) return false;
  for (const Row& r : table())
    if (r.group && std::string(r.group) == row->group && given(r.key)) return true;
  return false;
}

SettingsBinding bind_settings(CLI::App& app, RunSettings& settings, const std::vector<BindSpec>& specs) {
  SettingsBinding binding;
  for (const BindSpec& spec : specs) {
    const Row* row = find_row(spec.key);
    if (!row) throw std::logic_error("bind_settings: no setting '" + spec.key + "' in the table");
    CLI::Option* o =
        row->add(app, settings, spec.flag.empty() ? row->flag : spec.flag, spec.help.empty() ? row->help : spec.help);
    binding.add(spec.key, o);
  }
  // spp's default depends on the method: its help says so instead of showing the 0 it holds.
  if (CLI::Option* spp = binding.option("spp"); spp && settings.spp == 0) spp->default_str("");
  return binding;
}

void apply_scene_settings(RunSettings& settings, const SceneSettings& scene, const SettingsBinding& cli) {
  if (!scene.values.is_object()) fail("{}: key 'render': expected an object", scene.file);
  for (const auto& [key, value] : scene.values.items()) {
    const Row* row = find_row(key);
    if (!row) {
      log::warn("{}: unknown key 'render.{}' (ignored; known: {})", scene.file, key, fmt::join(settings_keys(), ", "));
      continue;
    }
    if (cli.overrides(key)) continue;
    row->from_json(settings, value, scene.file);
  }
}

void apply_settings(RunSettings& settings, const nlohmann::json& values, const std::string& where,
                    SettingsBinding& binding) {
  if (!values.is_object()) fail("{}: settings: expected an object", where);
  for (const auto& [key, value] : values.items()) {
    const Row* row = find_row(key);
    if (!row) fail("{}: unknown setting '{}' (known: {})", where, key, fmt::join(settings_keys(), ", "));
    row->from_json(settings, value, where);
    binding.mark_given(key);
  }
}

std::vector<SettingInfo> settings_info() {
  const RunSettings defaults;
  std::vector<SettingInfo> info;
  for (const Row& r : table()) info.push_back({r.key, r.flag, r.help, r.to_json(defaults)});
  return info;
}

nlohmann::json settings_to_json(const RunSettings& settings) {
  json j = json::object();
  for (const Row& r : table()) j[r.key] = r.to_json(settings);
  return j;
}

std::vector<std::string> settings_keys() {
  std::vector<std::string> keys;
  for (const Row& r : table()) keys.push_back(r.key);
  return keys;
}

// Which command takes which settings.
const std::vector<BindSpec> kRenderKeys = {{"method"},
                                           {"rays"},
                                           {"time_seconds"},
                                           {"seed"},
                                           {"threads"},
                                           {"spp"},
                                           {"patches"},
                                           {"width"},
                                           {"height"},
                                           {"fov"},
                                           {"chains"},
                                           {"large_step_probability"},
                                           {"step_size"},
                                           {"burn_in"},
                                           {"large_step_mis"},
                                           {"connection_share"},
                                           {"gathering_share"},
                                           {"area_floor"},
                                           {"local_steps"},
                                           {"stratified"},
                                           {"contacts"},
                                           {"gather"},
                                           {"gather_distance"},
                                           {"gather_guide"},
                                           {"gather_guide_rays"},
                                           {"gather_guide_grid"},
                                           {"final_gather"},
                                           {"image_noise"},
                                           {"image_time"},
                                           {"max_spp"},
                                           {"direct_samples"},
                                           {"glossy_spp"},
                                           {"sky_rotate"},
                                           {"sky_scale"},
                                           {"sun"},
                                           {"portal"},
                                           {"portal_fallback"},
                                           {"denoise"},
                                           {"denoiser"}};
const std::vector<BindSpec> kInfoKeys = {
    {"patches", "",
     "The patches to report on: auto (the default, as render: a pilot solve sizes them for --rays), "
     "about N, or 0 (the mesh as loaded)"},
    {"rays", "", "The solver budget --patches auto sizes the patches for"},
    {"seed"}};
const std::vector<BindSpec> kBenchSolverKeys = {{"rays", "", "Solver transfer rays per run"},
                                                {"seed"},
                                                {"patches"},
                                                {"threads", "", "Threads for the multi-threaded runs (0: all cores)"},
                                                {"chains"},
                                                {"large_step_probability"},
                                                {"step_size"},
                                                {"burn_in"},
                                                {"large_step_mis"},
                                                {"connection_share"},
                                                {"gathering_share"},
                                                {"area_floor"},
                                                {"local_steps"},
                                                {"stratified"}};
const std::vector<BindSpec> kBenchCompareKeys = {
    {"rays", "", "Equal-ray budget: solver transfer rays of the metropolis and shooting runs"},
    {"seed", "", "Random seed of the runs (the reference has its own)"},
    {"threads"},
    {"patches"},
    {"width"},
    {"height"},
    {"spp", "--image-spp",
     "Camera samples per pixel of the image pass in the equal-ray runs; the equal-time runs scale it so that the "
     "image pass takes --image-fraction of the budget"},
    {"gather"},
    {"gather_distance"},
    {"gather_guide"},
    {"gather_guide_rays"},
    {"gather_guide_grid"},
    {"final_gather", "", "Image pass of the solver methods without final gather"},
    {"direct_samples"},
    {"glossy_spp"},
    {"chains"},
    {"large_step_probability"},
    {"step_size"},
    {"burn_in"},
    {"large_step_mis"},
    {"connection_share"},
    {"gathering_share"},
    {"area_floor"},
    {"local_steps"},
    {"stratified"},
    {"contacts"}};

}  // namespace metrolux::cli
