#pragma once
// One settings pipeline for every command. RunSettings gathers the settings types of the
// components (SolverOptions, ImagePassOptions, TessellationOptions, the camera's size and field
// of view); each owns its defaults, its limits (named constants) and its validate(). One binding
// table (settings.cpp) maps every setting to its key (the JSON scene's "render" block and the
// stats record), its CLI flag, help text and range; it feeds CLI11 (validators, defaults shown by
// --help), the scene-file settings, the stats record and the bench commands.
//
// Precedence, the same in every command: the settings types' defaults < the scene's settings
// (SceneSettings: a JSON scene's "render" block, a built-in scene's suggested tessellation) <
// the command line. Out-of-range values exit 2 from the command line (CLI11 validators, the
// message prints the limit) and 1 from a scene file (the message names the file and the key).
//
// HOW TO ADD AN OPTION: (1) add the field with its default to the component's settings type,
// its limit as a named constant there, and check it in that type's validate(); (2) add one row to
// the table in settings.cpp (key, flag, help, accessor, range); (3) name the key in the commands
// that take it (the bind_settings calls: kRenderKeys, ...) and document it in the README's
// "Options" section. Scene files, the stats record and --help follow from the row.
#include "metrolux/cli/common.h"
#include "metrolux/geometry/tessellate.h"
#include "metrolux/render/image_pass.h"
#include "metrolux/scene/scene.h"
#include "metrolux/solver/solver.h"
#include "metrolux/world/world.h"

#include <nlohmann/json.hpp>

#include <map>
#include <set>
#include <type_traits>
#include <string>
#include <vector>

namespace metrolux::cli {

// Samples per pixel when neither the command line nor the scene sets them.
inline constexpr int kDefaultImageSpp = ImagePassOptions::kDefaultSpp;  // the image pass with a
                                                                        // fixed count (bench compare)
// `render`'s image pass without --spp: passes of kImagePassSpp camera samples per pixel until
// the image's relative noise (render/film.h film_noise) is at most image_noise (default
// kDefaultImageNoise: 20 spp on the built-in cornell box, whose true noise the estimate reads
// within a few percent, no visible grain, a few seconds at 512x512 on 2 cores), or for
// image_time seconds; at most max_spp.
inline constexpr int kImagePassSpp = 4;
inline constexpr double kDefaultImageNoise = 0.05;
inline constexpr int kDefaultImageMaxSpp = 256;
inline constexpr Bound<double> kImageNoiseRange{0.0, 1.0, true, true};
inline constexpr int kDefaultPathSpp = 16;    // --method path
inline constexpr int kDefaultPreviewSpp = 1;  // --preview
inline constexpr Bound<float> kSkyRotateRange{-360.0f, 360.0f};
inline constexpr Bound<float> kSkyScaleRange{0.0f, 1e12f, true, false};
inline constexpr Bound<float> kPortalFallbackRange{0.0f, 1.0f, false, true};  // [0, 1): 0 is the default

struct RunSettings {
  std::string method = "metropolis";                     // metropolis | shooting | path
  uint64_t seed = 1;                                     // of every component
  int threads = 0;                                       // of every component; 0: all hardware threads
  int spp = 0;                                           // 0: not set, the method's default (kDefault*Spp)
  int width = Camera{}.width, height = Camera{}.height;  // used when the command line or the
  float fov = Camera{}.fov_y_deg;                        // scene's render block sets them, else the scene's camera
  SolverOptions solver;                                  // rays, time, chains, steps, burn-in, MIS (its method,
                                                         // seed and threads come from the fields above)
  ImagePassOptions image;                   // direct_samples, glossy_spp, gather (spp, seed, threads above)
  double image_noise = kDefaultImageNoise;  // the image-pass budget without spp (above)
  double image_time = 0;                    // > 0: that budget in seconds instead
  int max_spp = kDefaultImageMaxSpp;
  TessellationOptions tessellation;  // target_patches (when not auto_patches)
  // --patches auto (solver/auto_patches.h): the default of render, info (which runs the same pilot,
  // to report the patches render solves on) and bench compare; bench solver, which compares solvers
  // on fixed patches, defaults to false (the mesh as loaded).
  bool auto_patches = true;
  OpenAreaOptions contacts;  // enabled (buried regions at contacts, world/open_area.h)
  // The sky and the sun (cli/light_options.h apply_sky_settings; docs/DESIGN.md §2.6): the
  // sky's turn about +Y in degrees and its scale (a --sky image's or uniform radiance's), and
  // the sun "DX,DY,DZ,R,G,B[,DEG]" ("" none).
  float sky_rotate = 0, sky_scale = 1;
  std::string sun;
  // Sky portals (docs/DESIGN.md §2.9): "" none, or 12 numbers per quad (four corners in order
  // around it); the share of the sky's solver rays still shot from the whole enclosure.
  std::string portal;
  float portal_fallback = 0;
  bool denoise = false;             // filter the image before it is written (image/denoise.h)
  std::string denoiser = "atrous";  // the method: atrous, or oidn where the build found it

