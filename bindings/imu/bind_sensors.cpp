// bindings/imu/bind_sensors.cpp — sensor error parameters and model, presets, datasheet-unit
// converters and the reproducible normal streams (random.hpp, units.hpp, sensor_presets.hpp,
// sensor_model.hpp). Names mirror the C++ ones; every argument error raises ValueError/TypeError
// naming the argument before any work is done.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>

#include "bind_common.hpp"
#include "sins/imu/random.hpp"
#include "sins/imu/sensor_model.hpp"
#include "sins/flight/sensor_params.hpp"
#include "sins/imu/sensor_presets.hpp"
#include "sins/imu/units.hpp"

namespace sins_py {
namespace {

using P = sins::SensorErrorParams<double>;
using Vd = sins::Vec3<double>;
using Md = sins::Mat3<double>;

// A real-valued array-like (not bool, str, complex or object) as float64, else TypeError.
py::array real_array(const py::handle& obj, const std::string& name) {
  if (py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj) || obj.is_none())
    throw py::type_error(name + ": expected a real number or array of real numbers, got " +
                         std::string(py::str(py::type::of(obj).attr("__name__"))));
  py::array a = py::module_::import("numpy").attr("asarray")(obj);
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(name + ": expected real numbers, got dtype " + std::string(py::str(a.dtype())));
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
}

void require_all_finite(const double* p, py::ssize_t n, const std::string& name) {
  for (py::ssize_t i = 0; i < n; ++i)
    if (!std::isfinite(p[i])) throw py::value_error(name + ": must be finite, got " + std::to_string(p[i]));
}

// A 3-vector field: a scalar (same on the three axes) or shape (3,).
Vd vec3_field(const py::handle& obj, const std::string& name, bool nonneg) {
  py::array a = real_array(obj, name);
  Vd v;
  if (a.ndim() == 0) {
    v.setConstant(*static_cast<const double*>(a.data()));
  } else if (a.ndim() == 1 && a.shape(0) == 3) {
    const double* p = static_cast<const double*>(a.data());
    v = Vd(p[0], p[1], p[2]);
  } else {
    std::string got = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
    throw py::value_error(name + ": expected a scalar or shape (3,), got shape " + got + (a.ndim() == 1 ? ",)" : ")"));
  }
  require_all_finite(v.data(), 3, name);
  if (nonneg && (v.array() < 0).any())
    throw py::value_error(name + ": must be >= 0 (a standard deviation or magnitude), got [" + std::to_string(v[0]) +
                          ", " + std::to_string(v[1]) + ", " + std::to_string(v[2]) + "]");
  return v;
}

double scalar_field(const py::handle& obj, const std::string& name, bool nonneg, bool positive = false) {
  py::array a = real_array(obj, name);
  if (a.ndim() != 0 && !(a.ndim() == 1 && a.shape(0) == 1))
    throw py::value_error(name + ": expected a scalar");
  const double v = *static_cast<const double*>(a.data());
  if (!std::isfinite(v)) throw py::value_error(name + ": must be finite, got " + std::to_string(v));
  if (positive && !(v > 0)) throw py::value_error(name + ": must be > 0, got " + std::to_string(v));
  if (nonneg && !(v >= 0)) throw py::value_error(name + ": must be >= 0, got " + std::to_string(v));
  return v;
}

// A (3, 3) field; `zero_diagonal` for the misalignment (its diagonal is the scale factor's).
Md mat3_field(const py::handle& obj, const std::string& name, bool zero_diagonal = true) {
  py::array a = real_array(obj, name);
  if (!(a.ndim() == 2 && a.shape(0) == 3 && a.shape(1) == 3))
    throw py::value_error(name + ": expected shape (3, 3)");
  const double* p = static_cast<const double*>(a.data());
  Md m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = p[3 * r + c];
  require_all_finite(m.data(), 9, name);
  if (zero_diagonal && m.diagonal().cwiseAbs().maxCoeff() != 0.0)
    throw py::value_error(name + ": the diagonal must be zero (scale-factor errors go in scale_factor)");
  return m;
}

array_d mat_out(const Md& m) {
  array_d a(std::vector<py::ssize_t>{3, 3});
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a.mutable_data()[3 * r + c] = m(r, c);
  return a;
}

/// `any`: every stream family (NormalStream); else an IMU triad only (a sensor model's run).
sins::SensorId sensor_arg(const py::handle& obj, bool any = false) {
  if (py::isinstance<sins::SensorId>(obj)) {
    const sins::SensorId id = obj.cast<sins::SensorId>();
    if (!any && id != sins::SensorId::gyro && id != sins::SensorId::accel)
      throw py::value_error("sensor: a sensor model runs on SensorId.gyro or SensorId.accel streams only");
    return id;
  }
  if (py::isinstance<py::str>(obj)) {
    const std::string s = obj.cast<std::string>();
    if (s == "gyro") return sins::SensorId::gyro;
    if (s == "accel") return sins::SensorId::accel;
    throw py::value_error("sensor: expected 'gyro' or 'accel', got '" + s + "'");
  }
  throw py::type_error("sensor: expected 'gyro', 'accel' or a SensorId");
}

std::uint64_t u64_arg(const py::handle& obj, const char* name) {
  if (!py::isinstance<py::int_>(obj) || py::isinstance<py::bool_>(obj))
    throw py::type_error(std::string(name) + ": expected a non-negative int, got " +
                         std::string(py::str(py::type::of(obj).attr("__name__"))));
  try {
    return obj.cast<std::uint64_t>();
  } catch (const py::cast_error&) {
    throw py::value_error(std::string(name) + ": must be in [0, 2**64)");
  }
}

void configure_or_raise(sins::SensorErrorModel<double>& m, const P& p, double dt) {
  const char* what = "";
  if (m.configure(p, dt, &what) != sins::Status::ok)
    throw py::value_error(std::string(what) + ": invalid sensor error parameter (" +
                          (std::string(what) == "dt" ? "dt must be finite and > 0" : "negative, non-finite or out of domain") + ")");
}

// (N, 3) in → (N, 3) out through one realization of the model; GIL released for the loop. `f`
// (None or (N, 3)): the specific force (increments Δv / rates f) of the same samples for G·f.
array_d corrupt_array(sins::SensorErrorModel<double>& m, const py::handle& x, const char* name, bool increment,
                      const py::handle& f = py::none(), const char* f_name = "dv") {
  array_d a = checked(x, name, -1, 3);
  const py::ssize_t n = a.shape(0);
  array_d fa;
  const bool has_f = !f.is_none();
  if (!has_f && !m.g_sensitivity().isZero(0.0))
    throw py::value_error(std::string(f_name) + ": required: the model has a g-sensitivity G (its G*" + f_name +
                          " needs the true specific force of the same samples)");
  if (has_f) {
    fa = checked(f, f_name, -1, 3);
    if (fa.shape(0) != n)
      throw py::value_error(std::string(f_name) + ": expected " + std::to_string(n) + " rows (as " + name + "), got " +
                            std::to_string(fa.shape(0)));
  }
  array_d out = new_array(n, 3);
  const double* in = a.data();
  const double* fin = has_f ? fa.data() : nullptr;
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t k = 0; k < n; ++k) {
      const Vd v(in[3 * k], in[3 * k + 1], in[3 * k + 2]);
      Vd y;
      if (fin != nullptr) {
        const Vd fv(fin[3 * k], fin[3 * k + 1], fin[3 * k + 2]);
        y = increment ? m.corrupt_increment(v, fv) : m.corrupt_rate(v, fv);
      } else {
        y = increment ? m.corrupt_increment(v) : m.corrupt_rate(v);
      }
      o[3 * k] = y[0];
      o[3 * k + 1] = y[1];
      o[3 * k + 2] = y[2];
    }
  }
  return out;
}

