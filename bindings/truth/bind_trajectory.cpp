// bindings/truth/bind_trajectory.cpp — the launch-vehicle truth model (sins/truth/launch_vehicle.hpp) and its
// building blocks (atmosphere, orbit elements, pad IMU truth).
//
// LaunchVehicleParams is exposed as a flat object: the C++ nested names (site.latitude,
// stage1.thrust, control.damping, atmosphere.scale_height) become site_latitude, stage1_thrust,
// control_damping, atmosphere_scale_height. Every error raises ValueError/TypeError whose message
// starts with that flat field name. Quaternions are (w, x, y, z); all values SI.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "bind_common.hpp"
#include "truth/launch_arg.hpp"
#include "sins/truth/atmosphere.hpp"
#include "sins/truth/launch_vehicle.hpp"
#include "sins/truth/orbit.hpp"

namespace sins_py {
namespace {

using P = sins::LaunchVehicleParams<double>;
using Sol = sins::LaunchVehicleSolution<double>;
using Vd = sins::Vec3<double>;

std::string flat(const std::string& field) {
  std::string s = field;
  for (char& c : s)
    if (c == '.') c = '_';
  return s;
}

double number_arg(const py::handle& v, const char* name) {
  if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v) ||
                                         py::hasattr(v, "__float__")))
    throw py::type_error(std::string(name) + ": expected a number, got " +
                         std::string(py::str(py::type::of(v).attr("__name__"))));
  return py::cast<double>(py::float_(py::reinterpret_borrow<py::object>(v)));
}

Vd vec3_like(const py::handle& v, const char* name) {
  py::object a;
  try {
    a = py::module_::import("numpy").attr("asarray")(v, py::arg("dtype") = "float64");
  } catch (py::error_already_set&) {
    throw py::type_error(std::string(name) + ": expected 3 numbers");
  }
  array_d arr = require_float64(a, name);
  require_shape(arr, name, 3, -1);
  return {arr.data()[0], arr.data()[1], arr.data()[2]};
}

sins::AtmosphereModel atmosphere_model_arg(const std::string& s) {
  if (s == "none") return sins::AtmosphereModel::none;
  if (s == "exponential") return sins::AtmosphereModel::exponential;
  if (s == "us_standard_1976" || s == "us76") return sins::AtmosphereModel::us_standard_1976;
  throw py::value_error("atmosphere_model: expected 'none', 'exponential' or 'us_standard_1976', got '" + s + "'");
}

// The flat fields: name → (getter, setter) on P, plus a one-line doc with the unit.
struct Field {
  const char* name;
  const char* doc;
  std::function<py::object(const P&)> get;
  std::function<void(P&, const py::handle&)> set;
};

template <class Getter>
Field scalar_field(const char* name, const char* doc, Getter ref) {
  return {name, doc, [ref](const P& p) { return py::object(py::float_(ref(const_cast<P&>(p)))); },
          [ref, name](P& p, const py::handle& v) { ref(p) = number_arg(v, name); }};
}

template <class Getter>
Field vec_field(const char* name, const char* doc, Getter ref) {
  return {name, doc, [ref](const P& p) { return py::object(vec_out(ref(const_cast<P&>(p)))); },
          [ref, name](P& p, const py::handle& v) { ref(p) = vec3_like(v, name); }};
}

template <class Getter>
Field int_field(const char* name, const char* doc, Getter ref) {
  return {name, doc, [ref](const P& p) { return py::object(py::int_(ref(const_cast<P&>(p)))); },
          [ref, name](P& p, const py::handle& v) {
            if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v))
              throw py::type_error(std::string(name) + ": expected an integer");
            ref(p) = py::cast<int>(v);
          }};
}