  bool path() const { return method == "path"; }
  int effective_spp(bool preview = false) const;
  SolverOptions solver_options() const;         // with method, seed, threads
  ImagePassOptions image_pass_options() const;  // with spp, seed, threads
  // `render`'s image pass when spp is not set: kImagePassSpp per pass, passes up to max_spp,
  // until image_noise (or for image_time seconds).
  void apply_image_budget(ImagePassOptions& o) const;
  WorldOptions world_options() const;  // contacts off for --method path (no patches)
};

// The CLI11 validator of a range: CLI::Range for closed signed-integer ranges, else the same
// check with open ends ("must be in (0, 1] (got 0)"); unsigned values refuse a minus sign
// (which would otherwise wrap around).
template <typename T>
CLI::Validator bound_validator(const Bound<T>& b) {
  if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
    if (!b.lo_open && !b.hi_open) return CLI::Range(b.lo, b.hi);
  }
  return CLI::Validator(
      [b](std::string& input) {
        T value{};
        if (std::is_unsigned_v<T> && input.find('-') != std::string::npos)
          return fmt::format("must be in {} (got {})", b.text(), input);
        if (!CLI::detail::lexical_cast(input, value)) return "'" + input + "' is not a number";
        if (!b.contains(value)) return fmt::format("must be in {} (got {})", b.text(), input);
        return std::string();
      },
      b.text());
}

// Which rows a command binds, optionally under another flag or help text.
struct BindSpec {
  std::string key;
  std::string flag = {};  // "" -> the row's flag
  std::string help = {};  // "" -> the row's help
};

// The options of one command after binding: which keys the command line gave.
class SettingsBinding {
 public:
  CLI::Option* option(const std::string& key) const;  // nullptr if the key is not bound
  bool given(const std::string& key) const;           // bound and given on the command line
  // True if the command line gave this key or another key of its group (rays and time form
  // the budget group: giving one ignores the scene's value of both).
  bool overrides(const std::string& key) const;
  void add(const std::string& key, CLI::Option* option) { options_[key] = option; }
  // Marks a key as given by the caller without a command line (the Python module's keyword
  // arguments, apply_settings): given() is then true for it.
  void mark_given(const std::string& key) { marked_.insert(key); }

 private:
  std::map<std::string, CLI::Option*> options_;
  std::set<std::string> marked_;
};

// Adds the rows named by `specs` to `app`, bound to the fields of `settings` (which must outlive
// the parse); --help shows the values `settings` holds as the defaults. Throws std::logic_error
// for a key not in the table.
SettingsBinding bind_settings(CLI::App& app, RunSettings& settings, const std::vector<BindSpec>& specs);

// Applies the scene's settings to every key the command line did not override. Throws
// metrolux::Error "<file>: key 'render.<key>': ..." for a wrong type or an out-of-range value;
// warns about keys not in the table.
void apply_scene_settings(RunSettings& settings, const SceneSettings& scene, const SettingsBinding& cli);

// Applies `values` (an object of table keys, as a scene's "render" block holds them) to
// `settings`, checked as scene-file values are, and marks each key given in `binding` (so that it
// wins over a scene's value). Unlike apply_scene_settings, an unknown key is an error. Throws
// metrolux::Error "<where>: key 'render.<key>': ..." (or "<where>: unknown setting '<key>'
// (known: ...)"). The Python module's keyword settings go through this.
void apply_settings(RunSettings& settings, const nlohmann::json& values, const std::string& where,
                    SettingsBinding& binding);

// One row of the table as documentation: key, CLI flag, help, and the default (the value a
// default-constructed RunSettings holds, as settings_to_json writes it).
struct SettingInfo {
  std::string key, flag, help;
  nlohmann::json default_value;
};
std::vector<SettingInfo> settings_info();

// The settings as the stats record and bench reports write them, one entry per table key.
nlohmann::json settings_to_json(const RunSettings& settings);
// Every key of the table, in table order.
std::vector<std::string> settings_keys();

// The keys the commands bind: render, info, bench solver, bench compare.
extern const std::vector<BindSpec> kRenderKeys, kInfoKeys, kBenchSolverKeys, kBenchCompareKeys;

}  // namespace metrolux::cli
