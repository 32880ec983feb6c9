// The Python module `gmnf`: numpy arrays in and out of gmnf's public C++ API.
// Every input is checked here (shape, dtype, finite values, index range) and
// raises ValueError; gmnf::Error becomes gmnf.Error, a subclass of ValueError.
// Filtering, triangulation and pipelines run with the GIL released.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "gmnf/core/error.hpp"
#include "gmnf/core/mesh.hpp"
#include "gmnf/core/point_cloud.hpp"
#include "gmnf/filter/denoise.hpp"
#include "gmnf/io/mesh_io.hpp"
#include "gmnf/pipeline/pipeline.hpp"
#include "gmnf/pipeline/stage.hpp"

namespace py = pybind11;

namespace gmnf::python {
namespace {

// --- numpy arrays -------------------------------------------------------------

std::string shape_text(const py::array& a) {
  std::string out = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) out += (i ? ", " : "") + std::to_string(a.shape(i));
  return out + (a.ndim() == 1 ? ",)" : ")");
}

void require_n_by_3(const py::array& a, const char* name, const char* dtype, const char* rows = "N") {
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(std::string(name) + " must be an " + rows + " x 3 array of " + dtype + ", got shape " +
                          shape_text(a));
}

/// V: float64, N x 3, finite (unless allow_non_finite).
std::vector<Vec3> positions_from(const py::handle& object, const char* name, bool allow_non_finite = false) {
  if (!py::isinstance<py::array>(object))
    throw py::value_error(std::string(name) + " must be a numpy array (float64, N x 3), got " +
                          py::str(py::type::of(object)).cast<std::string>());
  const auto a = py::reinterpret_borrow<py::array>(object);
  if (!py::isinstance<py::array_t<double>>(object))
    throw py::value_error(std::string(name) + " must have dtype float64, got " +
                          py::str(a.dtype()).cast<std::string>() + " (use " + name + ".astype(numpy.float64))");
  require_n_by_3(a, name, "float64");
  const auto v = py::reinterpret_borrow<py::array_t<double>>(object).unchecked<2>();
  std::vector<Vec3> out(static_cast<std::size_t>(v.shape(0)));
  for (py::ssize_t i = 0; i < v.shape(0); ++i) {
    out[i] = Vec3(v(i, 0), v(i, 1), v(i, 2));
    if (!allow_non_finite && !out[i].allFinite())
      throw py::value_error(std::string(name) + " row " + std::to_string(i) + " is not finite");
  }
  return out;
}

template <typename Int>
std::vector<Triangle> read_indices(const py::handle& object, const char* name, std::size_t vertices) {
  const auto f = py::reinterpret_borrow<py::array_t<Int>>(object).template unchecked<2>();
  std::vector<Triangle> out(static_cast<std::size_t>(f.shape(0)));
  for (py::ssize_t i = 0; i < f.shape(0); ++i)
    for (int k = 0; k < 3; ++k) {
      const Int index = f(i, k);
      if (index < 0 || static_cast<std::uint64_t>(index) >= vertices)
        throw py::value_error(std::string(name) + " row " + std::to_string(i) + " refers to vertex " +
                              std::to_string(index) + ", but there are " + std::to_string(vertices) + " vertices");
      out[i][k] = static_cast<int>(index);
    }
  return out;
}

/// F: int32 or int64, M x 3, every index in [0, vertices).
std::vector<Triangle> triangles_from(const py::handle& object, const char* name, std::size_t vertices) {
  if (!py::isinstance<py::array>(object))
    throw py::value_error(std::string(name) + " must be a numpy array (int32 or int64, M x 3), got " +
                          py::str(py::type::of(object)).cast<std::string>());
  const auto a = py::reinterpret_borrow<py::array>(object);
  const bool is32 = py::isinstance<py::array_t<std::int32_t>>(object);
  const bool is64 = py::isinstance<py::array_t<std::int64_t>>(object);
  if (!is32 && !is64)
    throw py::value_error(std::string(name) + " must have dtype int32 or int64, got " +
                          py::str(a.dtype()).cast<std::string>());
  require_n_by_3(a, name, "int32 or int64", "M");
  return is32 ? read_indices<std::int32_t>(object, name, vertices) : read_indices<std::int64_t>(object, name, vertices);
}

py::array_t<double> to_array(const std::vector<Vec3>& positions) {
  py::array_t<double> out({static_cast<py::ssize_t>(positions.size()), py::ssize_t(3)});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < positions.size(); ++i)
    for (int k = 0; k < 3; ++k) o(i, k) = positions[i][k];
  return out;
}

