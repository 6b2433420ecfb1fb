// bindings/flight/bind_earth.cpp — WGS 84, geodetic ↔ ECEF, NED, roll/pitch/yaw, the base frame
// and static alignment (flight/wgs84.hpp, geodetic.hpp, earth_frames.hpp, alignment.hpp),
// vectorised over rows: (N,) angles [rad], heights [m]; (N, 3) vectors; (N, 4) quaternions (w, x, y, z).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <string>

#include "bind_common.hpp"
#include "sins/sins.hpp"

namespace sins_py {
namespace {

using Vd = sins::Vec3<double>;
using Qd = sins::Quat<double>;
using Frame = sins::BaseFrame<double>;

array_d col1(const py::handle& o, const char* name, py::ssize_t n) { return checked(o, name, n, -1); }

void check_lat(const array_d& lat, const char* name) {
  for (py::ssize_t i = 0; i < lat.shape(0); ++i)
    if (!(std::abs(lat.data()[i]) <= sins::Constants<double>::pi() / 2))
      throw py::value_error(std::string(name) + ": row " + std::to_string(i) + ": latitude " +
                            std::to_string(lat.data()[i]) + " rad is outside [-pi/2, pi/2]");
}

Qd quat_row(const array_d& q, py::ssize_t i, const char* name) {
  const double* p = q.data() + 4 * i;
  const Qd x(p[0], p[1], p[2], p[3]);
  if (!sins::is_unit_quaternion(x))
    throw py::value_error(std::string(name) + ": row " + std::to_string(i) + " is not a unit quaternion");
  return x;
}

array_d times_arg(const py::handle& t, py::ssize_t n) {
  array_d a = require_float64(t, "t");
  if (a.ndim() == 0) {
    array_d b = new_array(n, -1);
    for (py::ssize_t i = 0; i < n; ++i) b.mutable_data()[i] = *a.data();
    require_finite(b, "t");
    return b;
  }
  return checked(t, "t", n, -1);
}

}  // namespace

void bind_earth(py::module_& m) {
  py::dict w;
  w["a"] = sins::Wgs84<double>::a();
  w["f"] = sins::Wgs84<double>::f();
  w["b"] = sins::Wgs84<double>::b();
  w["e2"] = sins::Wgs84<double>::e2();
  w["gm"] = sins::Wgs84<double>::gm();
  w["omega"] = sins::Wgs84<double>::omega();
  w["gamma_equator"] = sins::Wgs84<double>::gamma_equator();
  w["gamma_pole"] = sins::Wgs84<double>::gamma_pole();
  w["j4"] = sins::Wgs84Zonal<double>::j4();
  w["j6"] = sins::Wgs84Zonal<double>::j6();
  w["j8"] = sins::Wgs84Zonal<double>::j8();
  m.attr("wgs84") = w;

  m.def("ecef_from_geodetic",
        [](const py::object& lat_o, const py::object& lon_o, const py::object& h_o) {
          array_d lat = checked(lat_o, "lat", -1, -1);
          const py::ssize_t n = lat.shape(0);
          array_d lon = col1(lon_o, "lon", n), h = col1(h_o, "height", n);
          check_lat(lat, "lat");
          array_d out = new_array(n, 3);
          for (py::ssize_t i = 0; i < n; ++i)
            put3(out, i, sins::ecef_from_geodetic<double>({lat.data()[i], lon.data()[i], h.data()[i]}));
          return out;
        },
        py::arg("lat"), py::arg("lon"), py::arg("height"),
        "ECEF position r_E (N, 3) [m] of geodetic lat, lon (N,) [rad] and height (N,) [m] on WGS 84.");
  m.def("geodetic_from_ecef",
        [](const py::object& r_o) {
          array_d r = checked(r_o, "r_E", -1, 3);
          const py::ssize_t n = r.shape(0);
          for (py::ssize_t i = 0; i < n; ++i)
            if (!(row3(r, i).norm() > 1e5))
              throw py::value_error("r_E: row " + std::to_string(i) + " is within 100 km of the Earth's centre");
          array_d lat = new_array(n, -1), lon = new_array(n, -1), h = new_array(n, -1);
          for (py::ssize_t i = 0; i < n; ++i) {
            const auto g = sins::geodetic_from_ecef(row3(r, i));
            lat.mutable_data()[i] = g.lat, lon.mutable_data()[i] = g.lon, h.mutable_data()[i] = g.height;
          }
          py::dict d;
          d["lat"] = lat, d["lon"] = lon, d["height"] = h;
          return d;
        },
        py::arg("r_E"),
        "Geodetic coordinates of ECEF positions r_E (N, 3) [m]: dict lat, lon [rad], height [m] (N,) "
        "(Bowring, two passes).");
  m.def("ecef_from_ned_matrix",
        [](const py::object& lat_o, const py::object& lon_o) {
          array_d lat = checked(lat_o, "lat", -1, -1);
          const py::ssize_t n = lat.shape(0);
          array_d lon = col1(lon_o, "lon", n);
          check_lat(lat, "lat");
          array_d out(std::vector<py::ssize_t>{n, 3, 3});
          for (py::ssize_t i = 0; i < n; ++i) {
            const sins::Mat3<double> C = sins::ecef_from_ned_matrix(lat.data()[i], lon.data()[i]);
            for (int r = 0; r < 3; ++r)
              for (int c = 0; c < 3; ++c) out.mutable_data()[9 * i + 3 * r + c] = C(r, c);
          }
          return out;
        },
        py::arg("lat"), py::arg("lon"), "C_E_N (N, 3, 3): NED -> ECEF at geodetic lat, lon (N,) [rad].");
  m.def("quat_from_rpy",
        [](const py::object& rpy_o) {
          array_d a = checked(rpy_o, "rpy", -1, 3);
          array_d out = new_array(a.shape(0), 4);
          for (py::ssize_t i = 0; i < a.shape(0); ++i) {
            const Vd r = row3(a, i);
            put4(out, i, sins::quat_from_rpy<double>({r[0], r[1], r[2]}));
          }
          return out;
        },
        py::arg("rpy"), "q_N_S (N, 4) (w, x, y, z) of roll, pitch, yaw (N, 3) [rad] (z-y-x, NED -> body).");
  m.def("rpy_from_quat",
        [](const py::object& q_o) {
          array_d q = checked(q_o, "q_N_S", -1, 4);
          array_d out = new_array(q.shape(0), 3);
          for (py::ssize_t i = 0; i < q.shape(0); ++i) {
            const auto r = sins::rpy_from_quat(quat_row(q, i, "q_N_S"));
            put3(out, i, Vd(r.roll, r.pitch, r.yaw));
          }
          return out;
        },
        py::arg("q_N_S"), "roll, pitch, yaw (N, 3) [rad] of q_N_S (N, 4); at gimbal lock roll = 0.");

  py::class_<Frame>(m, "BaseFrame",
                    "Inertial base frame B of an Earth-referenced run (earth_frames.hpp): equal at its epoch to "
                    "the site's (x along the azimuth, y up along the geodetic normal, z = x cross y) frame; "
                    "C_B_E(t) = C_B_E0 Rz(Omega (t - epoch)).")
      .def_static(
          "at_site",
          [](double lat, double lon, double azimuth, double epoch) {
            checked_scalar(lat, "lat");
            checked_scalar(lon, "lon");
            checked_scalar(azimuth, "azimuth");
            checked_scalar(epoch, "epoch");
            if (!(std::abs(lat) <= sins::Constants<double>::pi() / 2))
              throw py::value_error("lat: " + std::to_string(lat) + " rad is outside [-pi/2, pi/2]");
            return Frame::at_site(lat, lon, azimuth, epoch);
          },
          py::arg("lat"), py::arg("lon"), py::arg("azimuth") = 0.0, py::arg("epoch") = 0.0,
          "B of a site at geodetic lat, lon [rad], azimuth [rad] from north, epoch [s].")
      .def_property_readonly("C_B_E0", [](const Frame& f) {
        array_d out(std::vector<py::ssize_t>{3, 3});
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) out.mutable_data()[3 * r + c] = f.C_B_E0(r, c);
        return out;
      })
      .def_readonly("epoch", &Frame::epoch)
      .def("spin_axis_B", [](const Frame& f) {
        array_d a = new_array(3, -1);
        put3(a, 0, f.spin_axis_B());
        return a;
      }, "Earth's spin axis in B (3,), unit.")
      .def("R_B_from_ecef",
           [](const Frame& f, const py::object& r_o, const py::object& t_o) {
             array_d r = checked(r_o, "r_E", -1, 3);
             array_d t = times_arg(t_o, r.shape(0));
             array_d out = new_array(r.shape(0), 3);
             for (py::ssize_t i = 0; i < r.shape(0); ++i) put3(out, i, f.R_B_from_ecef(row3(r, i), t.data()[i]));
             return out;
           },
           py::arg("r_E"), py::arg("t"), "R_B (N, 3) of ECEF positions r_E (N, 3) at times t (N,) or scalar [s].")
      .def("ecef_from_R_B",
           [](const Frame& f, const py::object& r_o, const py::object& t_o) {
             array_d r = checked(r_o, "R_B", -1, 3);
             array_d t = times_arg(t_o, r.shape(0));
             array_d out = new_array(r.shape(0), 3);
             for (py::ssize_t i = 0; i < r.shape(0); ++i) put3(out, i, f.ecef_from_R_B(row3(r, i), t.data()[i]));
             return out;
           },
           py::arg("R_B"), py::arg("t"), "ECEF r_E (N, 3) of base positions R_B (N, 3) at times t [s].")
      .def("base_from_earth",
           [](const Frame& f, const py::object& lat_o, const py::object& lon_o, const py::object& h_o,
              const py::object& v_o, const py::object& rpy_o, const py::object& t_o) {
             array_d lat = checked(lat_o, "lat", -1, -1);
             const py::ssize_t n = lat.shape(0);
             array_d lon = col1(lon_o, "lon", n), h = col1(h_o, "height", n);
             array_d v = checked(v_o, "v_ned", n, 3), rpy = checked(rpy_o, "rpy", n, 3);
             array_d t = times_arg(t_o, n);
             check_lat(lat, "lat");
             array_d R = new_array(n, 3), V = new_array(n, 3), q = new_array(n, 4);
             for (py::ssize_t i = 0; i < n; ++i) {
               sins::EarthState<double> e;
               e.position = {lat.data()[i], lon.data()[i], h.data()[i]};
               e.v_ned = row3(v, i);
               const Vd a = row3(rpy, i);
               e.rpy = {a[0], a[1], a[2]};
               Vd Ri, Vi;
               Qd qi;
               sins::base_from_earth(f, e, t.data()[i], &Ri, &Vi, &qi);
               put3(R, i, Ri), put3(V, i, Vi), put4(q, i, qi);
             }
             py::dict d;
             d["R_B"] = R, d["V_B"] = V, d["q_B_S"] = q;
             return d;
           },
           py::arg("lat"), py::arg("lon"), py::arg("height"), py::arg("v_ned"), py::arg("rpy"), py::arg("t"),
           "Inertial state dict R_B, V_B (N, 3), q_B_S (N, 4) of Earth-referenced states: geodetic lat, lon "
           "[rad], height [m] (N,), NED velocity v_ned (N, 3) [m/s] relative to the Earth, roll/pitch/yaw "
           "(N, 3) [rad], at times t [s]. V_B = C_B_E (C_E_N v_ned + Omega x r_E).")
      .def("earth_from_base",
           [](const Frame& f, const py::object& R_o, const py::object& V_o, const py::object& q_o,
              const py::object& t_o) {
             array_d R = checked(R_o, "R_B", -1, 3);
             const py::ssize_t n = R.shape(0);
             array_d V = checked(V_o, "V_B", n, 3), q = checked(q_o, "q_B_S", n, 4);
             array_d t = times_arg(t_o, n);
             for (py::ssize_t i = 0; i < n; ++i) {
               (void)quat_row(q, i, "q_B_S");
               if (!(row3(R, i).norm() > 1e5))
                 throw py::value_error("R_B: row " + std::to_string(i) + " is within 100 km of the Earth's centre");
             }
             array_d lat = new_array(n, -1), lon = new_array(n, -1), h = new_array(n, -1);
             array_d v = new_array(n, 3), rpy = new_array(n, 3);
             for (py::ssize_t i = 0; i < n; ++i) {
               const Qd qi(q.data()[4 * i], q.data()[4 * i + 1], q.data()[4 * i + 2], q.data()[4 * i + 3]);
               const auto e = sins::earth_from_base(f, row3(R, i), row3(V, i), qi, t.data()[i]);
               lat.mutable_data()[i] = e.position.lat, lon.mutable_data()[i] = e.position.lon;
               h.mutable_data()[i] = e.position.height;
               put3(v, i, e.v_ned), put3(rpy, i, Vd(e.rpy.roll, e.rpy.pitch, e.rpy.yaw));
             }
             py::dict d;
             d["lat"] = lat, d["lon"] = lon, d["height"] = h, d["v_ned"] = v, d["rpy"] = rpy;
             return d;
           },
           py::arg("R_B"), py::arg("V_B"), py::arg("q_B_S"), py::arg("t"),
           "Earth-referenced states (dict lat, lon [rad], height [m] (N,), v_ned, rpy (N, 3)) of inertial "
           "states R_B, V_B (N, 3), q_B_S (N, 4) at times t [s] (inverse of base_from_earth).");

