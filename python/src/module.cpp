// The `metrolux` Python module (python/README in the repository's README, section "Python"):
// scenes, settings, solve, render and bake from Python with NumPy arrays in and out, over the
// library's own layers: loading is scene/load.h, the settings are the CLI's binding table
// (cli/settings.h), a render or a solve is the render command's phases (cli/render_run.h), the
// bake is io/bake.h, images are image/image.h and image/compare.h. Nothing here re-implements
// what those do; this file only converts arguments and results.
#include "call.h"
#include "convert.h"

#include "metrolux/cli/common.h"
#include "metrolux/cli/light_options.h"
#include "metrolux/cli/render_run.h"
#include "metrolux/cli/scene_report.h"
#include "metrolux/cli/settings.h"
#include "metrolux/image/compare.h"
#include "metrolux/image/image.h"
#include "metrolux/io/bake.h"
#include "metrolux/io/stats.h"
#include "metrolux/scene/json_scene.h"
#include "metrolux/scene/load.h"
#include "metrolux/util/timer.h"
#include "metrolux/util/version.h"

#include <fmt/ranges.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

namespace metrolux::python {
namespace {

using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Scene

// A loaded (or array-made) scene and the settings given with it (metrolux.load(path, **settings)),
// which later solve/render calls apply below their own keyword settings.
struct PyScene {
  Scene scene;
  std::string spec;                // the path or built-in name (the stats record's "scene")
  json settings = json::object();  // checked keyword settings of load()
};

// "--sky" / "--light" text from a Python value: a string as the CLI takes it, or a number or a
// sequence of numbers (written shortest round-trip, so the CLI given the same numbers reads the
// same floats).
std::string light_text(py::handle value, const std::string& what) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  std::vector<double> numbers;
  try {
    if (py::isinstance<py::iterable>(value)) {
      for (py::handle item : value) numbers.push_back(item.cast<double>());
    } else {
      numbers.push_back(value.cast<double>());
    }
  } catch (const py::cast_error&) {
    throw py::value_error(fmt::format("{}: expected numbers or a string of comma-separated numbers", what));
  }
  return fmt::format("{}", fmt::join(numbers, ","));
}

void apply_lights(Scene& scene, const py::object& sky, const py::object& lights) {
  std::vector<std::string> light_texts;
  if (py::isinstance<py::str>(lights))
    light_texts.push_back(lights.cast<std::string>());
  else if (!lights.is_none())
    for (py::handle light : lights) light_texts.push_back(light_text(light, "lights"));
  try {
    cli::apply_light_options(scene, sky.is_none() ? std::string() : light_text(sky, "sky"), light_texts);
  } catch (const cli::UsageError& e) {
    throw py::value_error(e.what());
  }
}

// Checks keyword settings with the table (a ValueError naming the key) and returns them as JSON.
json checked_settings(const py::kwargs& kwargs, const std::string& where) {
  CallerSettings check;
  json values = kwargs_json(kwargs);
  add_settings(check, values, where);
  return values;
}

std::shared_ptr<PyScene> py_load(const py::object& path, const py::object& sky, const py::object& lights, bool verbose,
                                 const py::kwargs& kwargs) {
  auto s = std::make_shared<PyScene>();
  s->spec = path_string(path);
  s->settings = checked_settings(kwargs, "metrolux.load");
  CallContext context;
  context.verbose = verbose;
  run_call(context, [&] { s->scene = load_scene(s->spec); });
  apply_lights(s->scene, sky, lights);
  return s;
}

// The scene of a call's first argument: a Scene (copied: a solve consumes its scene) or a path /
// built-in name loaded now; then the call's sky and lights.
// `load_seconds` receives the loading time (0 for a Scene).
PyScene scene_argument(const py::object& scene_or_path, const py::object& sky, const py::object& lights, bool verbose,
                       double& load_seconds) {
  PyScene s;
  load_seconds = 0;
  if (py::isinstance<PyScene>(scene_or_path)) {
    s = scene_or_path.cast<const PyScene&>();
  } else {
    s.spec = path_string(scene_or_path);
    CallContext context;
    context.verbose = verbose;
    const auto t0 = SteadyClock::now();
    run_call(context, [&] { s.scene = load_scene(s.spec); });
    load_seconds = seconds_since(t0);
  }
  apply_lights(s.scene, sky, lights);
  return s;
}

template <typename T, int Flags = py::array::c_style | py::array::forcecast>
py::array_t<T, Flags> array_of(const py::handle& h, const char* what) {
  auto a = py::array_t<T, Flags>::ensure(h);
  if (!a) throw py::value_error(fmt::format("{}: expected an array of numbers", what));
  return a;
}

std::shared_ptr<PyScene> from_arrays(const py::object& vertices, const py::object& triangles,
                                     const py::object& material_ids, const py::list& materials, const py::object& uvs,
                                     const std::string& name) {
  auto v = array_of<double>(vertices, "vertices");
  auto t = array_of<long long>(triangles, "triangles");
  auto m = array_of<long long>(material_ids, "material_ids");
  if (v.ndim() != 2 || v.shape(1) != 3) throw py::value_error("vertices: expected shape (N, 3)");
  if (t.ndim() != 2 || t.shape(1) != 3) throw py::value_error("triangles: expected shape (M, 3)");
  if (m.ndim() != 1 || m.shape(0) != t.shape(0))
    throw py::value_error(fmt::format("material_ids: expected shape ({},), one per triangle", t.shape(0)));
  if (materials.empty()) throw py::value_error("materials: at least one material is needed");
  auto s = std::make_shared<PyScene>();
  s->spec = name;
  Scene& scene = s->scene;
  scene.name = name;
  const auto vv = v.unchecked<2>();
  for (py::ssize_t i = 0; i < v.shape(0); ++i) {
    const Vec3 p{static_cast<float>(vv(i, 0)), static_cast<float>(vv(i, 1)), static_cast<float>(vv(i, 2))};
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw py::value_error(fmt::format("vertices[{}]: not a finite float position", i));
    scene.mesh.positions.push_back(p);
  }
  if (!uvs.is_none()) {  // one (u, v) per vertex (geometry/mesh.h TriangleMesh::uvs)
    auto u = array_of<double>(uvs, "uvs");
    if (u.ndim() != 2 || u.shape(0) != v.shape(0) || u.shape(1) != 2)
      throw py::value_error(fmt::format("uvs: expected shape ({}, 2), one per vertex", v.shape(0)));
    const auto uu = u.unchecked<2>();
    for (py::ssize_t i = 0; i < u.shape(0); ++i) {
      const Vec2 uv{static_cast<float>(uu(i, 0)), static_cast<float>(uu(i, 1))};
      if (!std::isfinite(uv.x) || !std::isfinite(uv.y))
        throw py::value_error(fmt::format("uvs[{}]: not a finite float pair", i));
      scene.mesh.uvs.push_back(uv);
    }
  }
  const auto tt = t.unchecked<2>();
  const auto mm = m.unchecked<1>();
  for (py::ssize_t i = 0; i < t.shape(0); ++i) {
    std::array<uint32_t, 3> tri{};
    for (int c = 0; c < 3; ++c) {
      const long long k = tt(i, c);
      if (k < 0 || k >= v.shape(0))
        throw py::value_error(
            fmt::format("triangles[{}]: vertex index {} out of range ({} vertices)", i, k, v.shape(0)));
      tri[static_cast<size_t>(c)] = static_cast<uint32_t>(k);
    }
    scene.mesh.triangles.push_back(tri);
    const long long id = mm(i);
    if (id < 0 || id >= static_cast<long long>(materials.size()))
      throw py::value_error(fmt::format("material_ids[{}]: {} out of range ({} materials)", i, id, materials.size()));
    scene.mesh.material_ids.push_back(static_cast<uint32_t>(id));
  }
  std::vector<json> material_json;
  for (size_t i = 0; i < materials.size(); ++i) {
    const std::string where = fmt::format("materials[{}]", i);
    json o = to_json(materials[i], where);
    if (!o.is_object()) throw py::value_error(where + ": expected a dict of material keys (kd, ks, exponent, Le, ...)");
    material_json.push_back(std::move(o));
  }
  CallContext context;
  run_call(context, [&] {
    try {
      for (size_t i = 0; i < material_json.size(); ++i) {
        const std::string where = fmt::format("materials[{}]", i);
        json& o = material_json[i];
        Material mat;
        if (o.contains("name")) {
          if (!o["name"].is_string()) fail("{}.name: expected a string", where);
          mat.name = o["name"].get<std::string>();
          o.erase("name");
        }
        apply_material_json(mat, o, name, where);
        scene.materials.push_back(mat);
      }
      finish_scene(scene, name);
    } catch (const Error& e) {
      throw py::value_error(e.what());
    }
  });
  return s;
}

py::dict scene_info(const PyScene& s, const py::object& patches, const py::object& rays) {
  CallerSettings cs;  // as `metrolux info`: patches auto (a pilot solve for `rays`), N or 0
  if (!patches.is_none()) add_settings(cs, json{{"patches", to_json(patches, "patches")}}, "Scene.info");
  if (!rays.is_none()) add_settings(cs, json{{"rays", to_json(rays, "rays")}}, "Scene.info");
  json report;
  CallContext context;
  run_call(context, [&] {
    cli::RunSettings e = cs.settings;
    cli::apply_scene_settings(e, s.scene.settings, cs.binding);
    report = cli::scene_report_json(cli::describe_scene(s.scene, e), s.spec);
  });
  return to_python(report);
}

template <typename T>
py::array_t<T> new_array(std::vector<py::ssize_t> shape) {
  return py::array_t<T>(shape);
}

// ---------------------------------------------------------------------------------------------
// Render and solve

// The arguments every long call takes besides its settings.
struct CallOptions {
  py::object progress = py::none();
  bool verbose = false;
};

// The request of a render or solve: the load settings, then the call's (both marked given).
cli::RenderRequest make_request(const PyScene& s, const json& call_settings, const std::string& where,
                                CallerSettings& caller) {
  add_settings(caller, s.settings, where);
  add_settings(caller, call_settings, where);
  cli::RenderRequest r;
  r.scene = s.spec;
  r.settings = caller.settings;
  r.binding = caller.binding;
  return r;
}

std::vector<float> vec3_argument(const py::object& value, const char* what) {
  if (value.is_none()) return {};
  std::vector<float> v;
  try {
    for (py::handle item : value) v.push_back(item.cast<float>());
  } catch (const std::exception&) {
    throw py::value_error(fmt::format("{}: expected three numbers x, y, z", what));
  }
  if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
    throw py::value_error(fmt::format("{}: expected three finite numbers x, y, z", what));
  return v;
}

std::vector<std::string> aov_argument(const py::object& aovs) {
  std::vector<std::string> out;
  if (aovs.is_none()) return out;
  if (py::isinstance<py::str>(aovs)) throw py::value_error("aovs: expected a list of names, e.g. ['albedo', 'normal']");
  for (py::handle a : aovs) {
    const std::string name = py::str(a).cast<std::string>();
    if (std::find(cli::kAovNames.begin(), cli::kAovNames.end(), name) == cli::kAovNames.end())
      throw py::value_error(fmt::format("aovs: unknown '{}' (expected {})", name, fmt::join(cli::kAovNames, ", ")));
    if (std::find(out.begin(), out.end(), name) != out.end())
      throw py::value_error(fmt::format("aovs: '{}' given twice", name));
    out.push_back(name);
  }
  return out;
}

// Runs the render command's phases on `s` as `request` says, in a released call. `start`: when
// the call began (a time budget counts from there, the scene's loading included, as the CLI's).
cli::RenderResult run_job(const PyScene& s, cli::RenderRequest& request, CallOptions& options,
                          SteadyClock::time_point start, double load_seconds) {
  CallContext context;
  context.callback = options.progress;
  context.verbose = options.verbose;
  request.progress = context.progress_options();
  request.observer = context.observer();
  request.cancel = &context.cancel;
  cli::RenderResult result;
  run_call(context, [&] { result = cli::run_render_job(request, s.scene, start, load_seconds); });
  return result;
}

py::object image_result(const Image& image, const std::vector<ImageLayer>& layers, const RunRecord* record,
                        bool want_dict) {
  if (!want_dict) return image_array(image);
  py::dict d;
  d["image"] = image_array(image);
  for (const ImageLayer& layer : layers) d[py::str(layer.name)] = image_array(layer.image);
  if (record) d["stats"] = to_python(run_to_json(*record));
  return d;
}

py::object py_render(const py::object& scene_or_path, const py::object& aovs, const py::object& eye,
                     const py::object& target, const py::object& up, bool preview, bool stats, const py::object& sky,
                     const py::object& lights, const py::object& progress, bool verbose, const py::kwargs& kwargs) {
  const auto start = SteadyClock::now();
  const json call_settings = kwargs_json(kwargs);
  CallerSettings check;
  add_settings(check, call_settings, "metrolux.render");  // bad keys before a long load
  const std::vector<std::string> aov_names = aov_argument(aovs);
  double load_seconds = 0;
  PyScene s = scene_argument(scene_or_path, sky, lights, verbose, load_seconds);
  CallerSettings caller;
  cli::RenderRequest request = make_request(s, call_settings, "metrolux.render", caller);
  request.eye = vec3_argument(eye, "eye");
  request.target = vec3_argument(target, "target");
  request.up = vec3_argument(up, "up");
  request.preview = preview;
  request.aovs = aov_names;
  CallOptions options{progress, verbose};
  cli::RenderResult result = run_job(s, request, options, start, load_seconds);
  return image_result(result.image, result.layers, stats ? &result.record : nullptr, !aov_names.empty() || stats);
}

// A solve's result: the world, the solution and the record, kept together (the state refers to
// the world).
struct Solution {
  std::shared_ptr<cli::RenderResult> result;
  cli::RenderRequest request;  // the solve's (settings and binding as the caller gave them)