const std::vector<Field>& fields() {
  static const std::vector<Field> f = [] {
    std::vector<Field> v;
    v.push_back(scalar_field("site_latitude", "geocentric launch latitude phi [rad] (geocentric; geodetic when site_geodetic), |phi| <= pi/2",
                             [](P& p) -> double& { return p.site.latitude; }));
    v.push_back(scalar_field("site_azimuth", "launch azimuth A from north, clockwise [rad]",
                             [](P& p) -> double& { return p.site.azimuth; }));
    v.push_back(scalar_field("site_altitude", "pad height above R_E [m]", [](P& p) -> double& { return p.site.altitude; }));
    v.push_back(scalar_field("site_longitude", "launch longitude lambda [rad], east positive (geodetic sites)",
                             [](P& p) -> double& { return p.site.longitude; }));
    v.push_back({"site_geodetic", "False: the paper's spherical site (geocentric latitude, up = radius, height above R_E); "
                 "True: a WGS 84 site (geodetic latitude, up = ellipsoid normal, height above the ellipsoid)",
                 [](const P& p) { return py::object(py::bool_(p.site.geodetic)); },
                 [](P& p, const py::handle& x) {
                   if (!py::isinstance<py::bool_>(x)) throw py::type_error("site_geodetic: expected a bool");
                   p.site.geodetic = py::cast<bool>(x);
                 }});
    v.push_back({"gravity_model", "'central' (default), 'j2' or 'wgs84'; the spin axis comes from the site (the SINS must use the same)",
                 [](const P& p) { return py::object(py::str(sins::to_string(p.gravity_model))); },
                 [](P& p, const py::handle& x) {
                   if (!py::isinstance<py::str>(x)) throw py::type_error("gravity_model: expected a str");
                   const std::string s = py::cast<std::string>(x);
                   if (!sins::gravity_kind_from_string(s.c_str(), &p.gravity_model))
                     throw py::value_error("gravity_model: expected 'central', 'j2' or 'wgs84', got '" + s + "'");
                 }});
    v.push_back({"atmosphere_model", "'us_standard_1976' (default), 'exponential' or 'none' (drag off)",
                 [](const P& p) { return py::object(py::str(sins::to_string(p.atmosphere.model))); },
                 [](P& p, const py::handle& x) {
                   if (!py::isinstance<py::str>(x)) throw py::type_error("atmosphere_model: expected a str");
                   p.atmosphere.model = atmosphere_model_arg(py::cast<std::string>(x));
                 }});
    v.push_back(scalar_field("atmosphere_surface_density", "rho0 of the exponential model [kg/m^3]",
                             [](P& p) -> double& { return p.atmosphere.surface_density; }));
    v.push_back(scalar_field("atmosphere_scale_height", "H of the exponential model [m]",
                             [](P& p) -> double& { return p.atmosphere.scale_height; }));
    v.push_back(scalar_field("drag_coefficient", "C_D [-]", [](P& p) -> double& { return p.drag_coefficient; }));
    v.push_back(scalar_field("reference_area", "drag reference area A [m^2]", [](P& p) -> double& { return p.reference_area; }));
    for (int s = 1; s <= 2; ++s) {
      auto st = [s](P& p) -> sins::StageParams<double>& { return s == 1 ? p.stage1 : p.stage2; };
      const bool one = s == 1;
      v.push_back(scalar_field(one ? "stage1_thrust" : "stage2_thrust", "thrust T [N]",
                               [st](P& p) -> double& { return st(p).thrust; }));
      v.push_back(scalar_field(one ? "stage1_isp" : "stage2_isp", "specific impulse I_sp [s]",
                               [st](P& p) -> double& { return st(p).isp; }));
      v.push_back(scalar_field(one ? "stage1_dry_mass" : "stage2_dry_mass", "dry mass [kg]",
                               [st](P& p) -> double& { return st(p).dry_mass; }));
      v.push_back(vec_field(one ? "stage1_radius_of_gyration" : "stage2_radius_of_gyration",
                            "radii of gyration (x, y, z) of the stack [m], J = m diag(k^2)",
                            [st](P& p) -> Vd& { return st(p).radius_of_gyration; }));
      v.push_back(vec_field(one ? "stage1_thrust_torque_arm" : "stage2_thrust_torque_arm",
                            "thrust-line moment arm d_S [m], disturbance torque T d_S",
                            [st](P& p) -> Vd& { return st(p).thrust_torque_arm; }));
    }
    v.push_back(scalar_field("vertical_rise_end", "t_v, end of the vertical rise [s]",
                             [](P& p) -> double& { return p.vertical_rise_end; }));
    v.push_back(scalar_field("stage1_cutoff", "t_1, end of stage-1 full thrust and of the pitch-over [s]",
                             [](P& p) -> double& { return p.stage1_cutoff; }));
    v.push_back(scalar_field("stage1_tail_off", "stage-1 thrust decay duration [s] (separation at its end)",
                             [](P& p) -> double& { return p.stage1_tail_off; }));
    v.push_back(scalar_field("coast", "separation to stage-2 ignition [s]", [](P& p) -> double& { return p.coast; }));
    v.push_back(scalar_field("stage2_thrust_rise", "stage-2 thrust build-up duration [s]",
                             [](P& p) -> double& { return p.stage2_thrust_rise; }));
    v.push_back(scalar_field("cutoff_time", "t_f, stage-2 cutoff = end of the trajectory [s]",
                             [](P& p) -> double& { return p.cutoff_time; }));
    v.push_back(scalar_field("target_altitude",
                             "insertion (perigee) altitude above R_E [m]; a circular orbit when target_apogee_altitude = 0",
                             [](P& p) -> double& { return p.target_altitude; }));
    v.push_back(scalar_field("target_apogee_altitude",
                             "apogee altitude above R_E [m] of an elliptic target inserted at perigee (0 = circular)",
                             [](P& p) -> double& { return p.target_apogee_altitude; }));
    v.push_back(vec_field("control_natural_frequency", "attitude loop omega_n per body axis (x, y, z) [rad/s]",
                          [](P& p) -> Vd& { return p.control.natural_frequency; }));
    v.push_back(vec_field("control_damping", "attitude loop damping per body axis [-]",
                          [](P& p) -> Vd& { return p.control.damping; }));
    v.push_back(scalar_field("control_actuator_time_constant", "actuator lag tau [s] (0 = ideal)",
                             [](P& p) -> double& { return p.control.actuator_time_constant; }));
    v.push_back(scalar_field("coning_rate_amplitude", "optional coning vibration amplitude [rad/s] (0 = off)",
                             [](P& p) -> double& { return p.coning_rate_amplitude; }));
    v.push_back(scalar_field("coning_frequency", "coning vibration frequency [Hz]",
                             [](P& p) -> double& { return p.coning_frequency; }));
    v.push_back(scalar_field("pitch_guess", "initial guess of the pitch at staging [rad]",
                             [](P& p) -> double& { return p.pitch_guess; }));
    v.push_back(scalar_field("steering_rate_guess", "initial guess of the linear-tangent rate b [1/s]",
                             [](P& p) -> double& { return p.steering_rate_guess; }));
    v.push_back(scalar_field("payload_guess", "initial guess of the payload mass [kg]",
                             [](P& p) -> double& { return p.payload_guess; }));
    v.push_back(int_field("max_iterations", "Newton iterations of the targeting", [](P& p) -> int& { return p.max_iterations; }));
    v.push_back(scalar_field("solve_dt", "integration step of the targeting runs [s]", [](P& p) -> double& { return p.solve_dt; }));
    v.push_back(int_field("substeps", "RK4 steps per output sample", [](P& p) -> int& { return p.substeps; }));
    return v;
  }();
  return f;
}