bool form_arg(const std::string& form) {
  if (form == "increment") return true;
  if (form == "rate") return false;
  throw py::value_error("form: expected 'increment' or 'rate', got '" + form + "'");
}

py::dict params_to_dict(const P& p) {
  py::dict d;
  d["bias_sigma"] = vec_out(p.bias_sigma);
  d["white_noise_density"] = vec_out(p.white_noise_density);
  d["rate_random_walk"] = vec_out(p.rate_random_walk);
  d["bias_instability_sigma"] = vec_out(p.bias_instability_sigma);
  d["bias_instability_time"] = p.bias_instability_time;
  d["quantization"] = vec_out(p.quantization);
  d["range"] = p.range;
  d["scale_factor"] = vec_out(p.scale_factor);
  d["misalignment"] = mat_out(p.misalignment);
  d["scale_factor_sigma"] = vec_out(p.scale_factor_sigma);
  d["misalignment_sigma"] = p.misalignment_sigma;
  d["g_sensitivity"] = mat_out(p.g_sensitivity);
  d["g_sensitivity_sigma"] = p.g_sensitivity_sigma;
  return d;
}

void set_field(P& p, const std::string& k, const py::handle& v) {
  if (k == "bias_sigma") p.bias_sigma = vec3_field(v, k, true);
  else if (k == "white_noise_density") p.white_noise_density = vec3_field(v, k, true);
  else if (k == "rate_random_walk") p.rate_random_walk = vec3_field(v, k, true);
  else if (k == "bias_instability_sigma") p.bias_instability_sigma = vec3_field(v, k, true);
  else if (k == "bias_instability_time") p.bias_instability_time = scalar_field(v, k, true, true);
  else if (k == "quantization") p.quantization = vec3_field(v, k, true);
  else if (k == "range") p.range = scalar_field(v, k, true);
  else if (k == "scale_factor") p.scale_factor = vec3_field(v, k, false);
  else if (k == "misalignment") p.misalignment = mat3_field(v, k);
  else if (k == "scale_factor_sigma") p.scale_factor_sigma = vec3_field(v, k, true);
  else if (k == "misalignment_sigma") p.misalignment_sigma = scalar_field(v, k, true);
  else if (k == "g_sensitivity") p.g_sensitivity = mat3_field(v, k, false);
  else if (k == "g_sensitivity_sigma") p.g_sensitivity_sigma = scalar_field(v, k, true);
  else throw py::type_error("SensorErrorParams: unknown field '" + k + "'");
}