  const World& world() const { return *result->world; }
  const RadianceState& state() const { return *result->state; }
};

Solution py_solve(const py::object& scene_or_path, const py::object& eye, const py::object& target,
                  const py::object& up, const py::object& sky, const py::object& lights, const py::object& progress,
                  bool verbose, const py::kwargs& kwargs) {
  const auto start = SteadyClock::now();
  const json call_settings = kwargs_json(kwargs);
  CallerSettings check;
  add_settings(check, call_settings, "metrolux.solve");
  double load_seconds = 0;
  PyScene s = scene_argument(scene_or_path, sky, lights, verbose, load_seconds);
  CallerSettings caller;
  cli::RenderRequest request = make_request(s, call_settings, "metrolux.solve", caller);
  {
    cli::RunSettings e = request.settings;
    cli::apply_scene_settings(e, s.scene.settings, request.binding);
    if (e.path())
      throw py::value_error(
          "metrolux.solve: method 'path' has no patch solution (use metrolux.render for the path "
          "tracer)");
  }
  request.eye = vec3_argument(eye, "eye");
  request.target = vec3_argument(target, "target");
  request.up = vec3_argument(up, "up");
  request.no_image = true;
  CallOptions options{progress, verbose};
  Solution sol;
  sol.result = std::make_shared<cli::RenderResult>(run_job(s, request, options, start, load_seconds));
  request.progress = {};
  request.observer = nullptr;
  request.cancel = nullptr;
  sol.request = std::move(request);
  return sol;
}

py::object solution_render(const Solution& sol, const py::object& camera, const py::object& aovs, bool preview,
                           const py::object& progress, bool verbose, const py::kwargs& kwargs) {
  const json call_settings = kwargs_json(kwargs);
  CallerSettings caller;
  caller.settings = sol.request.settings;
  caller.binding = sol.request.binding;
  add_settings(caller, call_settings, "Solution.render");
  cli::RenderRequest view;
  view.binding = caller.binding;
  if (!camera.is_none()) {
    if (!py::isinstance<py::dict>(camera))
      throw py::value_error("camera: expected a dict with eye, target and/or up (as Solution.camera gives)");
    const py::dict c = camera.cast<py::dict>();
    for (auto [k, v] : c) {
      const std::string key = py::str(k).cast<std::string>();
      if (key == "eye")
        view.eye = vec3_argument(py::reinterpret_borrow<py::object>(v), "camera.eye");
      else if (key == "target")
        view.target = vec3_argument(py::reinterpret_borrow<py::object>(v), "camera.target");
      else if (key == "up")
        view.up = vec3_argument(py::reinterpret_borrow<py::object>(v), "camera.up");
      else if (key == "width" || key == "height" || key == "fov")
        add_settings(caller, json{{key, to_json(v, key)}}, "Solution.render: camera");
      else if (key != "from_scene")
        throw py::value_error(
            fmt::format("camera: unknown key '{}' (expected eye, target, up, width, height, fov)", key));
    }
    view.binding = caller.binding;
  }
  cli::RunSettings e = caller.settings;
  cli::apply_scene_settings(e, sol.world().scene().settings, caller.binding);
  const Camera cam = cli::aim_camera(
      sol.result->camera, view, e, [&](const char* key) { return caller.binding.given(key); }, sol.request.scene);
  const std::vector<std::string> aov_names = aov_argument(aovs);
  CallContext context;
  context.callback = progress;
  context.verbose = verbose;
  cli::SolutionImage img;
  run_call(context, [&] {
    img = cli::render_solution(sol.world(), sol.state(), cam, e, preview, aov_names, context.progress_options(),
                               context.observer(), &context.cancel);
  });
  return image_result(img.image, img.layers, nullptr, !aov_names.empty());
}

py::dict solution_camera(const Solution& sol) {
  const Camera& c = sol.result->camera;
  py::dict d;
  d["eye"] = py::make_tuple(c.eye.x, c.eye.y, c.eye.z);
  d["target"] = py::make_tuple(c.target.x, c.target.y, c.target.z);
  d["up"] = py::make_tuple(c.up.x, c.up.y, c.up.z);
  d["fov"] = c.fov_y_deg;
  d["width"] = c.width;
  d["height"] = c.height;
  return d;
}

py::dict patch_radiance(const Solution& sol) {
  const World& world = sol.world();
  const size_t n = world.patch_count();
  std::vector<Rgb> front, back;
  sol.state().main_radiance_by_side(front, back);
  auto radiance = new_array<float>({static_cast<py::ssize_t>(n), 2, 3});
  auto positions = new_array<float>({static_cast<py::ssize_t>(n), 3});
  auto normals = new_array<float>({static_cast<py::ssize_t>(n), 3});
  auto areas = new_array<float>({static_cast<py::ssize_t>(n)});
  auto ids = new_array<uint32_t>({static_cast<py::ssize_t>(n)});
  auto r = radiance.mutable_unchecked<3>();
  auto p = positions.mutable_unchecked<2>();
  auto nn = normals.mutable_unchecked<2>();
  auto a = areas.mutable_unchecked<1>();
  auto m = ids.mutable_unchecked<1>();
  for (size_t i = 0; i < n; ++i) {
    const auto k = static_cast<py::ssize_t>(i);
    const Rgb sides[2] = {front[i], back[i]};
    for (int side = 0; side < 2; ++side) {
      r(k, side, 0) = sides[side].r;
      r(k, side, 1) = sides[side].g;
      r(k, side, 2) = sides[side].b;
    }
    const Vec3 c = world.mesh().centroid(i);
    const Vec3& nv = world.patch_normal(i);
    p(k, 0) = c.x, p(k, 1) = c.y, p(k, 2) = c.z;
    nn(k, 0) = nv.x, nn(k, 1) = nv.y, nn(k, 2) = nv.z;
    a(k) = world.patch_area(i);
    m(k) = world.material_id(i);
  }
  py::dict d;
  d["radiance"] = radiance;
  d["positions"] = positions;
  d["normals"] = normals;
  d["areas"] = areas;
  d["material_ids"] = ids;
  return d;
}

py::dict vertex_radiance(const Solution& sol, float exposure) {
  if (!cli::kExposureRange.contains(exposure))
    throw py::value_error(fmt::format("exposure: must be in {} (got {})", cli::kExposureRange.text(), exposure));
  BakeOptions bo;
  bo.exposure_stops = exposure;
  const BakeMesh bake = make_bake_mesh(sol.state(), bo);
  const auto nv = static_cast<py::ssize_t>(bake.vertex_count());
  const auto nt = static_cast<py::ssize_t>(bake.triangle_count());
  auto positions = new_array<float>({nv, 3});
  auto normals = new_array<float>({nv, 3});
  auto radiance = new_array<float>({nv, 3});
  auto colors = new_array<float>({nv, 3});
  auto triangles = new_array<uint32_t>({nt, 3});
  auto ids = new_array<uint32_t>({nt});
  float* pp = positions.mutable_data();
  float* np = normals.mutable_data();
  float* rp = radiance.mutable_data();
  float* cp = colors.mutable_data();
  uint32_t* tp = triangles.mutable_data();
  uint32_t* ip = ids.mutable_data();
  uint32_t base = 0;
  for (const BakeGroup& g : bake.groups) {
    for (size_t i = 0; i < g.positions.size(); ++i) {
      *pp++ = g.positions[i].x, *pp++ = g.positions[i].y, *pp++ = g.positions[i].z;
      *np++ = g.normals[i].x, *np++ = g.normals[i].y, *np++ = g.normals[i].z;
      *rp++ = g.radiance[i].r, *rp++ = g.radiance[i].g, *rp++ = g.radiance[i].b;
      *cp++ = g.colors[i].r, *cp++ = g.colors[i].g, *cp++ = g.colors[i].b;
    }
    for (const auto& t : g.triangles) {
      *tp++ = base + t[0], *tp++ = base + t[1], *tp++ = base + t[2];
      *ip++ = g.material_id;
    }
    base += static_cast<uint32_t>(g.positions.size());
  }
  py::dict d;
  d["positions"] = positions;
  d["normals"] = normals;
  d["radiance"] = radiance;
  d["colors"] = colors;
  d["triangles"] = triangles;
  d["material_ids"] = ids;
  return d;
}

void solution_bake(const Solution& sol, const py::object& path, float exposure, float scale, bool verbose) {
  const std::string out = path_string(path);
  if (!cli::kExposureRange.contains(exposure))
    throw py::value_error(fmt::format("exposure: must be in {} (got {})", cli::kExposureRange.text(), exposure));
  if (!cli::kScaleRange.contains(scale))
    throw py::value_error(fmt::format("scale: must be in {} (got {})", cli::kScaleRange.text(), scale));
  try {
    bake_format_of(out);
  } catch (const Error& e) {
    throw py::value_error(e.what());
  }
  CallContext context;
  context.verbose = verbose;
  run_call(context, [&] { cli::write_solution_bake(sol.state(), out, exposure, scale); });
}

// ---------------------------------------------------------------------------------------------
// Images

py::dict py_compare(const py::object& test, const py::object& reference, const py::object& rect) {
  auto image_of = [](const py::object& o, const char* what) {
    if (py::isinstance<py::str>(o) || py::hasattr(o, "__fspath__")) return read_image(path_string(o));
    return array_image(o, what);
  };
  const Image a = image_of(test, "test");
  const Image b = image_of(reference, "reference");
  std::optional<PixelRect> region;
  if (!rect.is_none()) {
    std::vector<int> v;
    for (py::handle h : rect) v.push_back(h.cast<int>());
    if (v.size() != 4) throw py::value_error("rect: expected x, y, width, height");
    if (v[2] <= 0 || v[3] <= 0)
      throw py::value_error(fmt::format("rect: width and height must be positive (got {}x{})", v[2], v[3]));
    region = PixelRect{v[0], v[1], v[2], v[3]};
  }
  ImageDiff d;
  try {
    d = compare_images(a, b, region);
  } catch (const Error& e) {
    throw py::value_error(e.what());
  }
  auto number = [](double v) -> py::object {
    return std::isfinite(v) ? py::object(py::float_(v)) : py::object(py::none());
  };
  auto rgb = [&](Rgb c) { return py::make_tuple(number(c.r), number(c.g), number(c.b)); };
  py::dict out;
  out["width"] = a.width;
  out["height"] = a.height;
  out["pixels"] = d.pixels;
  out["rmse"] = number(d.rmse);
  out["rel_mse"] = number(d.rel_mse);
  out["mae"] = number(d.mae);
  out["mean_test"] = rgb(d.mean_a);
  out["mean_reference"] = rgb(d.mean_b);
  out["nonfinite"] = d.nonfinite;
  return out;
}

void write_image_py(const py::object& path, const py::object& image, float exposure, bool tonemap,
                    const py::object& layers) {
  const std::string out = path_string(path);
  const std::string ext = lower_extension(out);
  if (ext != ".exr" && ext != ".pfm" && ext != ".png")
    throw py::value_error(fmt::format("{}: unknown image extension '{}' (expected .exr, .pfm or .png)", out, ext));
  if (!cli::kExposureRange.contains(exposure))
    throw py::value_error(fmt::format("exposure: must be in {} (got {})", cli::kExposureRange.text(), exposure));
  const Image img = array_image(image, "image");
  std::vector<ImageLayer> extra;
  if (!layers.is_none())
    for (auto [k, v] : layers.cast<py::dict>()) {
      const std::string name = py::str(k).cast<std::string>();
      extra.push_back({name, array_image(py::reinterpret_borrow<py::object>(v), "layers['" + name + "']")});
    }
  PngOptions png;
  png.exposure = exposure;
  png.tonemap = tonemap;
  write_image(img, out, png, {{"software", std::string("metrolux ") + kVersion}}, extra);
}

py::list settings_table() {
  py::list rows;
  for (const cli::SettingInfo& s : cli::settings_info()) {
    py::dict d;
    d["key"] = s.key;
    d["flag"] = s.flag;
    d["help"] = s.help;
    d["default"] = to_python(s.default_value);
    rows.append(d);
  }
  return rows;
}

// The module's parts, each a function (PYBIND11_MODULE below calls them in order).
void bind_scene(py::module_& m) {
  py::class_<PyScene, std::shared_ptr<PyScene>>(m, "Scene", "A scene: its mesh, materials, camera and settings.")
      .def_static("from_arrays", &from_arrays, py::arg("vertices"), py::arg("triangles"), py::arg("material_ids"),
                  py::arg("materials"), py::arg("uvs") = py::none(), py::arg("name") = "arrays",
                  R"doc(A scene from NumPy arrays.

vertices: (N, 3) positions; triangles: (M, 3) vertex indices (counter-clockwise: the front side,
which one-sided emission leaves); material_ids: (M,) indices into `materials`, a list of dicts with
the JSON scene's material keys ("name", "kd", "ks", "exponent", "Le", "two_sided_emission"; colours
as a number or [r, g, b]). The mesh is cleaned as a loaded one is (degenerate triangles dropped)
and the materials' energy checked. uvs: optional (N, 2) texture coordinates, one per vertex. Raises ValueError naming
the array and index, or the material and key, that is wrong.)doc")
      .def("info", &scene_info, py::arg("patches") = py::none(), py::arg("rays") = py::none(),
           "What `metrolux info --json` says about the scene, as a dict (patches: \"auto\", the default, sizes "
           "them with render's pilot solve for `rays`; N: tessellate to about N; 0: the mesh as loaded).")
      .def_property_readonly("name", [](const PyScene& s) { return s.spec; })
      .def_property_readonly(
          "settings", [](const PyScene& s) { return to_python(s.settings); },
          "The keyword settings given to load() (applied below each call's own).")
      .def_property_readonly(
          "file_settings", [](const PyScene& s) { return to_python(s.scene.settings.values); },
          "The scene file's \"render\" block (applied below the caller's settings).")
      .def_property_readonly(
          "vertices",
          [](const PyScene& s) {
            auto a = new_array<float>({static_cast<py::ssize_t>(s.scene.mesh.vertex_count()), 3});
            if (s.scene.mesh.vertex_count())
              std::memcpy(a.mutable_data(), s.scene.mesh.positions.data(), s.scene.mesh.vertex_count() * sizeof(Vec3));
            return a;
          },
          "(N, 3) float32 positions (a copy)")
      .def_property_readonly(
          "uvs",
          [](const PyScene& s) -> py::object {
            const auto& uvs = s.scene.mesh.uvs;
            if (uvs.empty()) return py::none();
            auto a = new_array<float>({static_cast<py::ssize_t>(uvs.size()), 2});
            std::memcpy(a.mutable_data(), uvs.data(), uvs.size() * sizeof(Vec2));
            return a;
          },
          "(N, 2) float32 texture coordinates, one per vertex (a copy), or None")
      .def_property_readonly(
          "triangles",
          [](const PyScene& s) {
            auto a = new_array<uint32_t>({static_cast<py::ssize_t>(s.scene.mesh.triangle_count()), 3});
            if (s.scene.mesh.triangle_count())
              std::memcpy(a.mutable_data(), s.scene.mesh.triangles.data(),
                          s.scene.mesh.triangle_count() * 3 * sizeof(uint32_t));
            return a;
          },
          "(M, 3) uint32 vertex indices (a copy)")
      .def_property_readonly(
          "material_ids",
          [](const PyScene& s) {
            auto a = new_array<uint32_t>({static_cast<py::ssize_t>(s.scene.mesh.triangle_count())});
            if (s.scene.mesh.triangle_count())
              std::memcpy(a.mutable_data(), s.scene.mesh.material_ids.data(),
                          s.scene.mesh.triangle_count() * sizeof(uint32_t));
            return a;
          },
          "(M,) uint32 material index per triangle (a copy)")
      .def_property_readonly(
          "materials",
          [](const PyScene& s) {
            py::list out;
            for (const Material& mat : s.scene.materials) {
              py::dict d;
              d["name"] = mat.name;
              d["kd"] = py::make_tuple(mat.kd.r, mat.kd.g, mat.kd.b);
              d["ks"] = py::make_tuple(mat.ks.r, mat.ks.g, mat.ks.b);
              d["exponent"] = mat.exponent;
              d["Le"] = py::make_tuple(mat.Le.r, mat.Le.g, mat.Le.b);
              d["two_sided_emission"] = mat.two_sided_emission;
              out.append(d);
            }
            return out;
          },
          "The materials as dicts of the JSON scene's keys (from_arrays takes them back)")
      .def("__repr__", [](const PyScene& s) {
        return fmt::format("<metrolux.Scene '{}': {} triangles, {} materials>", s.spec, s.scene.mesh.triangle_count(),
                           s.scene.materials.size());
      });
}