[[noreturn]] void raise_solution(const Sol& s) {
  const std::string field = s.field.empty() ? std::string("launch_vehicle") : flat(s.field);
  throw py::value_error(field + ": " + (s.message.empty() ? std::string(sins::to_string(s.status)) : s.message));
}

py::dict solution_dict(const Sol& s) {
  py::dict d;
  const double r2d = 180.0 / sins::Constants<double>::pi();
  d["pitch_at_staging"] = s.pitch_at_staging;
  d["pitch_at_staging_deg"] = s.pitch_at_staging * r2d;
  d["steering_rate"] = s.steering_rate;
  d["payload_mass"] = s.payload_mass;
  d["iterations"] = s.iterations;
  d["altitude_error"] = s.altitude_error;
  d["flight_path_angle"] = s.flight_path_angle;
  d["flight_path_angle_deg"] = s.flight_path_angle * r2d;
  d["speed_error"] = s.speed_error;
  d["orbit_radius"] = s.cutoff.radius;
  d["orbit_altitude"] = s.cutoff.altitude;
  d["orbit_speed"] = s.cutoff.speed;
  d["orbit_circular_speed"] = s.cutoff.circular_speed;
  d["orbit_semi_major_axis"] = s.cutoff.semi_major_axis;
  d["orbit_eccentricity"] = s.cutoff.eccentricity;
  d["orbit_inclination"] = s.cutoff.inclination;
  d["orbit_inclination_deg"] = s.cutoff.inclination * r2d;
  d["orbit_periapsis_altitude"] = s.cutoff.periapsis_altitude;
  d["orbit_apoapsis_altitude"] = s.cutoff.apoapsis_altitude;
  d["integration_dt"] = s.integration_dt;
  d["liftoff_mass"] = s.liftoff_mass;
  d["liftoff_thrust_to_weight"] = s.liftoff_thrust_to_weight;
  d["stage1_propellant"] = s.stage1_propellant;
  d["stage2_propellant"] = s.stage2_propellant;
  d["separation_time"] = s.separation_time;
  d["stage2_ignition_time"] = s.stage2_ignition_time;
  d["final_mass"] = s.final_mass;
  d["min_mass"] = s.min_mass;
  d["max_axial_load"] = s.max_axial_load;
  d["max_axial_load_g"] = s.max_axial_load / sins::Constants<double>::g0();
  d["max_axial_load_time"] = s.max_axial_load_time;
  d["max_dynamic_pressure"] = s.max_dynamic_pressure;
  d["max_dynamic_pressure_time"] = s.max_dynamic_pressure_time;
  d["max_body_rate"] = s.max_body_rate;
  return d;
}