template <class F>
void def_converter(py::module_& m, const char* name, F f, const char* doc) {
  m.def(name, py::vectorize(f), py::arg("x"), doc);
}

}  // namespace

void bind_sensors(py::module_& m) {
  py::enum_<sins::SensorId>(m, "SensorId", "Sensor triad of a random stream key (random.hpp).")
      .value("gyro", sins::SensorId::gyro)
      .value("accel", sins::SensorId::accel)
      .value("initial", sins::SensorId::initial)
      .value("gnss", sins::SensorId::gnss);
  py::enum_<sins::ErrorTerm>(m, "ErrorTerm", "Error term of a random stream key (random.hpp).")
      .value("bias", sins::ErrorTerm::bias)
      .value("white_noise", sins::ErrorTerm::white_noise)
      .value("random_walk", sins::ErrorTerm::random_walk)
      .value("gauss_markov", sins::ErrorTerm::gauss_markov)
      .value("scale_factor", sins::ErrorTerm::scale_factor)
      .value("misalignment", sins::ErrorTerm::misalignment)
      .value("g_sensitivity", sins::ErrorTerm::g_sensitivity)
      .value("init_attitude", sins::ErrorTerm::init_attitude)
      .value("init_velocity", sins::ErrorTerm::init_velocity)
      .value("init_position", sins::ErrorTerm::init_position)
      .value("init_azimuth", sins::ErrorTerm::init_azimuth)
      .value("gnss_position_white", sins::ErrorTerm::gnss_position_white)
      .value("gnss_velocity_white", sins::ErrorTerm::gnss_velocity_white)
      .value("gnss_position_gm", sins::ErrorTerm::gnss_position_gm);

  // ---------------------------------------------------------------- SensorErrorParams
  py::class_<P> cp(m, "SensorErrorParams", R"doc(
Error parameters of one sensor triad, SI units (sensor_params.hpp; seed paper eq. 1-10, IEEE Std 952).

"unit" below is rad/s for a gyro and m/s^2 for an accelerometer. Vector fields are numpy arrays of
shape (3,) (one value per sensitive axis); assigning a scalar sets the three axes. Every term is
off when its value is zero. Build them in datasheet units with ``sins.sensor_params``.

Attributes
----------
bias_sigma : (3,) ndarray
    Turn-on bias sigma_S [unit], drawn once per run (eq. 9).
white_noise_density : (3,) ndarray
    White-noise density N [unit*sqrt(s)] (angle / velocity random walk); per sample
    sigma_WN = N / sqrt(T0).
rate_random_walk : (3,) ndarray
    Rate random walk K [unit/sqrt(s)]; increment K*sqrt(T0) per sample (paper sigma* = K/sqrt(T0)).
bias_instability_sigma : (3,) ndarray
    sigma_b of the first-order Gauss-Markov bias instability [unit].
bias_instability_time : float
    Its correlation time T_c [s] (> 0).
quantization : (3,) ndarray
    Quantiser step q of the increment output [unit*s] (IEEE Q = q/sqrt(12)); 0 = off.
range : float
    Saturation |output| <= range [unit]; 0 = none.
scale_factor : (3,) ndarray
    Fixed relative scale-factor error k [-] (paper 1e-2*K).
misalignment : (3, 3) ndarray
    Fixed misalignment M [rad], zero diagonal.
scale_factor_sigma : (3,) ndarray
    Sigma of the per-run scale-factor error [-].
misalignment_sigma : float
    Sigma of each per-run off-diagonal misalignment [rad].
g_sensitivity : (3, 3) ndarray
    Gyro only: fixed g-sensitivity G, rate error G f [rad/s per m/s^2] (f the true specific force
    in the sensor frame; G_ii axial, G_ij cross-axis). Must be zero for an accelerometer.
g_sensitivity_sigma : float
    Gyro only: sigma of each of G's 9 elements drawn per run [rad/s per m/s^2].
)doc");
  cp.def(py::init<>(), "All terms off.")
      .def(py::init([](const py::kwargs& kw) {
             P p;
             for (auto item : kw) set_field(p, item.first.cast<std::string>(), item.second);
             return p;
           }),
           "SensorErrorParams(**fields): SI values by field name (see the class docstring).");
  auto vec_prop = [&](const char* name, Vd P::*f, bool nonneg, const char* doc) {
    cp.def_property(
        name, [f](const P& p) { return vec_out(p.*f); },
        [f, name, nonneg](P& p, const py::object& v) { p.*f = vec3_field(v, name, nonneg); }, doc);
  };
  auto sc_prop = [&](const char* name, double P::*f, bool positive, const char* doc) {
    cp.def_property(
        name, [f](const P& p) { return p.*f; },
        [f, name, positive](P& p, const py::object& v) { p.*f = scalar_field(v, name, true, positive); }, doc);
  };
  vec_prop("bias_sigma", &P::bias_sigma, true, "(3,) turn-on bias sigma_S [unit].");
  vec_prop("white_noise_density", &P::white_noise_density, true, "(3,) white-noise density N [unit*sqrt(s)].");
  vec_prop("rate_random_walk", &P::rate_random_walk, true, "(3,) rate random walk K [unit/sqrt(s)].");
  vec_prop("bias_instability_sigma", &P::bias_instability_sigma, true, "(3,) Gauss-Markov sigma_b [unit].");
  sc_prop("bias_instability_time", &P::bias_instability_time, true, "Gauss-Markov correlation time T_c [s].");
  vec_prop("quantization", &P::quantization, true, "(3,) quantiser step q [unit*s].");
  sc_prop("range", &P::range, false, "Measurement range [unit], 0 = none.");
  vec_prop("scale_factor", &P::scale_factor, false, "(3,) fixed scale-factor error [-].");
  cp.def_property(
      "misalignment", [](const P& p) { return mat_out(p.misalignment); },
      [](P& p, const py::object& v) { p.misalignment = mat3_field(v, "misalignment"); },
      "(3, 3) fixed misalignment [rad], zero diagonal.");
  vec_prop("scale_factor_sigma", &P::scale_factor_sigma, true, "(3,) per-run scale-factor sigma [-].");
  sc_prop("misalignment_sigma", &P::misalignment_sigma, false, "Per-run misalignment sigma [rad].");
  cp.def_property(
      "g_sensitivity", [](const P& p) { return mat_out(p.g_sensitivity); },
      [](P& p, const py::object& v) { p.g_sensitivity = mat3_field(v, "g_sensitivity", false); },
      "(3, 3) fixed g-sensitivity G [rad/s per m/s^2] (gyro only).");
  sc_prop("g_sensitivity_sigma", &P::g_sensitivity_sigma, false, "Per-run sigma of each element of G [rad/s per m/s^2] (gyro only).");
  cp.def(
        "validate",
        [](const P& p) {
          const char* what = "";
          if (p.validate(&what) != sins::Status::ok)
            throw py::value_error(std::string(what) + ": invalid sensor error parameter");
        },
        "Full validation (SensorErrorParams::validate); raises ValueError naming the field.")
      .def("to_dict", &params_to_dict, "Fields as a dict of floats / numpy arrays (SI).")
      .def("copy", [](const P& p) { return P(p); })
      .def("__copy__", [](const P& p) { return P(p); })
      .def("__deepcopy__", [](const P& p, const py::dict&) { return P(p); })
      .def(py::pickle([](const P& p) { return params_to_dict(p); },
                      [](const py::dict& d) {
                        P p;
                        for (auto item : d) set_field(p, item.first.cast<std::string>(), item.second);
                        return p;
                      }))
      .def("__eq__",
           [](const P& a, const P& b) {
             return a.bias_sigma == b.bias_sigma && a.white_noise_density == b.white_noise_density &&
                    a.rate_random_walk == b.rate_random_walk && a.bias_instability_sigma == b.bias_instability_sigma &&
                    a.bias_instability_time == b.bias_instability_time && a.quantization == b.quantization &&
                    a.range == b.range && a.scale_factor == b.scale_factor && a.misalignment == b.misalignment &&
                    a.scale_factor_sigma == b.scale_factor_sigma && a.misalignment_sigma == b.misalignment_sigma &&
                    a.g_sensitivity == b.g_sensitivity && a.g_sensitivity_sigma == b.g_sensitivity_sigma;
           })
      .def("__repr__", [](const P& p) {
        std::string s = "SensorErrorParams(";
        const py::dict d = params_to_dict(p);
        bool first = true;
        for (auto item : d) {
          const py::object val = py::reinterpret_borrow<py::object>(item.second);
          const py::module_ np = py::module_::import("numpy");
          const bool zero = np.attr("all")(np.attr("equal")(val, 0)).cast<bool>();
          if (zero && item.first.cast<std::string>() != "bias_instability_time") continue;
          s += (first ? "" : ", ") + item.first.cast<std::string>() + "=" + std::string(py::repr(val));
          first = false;
        }
        return s + ")";
      });
  cp.attr("__hash__") = py::none();

  py::class_<sins::ImuErrorParams<double>>(m, "ImuErrorParams", "Gyro triad (rad/s) and accelerometer triad (m/s^2).")
      .def(py::init<>())
      .def(py::init([](const P& g, const P& a) { return sins::ImuErrorParams<double>{g, a}; }), py::arg("gyro"),
           py::arg("accel"))
      .def_readwrite("gyro", &sins::ImuErrorParams<double>::gyro)
      .def_readwrite("accel", &sins::ImuErrorParams<double>::accel);

  // ---------------------------------------------------------------- presets
  auto dt_check = [](double dt) { return checked_scalar(dt, "dt", true); };
  m.def(
      "paper_params",
      [](const py::object& s, const py::object& wn, const py::object& star, double dt) {
        return sins::paper_params<double>(vec3_field(s, "sigma_s", true), vec3_field(wn, "sigma_wn", true),
                                          vec3_field(star, "sigma_star", true), checked_scalar(dt, "dt", true));
      },
      py::arg("sigma_s"), py::arg("sigma_wn"), py::arg("sigma_star"), py::arg("dt"), R"doc(
The seed paper's parametrisation (eq. 9, 10) at sample period dt.

Parameters
----------
sigma_s : float or (3,) array
    Turn-on bias sigma_S [unit].
sigma_wn : float or (3,) array
    White-sequence sigma per sample of period dt [unit]; stored as N = sigma_wn*sqrt(dt).
sigma_star : float or (3,) array
    sigma* of eq. (10), eps(t) = eps(t - dt) + dt*sigma**N(0,1) [unit/s]; stored as K = sigma**sqrt(dt).
dt : float
    Sample period T0 [s].
)doc");
  m.def("gyro_oius1000mm", [dt_check](double dt) { return sins::gyro_oius1000mm<double>(dt_check(dt)); },
        py::arg("dt") = 0.005,
        "Gyro OIUS1000MM (FOG), seed paper Table 1: sigma_S = 2.5e-6 rad/s, sigma_WN = 8.2e-6 rad/s per sample of "
        "dt, sigma* = 7.5e-3 deg/h (eq. 10). dt [s] is the sample period the table refers to.");
  m.def("accel_ce1940", [dt_check](double dt) { return sins::accel_ce1940<double>(dt_check(dt)); },
        py::arg("dt") = 0.005,
        "Accelerometer CE1940, seed paper Table 1: sigma_S = 0.06 m/s^2, sigma_WN = 0.0283 m/s^2 per sample of dt, "
        "sigma* = 1.5e-4 (eq. 10).");
  m.def("imu_oius1000mm_ce1940", [dt_check](double dt) { return sins::imu_oius1000mm_ce1940<double>(dt_check(dt)); },
        py::arg("dt") = 0.005, "ImuErrorParams of the seed paper's Table 1 sensors.");
  m.def("gyro_tactical_mems", &sins::gyro_tactical_mems<double>,
        "Illustrative tactical-grade MEMS gyro (IEEE form): bias 10 deg/h, ARW 0.1 deg/sqrt(h), B 1 deg/h (T_c 300 s), "
        "RRW 2 deg/h/sqrt(h), range 400 deg/s, SF 300 ppm, misalignment 180 arcsec, LSB 0.02 arcsec.");
  m.def("accel_tactical_mems", &sins::accel_tactical_mems<double>,
        "Illustrative tactical-grade MEMS accelerometer: bias 1000 ug, VRW 0.03 m/s/sqrt(h), B 20 ug (T_c 300 s), "
        "ARW 5 ug/sqrt(h), range 16 g, SF 300 ppm, misalignment 180 arcsec, LSB 1e-5 m/s.");
  m.def("imu_tactical_mems", &sins::imu_tactical_mems<double>, "ImuErrorParams of the tactical MEMS presets.");

  // ---------------------------------------------------------------- converters
  def_converter(m, "deg", [](double x) { return sins::deg(x); }, "deg -> rad.");
  def_converter(m, "arcmin", [](double x) { return sins::arcmin(x); }, "arcmin -> rad.");
  def_converter(m, "arcsec", [](double x) { return sins::arcsec(x); }, "arcsec -> rad.");
  def_converter(m, "mrad", [](double x) { return sins::mrad(x); }, "mrad -> rad.");
  def_converter(m, "to_deg", [](double x) { return sins::to_deg(x); }, "rad -> deg.");
  def_converter(m, "to_arcsec", [](double x) { return sins::to_arcsec(x); }, "rad -> arcsec.");
  def_converter(m, "deg_per_s", [](double x) { return sins::deg_per_s(x); }, "deg/s -> rad/s.");
  def_converter(m, "deg_per_hour", [](double x) { return sins::deg_per_hour(x); }, "deg/h -> rad/s.");
  def_converter(m, "to_deg_per_s", [](double x) { return sins::to_deg_per_s(x); }, "rad/s -> deg/s.");
  def_converter(m, "to_deg_per_hour", [](double x) { return sins::to_deg_per_hour(x); }, "rad/s -> deg/h.");
  def_converter(m, "deg_per_sqrt_hour", [](double x) { return sins::deg_per_sqrt_hour(x); },
                "Angle random walk deg/sqrt(h) -> rad/sqrt(s).");
  def_converter(m, "deg_per_hour_per_sqrt_hz", [](double x) { return sins::deg_per_hour_per_sqrt_hz(x); },
                "Angle random walk (deg/h)/sqrt(Hz) -> rad/sqrt(s).");
  def_converter(m, "deg_per_s_per_sqrt_hz", [](double x) { return sins::deg_per_s_per_sqrt_hz(x); },
                "Angle random walk (deg/s)/sqrt(Hz) -> rad/sqrt(s).");
  def_converter(m, "to_deg_per_sqrt_hour", [](double x) { return sins::to_deg_per_sqrt_hour(x); },
                "rad/sqrt(s) -> deg/sqrt(h).");
  def_converter(m, "deg_per_hour_per_sqrt_hour", [](double x) { return sins::deg_per_hour_per_sqrt_hour(x); },
                "Rate random walk (deg/h)/sqrt(h) -> rad/s/sqrt(s).");
  def_converter(m, "to_deg_per_hour_per_sqrt_hour", [](double x) { return sins::to_deg_per_hour_per_sqrt_hour(x); },
                "rad/s/sqrt(s) -> (deg/h)/sqrt(h).");
  def_converter(m, "g_units", [](double x) { return sins::g_units(x); }, "g -> m/s^2 (g0 = 9.80665).");
  def_converter(m, "milli_g", [](double x) { return sins::milli_g(x); }, "mg -> m/s^2.");
  def_converter(m, "micro_g", [](double x) { return sins::micro_g(x); }, "ug -> m/s^2.");
  def_converter(m, "to_micro_g", [](double x) { return sins::to_micro_g(x); }, "m/s^2 -> ug.");
  def_converter(m, "to_milli_g", [](double x) { return sins::to_milli_g(x); }, "m/s^2 -> mg.");
  def_converter(m, "micro_g_per_sqrt_hz", [](double x) { return sins::micro_g_per_sqrt_hz(x); },
                "Velocity random walk ug/sqrt(Hz) -> m/s/sqrt(s).");
  def_converter(m, "m_per_s_per_sqrt_hour", [](double x) { return sins::m_per_s_per_sqrt_hour(x); },
                "Velocity random walk m/s/sqrt(h) -> m/s/sqrt(s).");
  def_converter(m, "to_micro_g_per_sqrt_hz", [](double x) { return sins::to_micro_g_per_sqrt_hz(x); },
                "m/s/sqrt(s) -> ug/sqrt(Hz).");
  def_converter(m, "to_m_per_s_per_sqrt_hour", [](double x) { return sins::to_m_per_s_per_sqrt_hour(x); },
                "m/s/sqrt(s) -> m/s/sqrt(h).");
  def_converter(m, "micro_g_per_sqrt_hour", [](double x) { return sins::micro_g_per_sqrt_hour(x); },
                "Acceleration random walk ug/sqrt(h) -> m/s^2/sqrt(s).");
  def_converter(m, "m_per_s2_per_sqrt_hour", [](double x) { return sins::m_per_s2_per_sqrt_hour(x); },
                "Acceleration random walk (m/s^2)/sqrt(h) -> m/s^2/sqrt(s).");
  def_converter(m, "to_micro_g_per_sqrt_hour", [](double x) { return sins::to_micro_g_per_sqrt_hour(x); },
                "m/s^2/sqrt(s) -> ug/sqrt(h).");
  def_converter(m, "ppm", [](double x) { return sins::ppm(x); }, "ppm -> relative.");
  def_converter(m, "percent", [](double x) { return sins::percent(x); }, "% -> relative.");
  def_converter(m, "to_ppm", [](double x) { return sins::to_ppm(x); }, "relative -> ppm.");
  def_converter(m, "to_percent", [](double x) { return sins::to_percent(x); }, "relative -> %.");
  m.def("white_noise_density_from_sigma", py::vectorize([](double s, double dt) { return sins::white_noise_density_from_sigma(s, dt); }),
        py::arg("sigma_wn"), py::arg("dt"), "N = sigma_WN*sqrt(T0) [unit*sqrt(s)] from the per-sample sigma.");
  m.def("white_noise_sigma", py::vectorize([](double N, double dt) { return sins::white_noise_sigma(N, dt); }),
        py::arg("N"), py::arg("dt"), "sigma_WN = N/sqrt(T0) per sample.");
  m.def("rate_random_walk_from_paper", py::vectorize([](double s, double dt) { return sins::rate_random_walk_from_paper(s, dt); }),
        py::arg("sigma_star"), py::arg("dt"), "K = sigma* sqrt(T0) from the paper's eq. (10) sigma*.");
  m.def("paper_sigma_star", py::vectorize([](double K, double dt) { return sins::paper_sigma_star(K, dt); }),
        py::arg("K"), py::arg("dt"), "sigma* = K/sqrt(T0) of eq. (10).");
  m.def("ieee_quantization_coefficient", py::vectorize([](double q) { return sins::ieee_quantization_coefficient(q); }),
        py::arg("q"), "IEEE quantisation coefficient Q = q/sqrt(12) of a quantiser step q.");
  m.def("quantization_step", py::vectorize([](double Q) { return sins::quantization_step(Q); }), py::arg("Q"),
        "Quantiser step q = sqrt(12)*Q.");
  m.def("gauss_markov_sigma_from_bias_instability",
        py::vectorize([](double B) { return sins::gauss_markov_sigma_from_bias_instability(B); }), py::arg("B"),
        "sigma_b = 1.0760*B: the Gauss-Markov whose Allan peak is 0.664*B (units.hpp convention).");
  m.def("bias_instability_from_gauss_markov_sigma",
        py::vectorize([](double s) { return sins::bias_instability_from_gauss_markov_sigma(s); }), py::arg("sigma_b"),
        "B = sigma_b/1.0760 (inverse of gauss_markov_sigma_from_bias_instability).");

  // ---------------------------------------------------------------- NormalStream
  py::class_<sins::NormalStream>(m, "NormalStream", R"doc(
Reproducible stream of N(0, 1) numbers keyed by (seed, realization, sensor, term) (random.hpp):
Philox4x32-10 counter-based bits and a 256-layer ziggurat with our own tables and exp/log, so the
numbers are the same on every platform, standard library and thread count.
)doc")
      .def(py::init([](const py::object& seed, const py::object& realization, const py::object& sensor,
                       sins::ErrorTerm term) {
             return sins::NormalStream({u64_arg(seed, "seed"), u64_arg(realization, "realization"), sensor_arg(sensor, true), term});
           }),
           py::arg("seed"), py::arg("realization"), py::arg("sensor"), py::arg("term"))
      .def("next", [](sins::NormalStream& s) { return s.next<double>(); }, "The next normal.")
      .def(
          "fill",
          [](sins::NormalStream& s, py::ssize_t n) {
            if (n < 0) throw py::value_error("n: must be >= 0");
            array_d a = new_array(n, -1);
            double* p = a.mutable_data();
            {
              py::gil_scoped_release release;
              s.fill(p, static_cast<std::size_t>(n));
            }
            return a;
          },
          py::arg("n"), "The next n normals, shape (n,) float64 (same as n calls of next()).")
      .def_property_readonly("position", &sins::NormalStream::position, "Normals delivered so far.");

  // ---------------------------------------------------------------- SensorErrorModel
  using M = sins::SensorErrorModel<double>;
  py::class_<M>(m, "SensorErrorModel", R"doc(
The error model of one sensor triad for one realization (sensor_model.hpp).

Per sample k (period T0 = dt), rate form
    x~_k = (I + diag(k) + M) x_k + G f_k + b_S + eps_RW[k] + b_GM[k] + (N/sqrt(T0)) w_k,
increment form
    dx~_k = (I + diag(k) + M) dx_k + G dv_k + T0 (b_S + eps_RW[k] + b_GM[k]) + N sqrt(T0) w_k,
then saturation and quantisation (residual carried). G f is a gyro's g-sensitivity (f, dv the true
specific force / its increment, passed as the second argument). See docs/sensor_model.md.
)doc")
      .def(py::init<>())
      .def(py::init([](const P& p, double dt) {
             M mm;
             configure_or_raise(mm, p, dt);
             return mm;
           }),
           py::arg("params"), py::arg("dt"))
      .def("configure", [](M& mm, const P& p, double dt) { configure_or_raise(mm, p, dt); }, py::arg("params"),
           py::arg("dt"), "Validate and adopt params at sample period dt [s]; ValueError names the bad field.")
      .def(
          "start_run",
          [](M& mm, const py::object& seed, const py::object& realization, const py::object& sensor) {
            mm.start_run(u64_arg(seed, "seed"), u64_arg(realization, "realization"), sensor_arg(sensor));
          },
          py::arg("seed"), py::arg("realization"), py::arg("sensor"),
          "Start realization `realization` of study `seed` for `sensor` ('gyro' | 'accel').")
      .def(
          "corrupt_increment",
          [](M& mm, const py::object& v, const py::object& dv) {
            const Vd x = row3(checked(v, "dx", 3, -1), 0);
            return vec_out(dv.is_none() ? mm.corrupt_increment(x) : mm.corrupt_increment(x, row3(checked(dv, "dv", 3, -1), 0)));
          },
          py::arg("dx"), py::arg("dv") = py::none(),
          "One sample, increment form: (3,) true increment [unit*s] -> measured; dv (3,) the true\n"
          "specific-force increment [m/s] for the gyro's g-sensitivity G*dv (None: no G term).")
      .def(
          "corrupt_rate",
          [](M& mm, const py::object& v, const py::object& f) {
            const Vd x = row3(checked(v, "x", 3, -1), 0);
            return vec_out(f.is_none() ? mm.corrupt_rate(x) : mm.corrupt_rate(x, row3(checked(f, "f", 3, -1), 0)));
          },
          py::arg("x"), py::arg("f") = py::none(),
          "One sample, rate form: (3,) true rate [unit] -> measured; f (3,) the true specific force\n"
          "[m/s^2] for the gyro's g-sensitivity G*f (None: no G term).")
      .def(
          "corrupt_increments",
          [](M& mm, const py::object& x, const py::object& dv) { return corrupt_array(mm, x, "dx", true, dv, "dv"); },
          py::arg("dx"), py::arg("dv") = py::none(),
          "(N, 3) true increments -> (N, 3) measured, continuing the current run; dv (N, 3) the true\n"
          "specific-force increments for the gyro's g-sensitivity (None: no G term).")
      .def(
          "corrupt_rates",
          [](M& mm, const py::object& x, const py::object& f) { return corrupt_array(mm, x, "x", false, f, "f"); },
          py::arg("x"), py::arg("f") = py::none(),
          "(N, 3) true rates -> (N, 3) measured, continuing the current run; f (N, 3) the true specific\n"
          "force for the gyro's g-sensitivity (None: no G term).")
      .def("is_zero", &M::is_zero, "True when no term is on (output = input).")
      .def_property_readonly("params", &M::params)
      .def_property_readonly("dt", &M::dt)
      .def_property_readonly("samples", &M::samples)
      .def_property_readonly("turn_on_bias", [](const M& mm) { return vec_out(mm.turn_on_bias()); })
      .def_property_readonly("scale_factor", [](const M& mm) { return vec_out(mm.scale_factor()); })
      .def_property_readonly("misalignment", [](const M& mm) { return mat_out(mm.misalignment()); })
      .def_property_readonly("sensor_matrix", [](const M& mm) { return mat_out(mm.sensor_matrix()); })
      .def_property_readonly("g_sensitivity", [](const M& mm) { return mat_out(mm.g_sensitivity()); })
      .def_property_readonly("random_walk_state", [](const M& mm) { return vec_out(mm.random_walk_state()); })
      .def_property_readonly("gauss_markov_state", [](const M& mm) { return vec_out(mm.gauss_markov_state()); })
      .def_property_readonly("quantization_residual", [](const M& mm) { return vec_out(mm.quantization_residual()); });

  m.def(
      "corrupt",
      [](const py::object& truth, const P& params, double dt, const py::object& seed, const py::object& realization,
         const py::object& sensor, const std::string& form, const py::object& specific_force) {
        const bool inc = form_arg(form);
        M mm;
        configure_or_raise(mm, params, checked_scalar(dt, "dt", true));
        mm.start_run(u64_arg(seed, "seed"), u64_arg(realization, "realization"), sensor_arg(sensor));
        return corrupt_array(mm, truth, "truth", inc, specific_force, "specific_force");
      },
      py::arg("truth"), py::arg("params"), py::arg("dt"), py::arg("seed") = 0, py::arg("realization") = 0,
      py::arg("sensor") = "gyro", py::arg("form") = "increment", py::arg("specific_force") = py::none(), R"doc(
Corrupt a truth array with one realization of a sensor triad's errors.

Parameters
----------
truth : (N, 3) float64 ndarray
    True increments [unit*s] (form="increment") or rates [unit] (form="rate") per sample.
params : SensorErrorParams
    SI parameters (see sins.sensor_params for datasheet units).
dt : float
    Sample period T0 [s].
seed, realization : int
    Master seed and realization index of the random streams.
sensor : {'gyro', 'accel'} or SensorId
    Which stream family (the same seed gives independent gyro and accel errors).
form : {'increment', 'rate'}
specific_force : (N, 3) float64 ndarray, optional
    The true specific force of the same samples (increments [m/s] or rates [m/s^2], as `form`),
    for a gyro's g-sensitivity G*f; required when params has a g-sensitivity.

Returns
-------
(N, 3) float64 ndarray
    Measured increments or rates.
)doc");
}

}  // namespace sins_py