py::array_t<std::int64_t> to_array(const std::vector<Triangle>& triangles) {
  py::array_t<std::int64_t> out({static_cast<py::ssize_t>(triangles.size()), py::ssize_t(3)});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) o(i, k) = triangles[i][k];
  return out;
}

TriangleSoup soup_from(const py::handle& V, const py::handle& F, const char* v_name = "V", const char* f_name = "F") {
  TriangleSoup soup;
  soup.positions = positions_from(V, v_name);
  soup.triangles = triangles_from(F, f_name, soup.positions.size());
  return soup;
}

// --- parameters and reports ---------------------------------------------------

/// A keyword argument as the text the registries and stages parse.
std::string parameter_text(const std::string& name, py::handle given) {
  py::object value = py::reinterpret_borrow<py::object>(given);
  if (py::hasattr(value, "item") && !py::isinstance<py::str>(value)) value = value.attr("item")();  // numpy scalars
  if (py::isinstance<py::bool_>(value)) return value.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(value)) return py::str(value).cast<std::string>();
  if (py::isinstance<py::float_>(value)) {
    const double v = value.cast<double>();
    if (!std::isfinite(v)) throw py::value_error("parameter " + name + " must be finite");
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%.17g", v);
    return buffer;
  }
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  throw py::value_error("parameter " + name + " must be a bool, int, float or str, got " +
                        py::str(py::type::of(value)).cast<std::string>());
}

ParameterValues parameter_values(const py::kwargs& params) {
  ParameterValues values;
  for (const auto& [key, value] : params) {
    const std::string name = py::str(key).cast<std::string>();
    values.emplace_back(name, parameter_text(name, value));
  }
  return values;
}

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
      py::list out;
      for (const auto& e : j) out.append(to_python(e));
      return std::move(out);
    }
    case nlohmann::json::value_t::object: {
      py::dict out;
      for (const auto& [k, v] : j.items()) out[py::str(k)] = to_python(v);
      return std::move(out);
    }
    default:
      return py::none();
  }
}

/// A registry value ("0.35", "true", "patch") as a Python number, bool or str.
py::object parameter_value(const std::string& text) {
  if (text == "true") return py::bool_(true);
  if (text == "false") return py::bool_(false);
  char* end = nullptr;
  const long long i = std::strtoll(text.c_str(), &end, 10);
  if (!text.empty() && *end == '\0') return py::int_(i);
  const double d = std::strtod(text.c_str(), &end);
  if (!text.empty() && *end == '\0') return py::float_(d);
  return py::str(text);
}

py::dict stage_report(const StageRunResult& r, const FaceInsertionReport* faces = nullptr) {
  py::dict report = to_python(r.parameters);
  py::list warnings;
  for (const std::string& w : r.warnings) warnings.append(w);
  if (faces && faces->faces_lost() > 0)
    warnings.append(std::to_string(faces->faces_lost()) +
                    " faces could not be used (non-manifold, degenerate or duplicate)");
  report["warnings"] = warnings;
  return report;
}

std::vector<std::pair<std::string, std::string>> stage_options(const py::kwargs& params) {
  return parameter_values(params);
}

Artifact mesh_artifact(const TriangleSoup& soup, FaceInsertionReport* faces) {
  Artifact a;
  a.mesh = std::make_shared<const Mesh>(make_mesh(soup, faces));
  return a;
}

// --- the functions of the module ------------------------------------------------

py::tuple denoise(const py::handle& V, const py::handle& F, const std::string& method, const py::kwargs& params) {
  TriangleSoup soup = soup_from(V, F);
  const DenoiseMethod& m = denoise_method(method);  // gmnf.Error listing the names
  const ParameterValues values = parameter_values(params);
  m.check(values);
  DenoiseReport r;
  {
    py::gil_scoped_release release;
    r = m.run(soup.positions, soup.triangles, values);
  }
  py::dict report;
  report["method"] = method;
  report["faces"] = r.faces;
  report["vertices"] = r.vertices;
  report["threads"] = r.threads;
  report["iterations"] = r.iterations;
  report["length_unit"] = r.length_unit;
  report["setup_seconds"] = r.setup_seconds;
  report["total_seconds"] = r.total_seconds;
  py::dict used;
  for (const auto& [name, value] : m.resolve(values)) used[py::str(name)] = parameter_value(value);
  report["parameters"] = used;
  return py::make_tuple(to_array(soup.positions), report);
}