array_d rows3(const std::vector<Vd>& v) {
  array_d a = new_array(py::ssize_t(v.size()), 3);
  double* p = a.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) p[3 * i + std::size_t(k)] = v[i][k];
  return a;
}

const P& params_arg(const py::handle& obj) {
  if (!py::isinstance<P>(obj))
    throw py::type_error("params: expected a sins.LaunchVehicleParams, got " +
                         std::string(py::str(py::type::of(obj).attr("__name__"))));
  return *py::cast<const P*>(obj);
}

}  // namespace

const P& launch_params_arg(const py::handle& obj) { return params_arg(obj); }
py::dict launch_solution_dict(const Sol& s) { return solution_dict(s); }
[[noreturn]] void raise_launch_solution(const Sol& s) { raise_solution(s); }

py::dict truth_dict(const sins::TruthTrajectory<double>& tr) {
  py::dict d;
  const py::ssize_t n = py::ssize_t(tr.size());
  array_d t = new_array(n, -1);
  std::copy(tr.t.begin(), tr.t.end(), t.mutable_data());
  d["t"] = t;
  d["dt"] = tr.dt;
  d["R_B"] = rows3(tr.R_B);
  d["V_B"] = rows3(tr.V_B);
  array_d q = new_array(n, 4);
  double* qp = q.mutable_data();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& qi = tr.q_B_S[std::size_t(i)];
    qp[4 * i] = qi.w();
    qp[4 * i + 1] = qi.x();
    qp[4 * i + 2] = qi.y();
    qp[4 * i + 3] = qi.z();
  }
  d["q_B_S"] = q;
  d["omega_S"] = rows3(tr.omega_S);
  d["f_S"] = rows3(tr.f_S);
  array_d e = new_array(n, 3);
  double* ep = e.mutable_data();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& ei = tr.euler[std::size_t(i)];
    ep[3 * i] = ei.pitch;
    ep[3 * i + 1] = ei.yaw;
    ep[3 * i + 2] = ei.roll;
  }
  d["euler"] = e;
  d["dtheta_S"] = rows3(tr.dtheta_S);
  d["dv_S"] = rows3(tr.dv_S);
  return d;
}