void bind_solution(py::module_& m) {
  py::class_<Solution>(m, "Solution", "A solved scene: the patch solution of Metropolis iteration (or shooting).")
      .def_property_readonly(
          "stats", [](const Solution& s) { return to_python(run_to_json(s.result->record)); },
          "The --stats record of the solve, as a dict")
      .def_property_readonly(
          "settings", [](const Solution& s) { return to_python(cli::settings_to_json(s.result->settings)); },
          "The effective settings of the solve (defaults < scene file < load() < solve())")
      .def_property_readonly("camera", &solution_camera, "The camera of the solve (the scene's or the framing one)")
      .def_property_readonly("patch_count", [](const Solution& s) { return s.world().patch_count(); })
      .def_property_readonly("interrupted", [](const Solution& s) { return s.result->interrupted; })
      .def("patch_radiance", &patch_radiance,
           "Per patch: radiance (P, 2, 3) float32 Le + Ld of the front and back side, positions (P, 3) centroids, "
           "normals (P, 3) front-side unit normals, areas (P,), material_ids (P,).")
      .def("vertex_radiance", &vertex_radiance, py::arg("exposure") = 0.0f,
           "The bake's vertices (io/bake.h): positions, normals (of the vertex's side), radiance (HDR) and colors "
           "(clamp(radiance * 2^exposure, 0, 1)) (V, 3) float32; triangles (T, 3) and material_ids (T,): both sides "
           "of every patch, the back side's copy with reversed winding.")
      .def("bake", &solution_bake, py::arg("path"), py::arg("exposure") = 0.0f, py::arg("scale") = 1.0f,
           py::arg("verbose") = false,
           "Writes the bake (.glb, .gltf or .ply) as `metrolux render --bake` does: exposure in stops for the "
           "colours, scale in metres per scene unit. Atomic: a failed write leaves no partial file.")
      .def("render", &solution_render, py::arg("camera") = py::none(), py::kw_only(), py::arg("aovs") = py::none(),
           py::arg("preview") = false, py::arg("progress") = py::none(), py::arg("verbose") = false,
           R"doc(An image of this solution: the final gather (or the smooth pass, without the glossy
snapshots a solve feeds it), or the patch preview with preview=True. camera: a dict of eye, target,
up (and width, height, fov) over the solve's camera. Settings: the image pass's keys (spp,
image_noise, max_spp, gather, ...), over the solve's. Returns a float32 (H, W, 3) array, or a dict
with "image" and each AOV.)doc");
}

