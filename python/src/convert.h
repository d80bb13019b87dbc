#pragma once
// Conversions between Python objects and the library's types for the `metrolux` module:
// JSON values (the settings, the stats record, `info`), images as float32 H x W x 3 NumPy arrays,
// and the keyword settings (checked by the settings table, cli/settings.h).
#include "metrolux/cli/settings.h"
#include "metrolux/image/image.h"

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

namespace metrolux::python {

namespace py = pybind11;

// A JSON value as Python (None, bool, int, float, str, list, dict).
py::object to_python(const nlohmann::json& j);
// A Python bool, integer (NumPy's too), float, str, or a list/tuple or dict of them as JSON.
// Throws py::value_error naming `key` for anything else.
nlohmann::json to_json(py::handle value, const std::string& key);

// The caller's settings: the table's keys given as keyword arguments, applied over the
// defaults (or over `base`) and marked as given, so that they win over a scene's "render" block
// exactly as command-line options do.
struct CallerSettings {
  cli::RunSettings settings;
  cli::SettingsBinding binding;
  nlohmann::json given = nlohmann::json::object();  // key -> value, as the caller gave them
};
// Applies `values` (key -> JSON value) to `s`. Throws py::value_error naming the key and its
// range for an unknown key or a bad value (the table's message), and for rays with time_seconds
// (they exclude each other, as --rays and --time do). `where` starts the messages.
void add_settings(CallerSettings& s, const nlohmann::json& values, const std::string& where);
// The keyword arguments as JSON (to_json of each).
nlohmann::json kwargs_json(const py::kwargs& kwargs);

// An image as a new float32 array of shape (height, width, 3).
py::array_t<float> image_array(const Image& image);
// A float array of shape (height, width, 3) (any float or integer dtype, converted) as an
// image. Throws py::value_error naming `what` for another shape, or an empty one.
Image array_image(const py::handle& array, const std::string& what);

// A filesystem path (str or os.PathLike) as a string; py::type_error otherwise.
std::string path_string(const py::handle& path);

}  // namespace metrolux::python