  m.def("stationary_specific_force_ned",
        [](double lat, double lon, double h, const std::string& gravity_model) {
          sins::GravityKind k;
          if (!sins::gravity_kind_from_string(gravity_model.c_str(), &k))
            throw py::value_error("gravity_model: expected 'central', 'j2' or 'wgs84', got '" + gravity_model + "'");
          checked_scalar(lat, "lat");
          checked_scalar(lon, "lon");
          checked_scalar(h, "height");
          if (!(std::abs(lat) <= sins::Constants<double>::pi() / 2))
            throw py::value_error("lat: " + std::to_string(lat) + " rad is outside [-pi/2, pi/2]");
          array_d a = new_array(3, -1);
          put3(a, 0, sins::stationary_specific_force_ned<double>({lat, lon, h}, k));
          return a;
        },
        py::arg("lat"), py::arg("lon"), py::arg("height"), py::arg("gravity_model") = "wgs84",
        "Specific force (3,) [m/s^2] in NED of a body at rest at a geodetic point: C_N_E (Omega x (Omega x r_E) - g(r_E)) "
        "with the named gravity model.");
  m.def("static_alignment",
        [](const py::object& f_o, const py::object& w_o, double lat, double lon, double h, const py::object& yaw_o) {
          array_d f = checked(f_o, "f_S", 3, -1), w = checked(w_o, "omega_S", 3, -1);
          double yaw = 0;
          const bool known = !yaw_o.is_none();
          if (known) yaw = checked_scalar(py::cast<double>(yaw_o), "yaw");
          sins::StaticAlignment<double> a;
          const sins::Status s = sins::static_alignment<double>(row3(f, 0), row3(w, 0), {lat, lon, h},
                                                                known ? &yaw : nullptr, &a);
          if (!is_ok(s))
            throw py::value_error(std::string("static_alignment: ") + sins::to_string(s) +
                                  " (|lat| <= 90 deg, <= 89 deg to gyrocompass; |f_S| >= 1 m/s^2 at rest)");
          py::dict d;
          array_d rpy = new_array(3, -1), gb = new_array(3, -1);
          put3(rpy, 0, Vd(a.rpy.roll, a.rpy.pitch, a.rpy.yaw));
          put3(gb, 0, a.gyro_bias_S);
          d["rpy"] = rpy;
          d["accel_bias_vertical"] = a.accel_bias_vertical;
          d["gyro_bias_S"] = gb;
          d["yaw_from_gyrocompass"] = a.yaw_from_gyrocompass;
          return d;
        },
        py::arg("f_S"), py::arg("omega_S"), py::arg("lat"), py::arg("lon"), py::arg("height"), py::arg("yaw") = py::none(),
        "Static alignment from the window means f_S [m/s^2], omega_S [rad/s] (3,) at geodetic lat, lon [rad], "
        "height [m]: dict rpy (3,) [rad] (levelling; yaw given or gyrocompassed), accel_bias_vertical [m/s^2], "
        "gyro_bias_S (3,) [rad/s], yaw_from_gyrocompass (flight/alignment.hpp states what is observable).");
}

}  // namespace sins_py