py::tuple triangulate(const py::handle& points, const py::object& normals, const py::object& viewpoint,
                      const py::kwargs& params) {
  auto cloud = std::make_shared<PointCloud>();
  cloud->points = positions_from(points, "points", /*allow_non_finite=*/true);  // dropped and counted
  if (!normals.is_none()) {
    cloud->normals = positions_from(normals, "normals", true);
    if (cloud->normals.size() != cloud->points.size())
      throw py::value_error("normals has " + std::to_string(cloud->normals.size()) + " rows for " +
                            std::to_string(cloud->points.size()) + " points");
  }
  if (!viewpoint.is_none()) {
    std::vector<double> v;
    try {
      v = viewpoint.cast<std::vector<double>>();
    } catch (const py::cast_error&) {
      throw py::value_error("viewpoint must be three finite numbers (the sensor position)");
    }
    if (v.size() != 3 || !Vec3(v[0], v[1], v[2]).allFinite())
      throw py::value_error("viewpoint must be three finite numbers (the sensor position)");
    cloud->viewpoint.origin = Vec3(v[0], v[1], v[2]);
    cloud->has_viewpoint = true;
  }
  cloud->width = static_cast<std::uint32_t>(cloud->points.size());
  Artifact input;
  input.cloud = cloud;
  const auto options = stage_options(params);
  StageRunResult r;
  {
    py::gil_scoped_release release;
    r = run_stage("filters.triangulate", options, {input});
  }
  const TriangleSoup soup = to_soup(*r.output.mesh);
  return py::make_tuple(to_array(soup.positions), to_array(soup.triangles), stage_report(r));
}

py::tuple add_noise(const py::handle& V, const py::handle& F, const py::kwargs& params) {
  const TriangleSoup soup = soup_from(V, F);
  FaceInsertionReport faces;
  const Artifact input = mesh_artifact(soup, &faces);
  const auto options = stage_options(params);
  StageRunResult r;
  {
    py::gil_scoped_release release;
    r = run_stage("filters.noise", options, {input});
  }
  return py::make_tuple(to_array(positions(*r.output.mesh)), stage_report(r, &faces));
}

py::dict evaluate(const py::handle& V, const py::handle& F, const py::handle& V_truth, const py::handle& F_truth,
                  const py::kwargs& params) {
  const TriangleSoup result = soup_from(V, F), truth = soup_from(V_truth, F_truth, "V_truth", "F_truth");
  FaceInsertionReport result_faces, truth_faces;
  const std::vector<Artifact> inputs = {mesh_artifact(result, &result_faces), mesh_artifact(truth, &truth_faces)};
  const auto options = stage_options(params);
  StageRunResult r;
  {
    py::gil_scoped_release release;
    r = run_stage("filters.evaluate", options, inputs);
  }
  py::dict metrics = r.output.metrics ? py::dict(to_python(*r.output.metrics)) : py::dict();
  if (result_faces.faces_lost() + truth_faces.faces_lost() > 0)
    metrics["faces_lost"] = result_faces.faces_lost() + truth_faces.faces_lost();
  return metrics;
}

py::tuple read_mesh_file(const std::string& path) {
  MeshReadResult read;
  {
    py::gil_scoped_release release;
    read = read_mesh(path);
  }
  const TriangleSoup soup = to_soup(read.mesh);
  return py::make_tuple(to_array(soup.positions), to_array(soup.triangles));
}

void write_mesh_file(const std::string& path, const py::handle& V, const py::handle& F, bool overwrite) {
  const TriangleSoup soup = soup_from(V, F);
  WriteOptions options;
  options.overwrite = overwrite;
  py::gil_scoped_release release;
  write_mesh(soup, path, options);
}

py::dict run_pipeline(const std::string& path_or_yaml, const std::map<std::string, std::string>& variables,
                      bool overwrite) {
  PipelineOptions options;
  options.variables = variables;
  options.overwrite = overwrite;
  std::error_code ec;
  const bool is_text = path_or_yaml.find('\n') != std::string::npos;
  if (!is_text && !std::filesystem::is_regular_file(path_or_yaml, ec))
    throw py::value_error("no pipeline file '" + path_or_yaml + "' (YAML text must span more than one line)");
  RunResult result;
  {
    py::gil_scoped_release release;
    const Pipeline pipeline =
        is_text ? Pipeline::from_string(path_or_yaml, options, "<text>") : Pipeline::from_file(path_or_yaml, options);
    result = pipeline.run();  // ValidationError (every problem) before anything runs
  }
  return to_python(result.report);
}

}  // namespace
}  // namespace gmnf::python