void bind_functions(py::module_& m) {
  m.def("load", &py_load, py::arg("path"), py::kw_only(), py::arg("sky") = py::none(), py::arg("lights") = py::none(),
        py::arg("verbose") = false,
        R"doc(Loads a scene: a built-in name (cornell, room, ...), a mesh file (.obj .ply .gltf .glb) or a
JSON scene (either dialect). sky: uniform environment radiance (a number, [r, g, b] or "r,g,b");
lights: quad emitters, each 12 numbers (corner, edge1, edge2, radiance) as for --light. Keyword
settings (keys of the settings table, metrolux.settings_table()) are kept with the scene and applied
below each solve/render call's own. Raises metrolux.Error naming the file, ValueError for a bad key.)doc");
  m.def("render", &py_render, py::arg("scene"), py::kw_only(), py::arg("aovs") = py::none(),
        py::arg("eye") = py::none(), py::arg("target") = py::none(), py::arg("up") = py::none(),
        py::arg("preview") = false, py::arg("stats") = false, py::arg("sky") = py::none(),
        py::arg("lights") = py::none(), py::arg("progress") = py::none(), py::arg("verbose") = false,
        R"doc(Renders a scene (a Scene, a path or a built-in name) exactly as `metrolux render` does: the same
settings and seed give the same image bit for bit. Keyword settings: the keys of the settings table
(method, rays, time_seconds, seed, spp, width, height, patches, ...). Returns a float32 (H, W, 3)
linear RGB array; with aovs=[...] or stats=True a dict with "image", each AOV and "stats" (the
--stats record). progress: callable(fraction, rays_per_second, noise, phase), called on this thread.
Ctrl-C stops the run and raises KeyboardInterrupt.)doc");
  m.def("solve", &py_solve, py::arg("scene"), py::kw_only(), py::arg("eye") = py::none(),
        py::arg("target") = py::none(), py::arg("up") = py::none(), py::arg("sky") = py::none(),
        py::arg("lights") = py::none(), py::arg("progress") = py::none(), py::arg("verbose") = false,
        R"doc(Solves a scene (Metropolis iteration or shooting; the patch tessellation, `patches`, as for render)
and returns a Solution: .stats, .patch_radiance(), .vertex_radiance(), .bake(path), .render(...).
The solution is the one `metrolux render --no-image --bake` bakes for the same settings and seed.)doc");
  m.def("compare", &py_compare, py::arg("test"), py::arg("reference"), py::arg("rect") = py::none(),
        "`metrolux compare` of two images (arrays (H, W, 3) or paths): a dict of rmse, rel_mse, mae, mean_test, "
        "mean_reference, pixels, nonfinite, width, height. rect: (x, y, width, height) to compare only that.");
  m.def(
      "read_image", [](const py::object& path) { return image_array(read_image(path_string(path))); }, py::arg("path"),
      "Reads .exr, .pfm (linear) or .png (sRGB, decoded to linear) as a float32 (H, W, 3) array.");
  m.def("write_image", &write_image_py, py::arg("path"), py::arg("image"), py::kw_only(), py::arg("exposure") = 0.0f,
        py::arg("tonemap") = false, py::arg("layers") = py::none(),
        "Writes a (H, W, 3) array by extension: .exr/.pfm linear, .png sRGB (exposure in stops, tonemap: "
        "Reinhard); layers: {name: array} (EXR layers, or sidecar files). Atomic.");
  m.def(
      "error_image",
      [](const py::object& test, const py::object& reference) {
        return image_array(error_image(array_image(test, "test"), array_image(reference, "reference")));
      },
      py::arg("test"), py::arg("reference"), "`compare --error-image`'s false-colour relative error map as an array.");
  m.def("settings_table", &settings_table,
        "The settings table: [{key, flag, help, default}], the keyword settings every call takes.");
}

}  // namespace
}  // namespace metrolux::python

PYBIND11_MODULE(_metrolux, m) {
  using namespace metrolux;
  using namespace metrolux::python;
  namespace py = pybind11;
  m.doc() = "Metrolux: global illumination by Metropolis iteration (the library under the `metrolux` package)";
  m.attr("__version__") = kVersion;

  py::register_exception<Error>(m, "Error", PyExc_RuntimeError);
  static py::object warning = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("metrolux.Warning", "A warning of the Metrolux library (a loader's, a scene's, ...)",
                                PyExc_UserWarning, nullptr));
  m.attr("Warning") = warning;
  set_warning_category(warning.ptr());
  // Registered after Error's translator, so tried first: a bad option is the caller's ValueError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cli::UsageError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  bind_scene(m);
  bind_solution(m);
  bind_functions(m);
}
