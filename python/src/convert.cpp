// Conversions for the `metrolux` module (convert.h).
#include "convert.h"

#include "metrolux/util/error.h"

#include <cstring>

namespace metrolux::python {

static_assert(sizeof(Rgb) == 3 * sizeof(float), "Rgb must be three packed floats (the arrays' pixels)");

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null:
      return py::none();
    case nlohmann::json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer:
      return py::int_(j.get<long long>());
    case nlohmann::json::value_t::number_unsigned:
      return py::int_(j.get<unsigned long long>());
    case nlohmann::json::value_t::number_float:
      return py::float_(j.get<double>());
    case nlohmann::json::value_t::string:
      return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list list;
      for (const auto& v : j) list.append(to_python(v));
      return list;
    }
    case nlohmann::json::value_t::object: {
      py::dict dict;
      for (const auto& [k, v] : j.items()) dict[py::str(k)] = to_python(v);
      return dict;
    }
    default:
      return py::none();
  }
}

nlohmann::json to_json(py::handle value, const std::string& key) {
  if (value.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(value) || py::isinstance(value, py::module_::import("numpy").attr("bool_")))
    return value.cast<bool>();
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (PyIndex_Check(value.ptr())) {  // int, NumPy integers
    py::int_ i = py::reinterpret_steal<py::int_>(PyNumber_Index(value.ptr()));
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
    if (overflow == 0) return v;
    if (overflow > 0) {
      const unsigned long long u = PyLong_AsUnsignedLongLong(i.ptr());
      if (!PyErr_Occurred()) return u;
      PyErr_Clear();
    }
    throw py::value_error(fmt::format("{}: the integer {} is out of range", key, py::str(value).cast<std::string>()));
  }
  if (py::isinstance<py::float_>(value) || py::hasattr(value, "__float__")) return value.cast<double>();
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    nlohmann::json a = nlohmann::json::array();
    for (py::handle item : value) a.push_back(to_json(item, key));
    return a;
  }
  if (py::isinstance<py::dict>(value)) {
    nlohmann::json o = nlohmann::json::object();
    for (auto [k, v] : value.cast<py::dict>()) {
      const std::string name = py::str(k).cast<std::string>();
      o[name] = to_json(v, key + "." + name);
    }
    return o;
  }
  throw py::value_error(fmt::format("{}: expected a number, a string or a bool (got {})", key,
                                    py::str(value.get_type().attr("__name__")).cast<std::string>()));
}

void add_settings(CallerSettings& s, const nlohmann::json& values, const std::string& where) {
  nlohmann::json given = s.given;
  given.update(values);
  if (given.contains("rays") && given.contains("time_seconds") && !given["rays"].is_null() &&
      !given["time_seconds"].is_null())
    throw py::value_error(
        fmt::format("{}: rays and time_seconds exclude each other (a budget in rays or in seconds, "
                    "as --rays and --time)",
                    where));
  try {
    cli::apply_settings(s.settings, values, where, s.binding);
  } catch (const Error& e) {
    throw py::value_error(e.what());
  }
  s.given = std::move(given);
}

nlohmann::json kwargs_json(const py::kwargs& kwargs) {
  nlohmann::json j = nlohmann::json::object();
  for (auto [k, v] : kwargs) {
    const std::string key = py::str(k).cast<std::string>();
    j[key] = to_json(v, key);
  }
  return j;
}

py::array_t<float> image_array(const Image& image) {
  py::array_t<float> a({static_cast<py::ssize_t>(image.height), static_cast<py::ssize_t>(image.width), py::ssize_t{3}});
  if (!image.pixels.empty()) std::memcpy(a.mutable_data(), image.pixels.data(), image.pixels.size() * sizeof(Rgb));
  return a;
}

Image array_image(const py::handle& array, const std::string& what) {
  auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!a) throw py::value_error(fmt::format("{}: expected a float array of shape (height, width, 3)", what));
  if (a.ndim() != 3 || a.shape(2) != 3 || a.shape(0) < 1 || a.shape(1) < 1)
    throw py::value_error(fmt::format("{}: expected an array of shape (height, width, 3) (got shape {})", what,
                                      py::str(py::getattr(a, "shape")).cast<std::string>()));
  Image image(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
  std::memcpy(static_cast<void*>(image.pixels.data()), a.data(), image.pixels.size() * sizeof(Rgb));
  return image;
}

std::string path_string(const py::handle& path) {
  py::object fs = py::module_::import("os").attr("fspath")(path);
  if (!py::isinstance<py::str>(fs)) throw py::type_error("expected a path (str or os.PathLike) of text");
  return fs.cast<std::string>();
}

}  // namespace metrolux::python