void bind_trajectory(py::module_& m) {
  py::class_<P> cls(m, "LaunchVehicleParams", R"doc(
Scenario parameters of the launch-vehicle truth model (C++ sins::LaunchVehicleParams<double>).

Defaults are the seed paper's scenario: a light two-stage vehicle (~65 t at lift-off) from
latitude 45 deg, azimuth 90 deg, cutoff at 500 s on a 360 km circular orbit, US76 drag, central
gravity. Attributes are the C++ fields with '.' written '_' (site_latitude, stage1_thrust,
control_damping, ...), all SI (rad, m, s, kg, N). ``fields()`` lists them with their units;
``to_dict()`` returns them all. Keyword arguments of the constructor set fields by name.
)doc");
  cls.def(py::init([](const py::kwargs& kw) {
            P p;
            for (const auto& item : kw) {
              const std::string key = py::cast<std::string>(item.first);
              bool found = false;
              for (const Field& f : fields())
                if (key == f.name) {
                  f.set(p, item.second);
                  found = true;
                  break;
                }
              if (!found) throw py::type_error(key + ": unknown LaunchVehicleParams field");
            }
            return p;
          }),
          "LaunchVehicleParams(**fields): defaults overridden by the given fields (TypeError on an unknown name).");
  for (const Field& f : fields()) {
    const Field* fp = &f;
    cls.def_property(
        f.name, [fp](const P& p) { return fp->get(p); }, [fp](P& p, const py::object& v) { fp->set(p, v); }, f.doc);
  }
  cls.def_static(
      "fields",
      [] {
        py::dict d;
        for (const Field& f : fields()) d[f.name] = f.doc;
        return d;
      },
      "{field name: description with unit} of every parameter.");
  cls.def(
      "to_dict",
      [](const P& p) {
        py::dict d;
        for (const Field& f : fields()) d[f.name] = f.get(p);
        return d;
      },
      "All parameters as a dict (vectors as (3,) float64 arrays).");
  cls.def(
      "validate",
      [](const P& p) {
        const char* what = "";
        if (p.validate(&what) != sins::Status::ok) throw py::value_error(flat(what) + ": invalid value");
      },
      "Raise ValueError naming the first invalid field (the C++ configuration-time validation).");
  cls.def("__repr__", [](const P& p) {
    return "LaunchVehicleParams(site_latitude=" + std::to_string(p.site.latitude) +
           ", site_azimuth=" + std::to_string(p.site.azimuth) + ", target_altitude=" +
           std::to_string(p.target_altitude) + ", ...)";
  });

  m.def(
      "solve_launch",
      [](const py::object& params) {
        const P p = params_arg(params);
        Sol s;
        sins::Status st;
        {
          py::gil_scoped_release release;
          st = sins::solve_launch(p, &s);
        }
        if (st != sins::Status::ok) raise_solution(s);
        return solution_dict(s);
      },
      py::arg("params"), R"doc(
Solve the steering (pitch at staging, linear-tangent rate) and the payload so that the vehicle
is on the target orbit at cutoff, circular or at perigee of an elliptic one (target_apogee_altitude)
(Newton on coarse truth runs; GIL released).

Returns
-------
dict: the solved parameters, the cutoff orbit (orbit_*), the residuals altitude_error [m],
flight_path_angle [rad], speed_error [m/s], and the run's figures (liftoff_mass [kg],
max_axial_load [m/s^2], max_dynamic_pressure [Pa], separation_time [s], ...).

Raises
------
ValueError "<field>: <reason>" for an invalid parameter or an unreachable target orbit.
)doc");

  m.def(
      "launch_vehicle_truth",
      [](const py::object& params, double dt) {
        const P p = params_arg(params);
        if (!std::isfinite(dt) || !(dt > 0)) throw py::value_error("dt: must be a finite number > 0, got " + std::to_string(dt));
        sins::TruthTrajectory<double> tr;
        Sol s;
        sins::Status st;
        {
          py::gil_scoped_release release;
          st = sins::launch_vehicle_truth(p, dt, &tr, &s);
        }
        if (st != sins::Status::ok) raise_solution(s);
        py::dict d = truth_dict(tr);
        d["solution"] = solution_dict(s);
        // The truth's gravity model, to configure the SINS identically (no default spin axis).
        d["gravity_model"] = sins::to_string(p.gravity_model);
        d["spin_axis_B"] = vec_out(p.site.spin_axis_B());
        return d;
      },
      py::arg("params"), py::arg("dt") = 0.005, R"doc(
Solve the scenario and generate its truth trajectory sampled every dt (GIL released).

Parameters
----------
params : LaunchVehicleParams
dt : float
    Sample period T0 [s]; cutoff_time / dt must be an integer (default 0.005: 100 001 samples).

Returns
-------
dict with t (n,) [s], dt [s], R_B, V_B (n, 3) [m, m/s], q_B_S (n, 4) (w, x, y, z),
omega_S (n, 3) [rad/s], f_S (n, 3) [m/s^2] (specific force), euler (n, 3) (pitch, yaw, roll)
[rad], dtheta_S, dv_S (n-1, 3) [rad, m/s] exact integrals of omega_S, f_S over each sample, and
solution (dict, see solve_launch; its figures come from this run).

Raises
------
ValueError "<field>: <reason>" (bad parameter, unreachable orbit, dt not dividing cutoff_time).
)doc");

  m.def(
      "pad_imu_truth",
      [](const py::object& params) {
        const P p = params_arg(params);
        const auto pad = sins::pad_imu_truth(p);
        py::dict d;
        array_d q = new_array(4, -1);
        q.mutable_data()[0] = pad.q_B_S.w();
        q.mutable_data()[1] = pad.q_B_S.x();
        q.mutable_data()[2] = pad.q_B_S.y();
        q.mutable_data()[3] = pad.q_B_S.z();
        d["q_B_S"] = q;
        d["omega_S"] = vec_out(pad.omega_S);
        d["f_S"] = vec_out(pad.f_S);
        return d;
      },
      py::arg("params"),
      "IMU truth on the pad before lift-off: dict q_B_S (4,), omega_S (3,) = C_S_B Omega_E [rad/s], "
      "f_S (3,) = C_S_B (Omega x (Omega x R) - g(R)) [m/s^2].");

  m.def(
      "atmosphere_state",
      [](const py::object& h_obj, const std::string& model, double surface_density, double scale_height) {
        sins::Atmosphere<double> atm;
        atm.model = atmosphere_model_arg(model);
        atm.surface_density = checked_scalar(surface_density, "surface_density", false, true);
        atm.scale_height = checked_scalar(scale_height, "scale_height", true);
        py::object ha = py::module_::import("numpy").attr("asarray")(h_obj, py::arg("dtype") = "float64");
        array_d h = require_float64(ha, "h");
        require_finite(h, "h");
        py::dict d;
        const char* keys[4] = {"density", "pressure", "temperature", "speed_of_sound"};
        std::vector<py::ssize_t> shape(h.shape(), h.shape() + h.ndim());
        array_d out[4] = {array_d(shape), array_d(shape), array_d(shape), array_d(shape)};
        for (py::ssize_t i = 0; i < h.size(); ++i) {
          const auto s = atm.at(h.data()[i]);
          out[0].mutable_data()[i] = s.density;
          out[1].mutable_data()[i] = s.pressure;
          out[2].mutable_data()[i] = s.temperature;
          out[3].mutable_data()[i] = s.speed_of_sound;
        }
        for (int k = 0; k < 4; ++k) d[keys[k]] = out[k];
        return d;
      },
      py::arg("h"), py::arg("model") = "us_standard_1976", py::arg("surface_density") = 1.225,
      py::arg("scale_height") = 7200.0,
      "Atmosphere at geometric altitudes h [m] (any shape): dict density [kg/m^3], pressure [Pa], temperature [K], "
      "speed_of_sound [m/s]. model: 'us_standard_1976' (US76 to 86 km, isothermal above), 'exponential' "
      "(rho0 exp(-h/H)) or 'none'.");

  m.def(
      "orbit_elements",
      [](const py::object& R, const py::object& V, const py::object& u) {
        const array_d Ra = checked(R, "R_B", 3, -1), Va = checked(V, "V_B", 3, -1), ua = checked(u, "spin_axis_B", 3, -1);
        const Vd r(Ra.data()[0], Ra.data()[1], Ra.data()[2]);
        if (!(r.norm() > 0)) throw py::value_error("R_B: must be non-zero");
        Vd axis(ua.data()[0], ua.data()[1], ua.data()[2]);
        if (!(axis.norm() > 0)) throw py::value_error("spin_axis_B: must be non-zero");
        const auto o = sins::orbit_elements<double>(r, Vd(Va.data()[0], Va.data()[1], Va.data()[2]), axis.normalized());
        py::dict d;
        d["radius"] = o.radius;
        d["altitude"] = o.altitude;
        d["speed"] = o.speed;
        d["circular_speed"] = o.circular_speed;
        d["flight_path_angle"] = o.flight_path_angle;
        d["specific_energy"] = o.specific_energy;
        d["semi_major_axis"] = o.semi_major_axis;
        d["eccentricity"] = o.eccentricity;
        d["inclination"] = o.inclination;
        d["periapsis_altitude"] = o.periapsis_altitude;
        d["apoapsis_altitude"] = o.apoapsis_altitude;
        return d;
      },
      py::arg("R_B"), py::arg("V_B"), py::arg("spin_axis_B"),
      "Osculating two-body elements of (R_B (3,) [m], V_B (3,) [m/s]); spin_axis_B (3,) defines the equator. "
      "dict radius, altitude [m], speed, circular_speed [m/s], flight_path_angle, inclination [rad], "
      "semi_major_axis, periapsis_altitude, apoapsis_altitude [m], eccentricity, specific_energy [m^2/s^2].");
}

}  // namespace sins_py