PYBIND11_MODULE(gmnf, m) {
  using namespace gmnf::python;
  m.doc() =
      "gmnf: guided mesh normal filtering (Zhang et al. 2015) for 3D scans, on numpy arrays.\n"
      "Vertices are float64 N x 3 arrays, faces int32 or int64 M x 3 arrays of vertex indices.";
  m.attr("__version__") = GMNF_VERSION;
  static py::exception<gmnf::Error> error(m, "Error", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const gmnf::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });

  m.def("denoise", &denoise, py::arg("V"), py::arg("F"), py::arg("method") = "guided",
        "denoise(V, F, method='guided', **params) -> (V2, report)\n\n"
        "Denoises the mesh with a method of gmnf's registry (gmnf.methods()): 'guided' (the paper), "
        "'bilateral-normal', 'sun07', 'fleishman03', 'jones03', 'l0', ... Parameters are the method's "
        "(gmnf.methods()[name]['parameters']), e.g. normal_iterations=20, sigma_r=0.35, threads=0. "
        "Returns the new vertex positions (F is unchanged) and a report dict.");
  m.def("triangulate", &triangulate, py::arg("points"), py::arg("normals") = py::none(),
        py::arg("viewpoint") = py::none(),
        "triangulate(points, normals=None, viewpoint=None, **params) -> (V, F, report)\n\n"
        "Greedy projection triangulation with normal estimation and orientation repair (the stage "
        "filters.triangulate; its options are the params: search_radius, normal_k, fold_angle, ...). "
        "Non-finite points are dropped and counted. Raises gmnf.Error when no face is left (the "
        "message says why: no triangle within the search radius, or all in components below "
        "min_component_faces).");
  m.def("add_noise", &add_noise, py::arg("V"), py::arg("F"),
        "add_noise(V, F, **params) -> (V2, report)\n\n"
        "Gaussian or impulsive noise (the stage filters.noise): kind='gaussian', level=0.3 (x mean edge length), "
        "fraction=0.1, direction='normal', seed=0.");
  m.def("evaluate", &evaluate, py::arg("V"), py::arg("F"), py::arg("V_truth"), py::arg("F_truth"),
        "evaluate(V, F, V_truth, F_truth, **params) -> dict\n\n"
        "Normal error, distance to the truth surface and flips (the stage filters.evaluate).");
  m.def("read_mesh", &read_mesh_file, py::arg("path"),
        "read_mesh(path) -> (V, F): PLY, OBJ, OFF or STL; faces wound against their neighbours are turned to agree, faces that would still be non-manifold are left out.");
  m.def("write_mesh", &write_mesh_file, py::arg("path"), py::arg("V"), py::arg("F"), py::arg("overwrite") = false,
        "write_mesh(path, V, F, overwrite=False): the format from the extension (.ply binary, .obj, .off, .stl); "
        "atomic; an existing file is replaced only with overwrite=True.");
  m.def("run_pipeline", &run_pipeline, py::arg("path_or_yaml"),
        py::arg("variables") = std::map<std::string, std::string>{}, py::arg("overwrite") = false,
        "run_pipeline(path_or_yaml, variables={}, overwrite=False) -> dict\n\n"
        "Validates and runs a YAML pipeline (a file, or YAML text of more than one line) as `gmnf run` does; "
        "variables set ${NAME}. Returns the run report.");
  m.def(
      "methods",
      [] {
        py::dict out;
        for (const gmnf::DenoiseMethod& method : gmnf::denoise_methods()) {
          py::dict parameters;
          for (const gmnf::MethodParameter& p : method.parameters)
            parameters[py::str(p.name)] =
                py::dict(py::arg("default") = parameter_value(p.default_value), py::arg("help") = p.help);
          out[py::str(method.name)] = py::dict(py::arg("reference") = method.reference,
                                               py::arg("summary") = method.summary, py::arg("parameters") = parameters);
        }
        return out;
      },
      "methods() -> dict: every denoising method with its parameters, defaults and help.");
}
