// bindings/analysis/bind_gnss_simulation.cpp — GNSS fixes simulated from a truth
// (analysis/gnss_simulation.hpp, docs/gnss_simulation.md) as numpy arrays, GIL released.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <string>
#include <vector>

#include "../truth/truth_arg.hpp"
#include "bind_common.hpp"
#include "gnss_arg.hpp"
#include "sins/analysis/gnss_simulation.hpp"

namespace sins_py {

void bind_gnss_simulation(py::module_& m) {
  m.def(
      "simulate_gnss",
      [](const py::object& truth_o, const sins::BaseFrame<double>& base, double rate_hz, const py::object& first_o,
         const py::object& srw, const py::object& svw, const py::object& srg, const py::object& tau,
         double latency, const py::object& lever, bool with_position, bool with_velocity, bool report_model_sigma,
         const py::object& rep_r, const py::object& rep_v, const py::object& outages, std::uint64_t seed,
         std::uint64_t realization) {
        const sins::TruthTrajectory<double> tr = truth_arg(truth_o);
        std::vector<std::string> names;
        const sins::GnssErrorParams<double> p =
            gnss_params(rate_hz, first_o, srw, svw, srg, tau, latency, lever, with_position, with_velocity,
                        report_model_sigma, rep_r, rep_v, outages, tr.t.front(), &names);
        sins::GnssSimulation<double> sim;
        const char* what = "";
        sins::Status st;
        {
          py::gil_scoped_release release;
          st = sins::simulate_gnss(tr, base, p, seed, realization, &sim, &what);
        }
        if (!is_ok(st)) throw py::value_error(std::string(what && *what ? what : "simulate_gnss") + ": " +
                                              sins::to_string(st));
        const py::ssize_t n = py::ssize_t(sim.size());
        array_d t = new_array(n, -1), ta = new_array(n, -1), r = new_array(n, 3), v = new_array(n, 3);
        array_d sr = new_array(n, 3), sv = new_array(n, 3), er = new_array(n, 3), ev = new_array(n, 3);
        py::array_t<std::uint64_t> idx(std::vector<py::ssize_t>{n});
        for (py::ssize_t i = 0; i < n; ++i) {
          const auto& f = sim.fixes[std::size_t(i)];
          t.mutable_data()[i] = f.t, ta.mutable_data()[i] = sim.t_arrival[std::size_t(i)];
          idx.mutable_data()[i] = sim.index[std::size_t(i)];
          for (int k = 0; k < 3; ++k) {
            r.mutable_data()[3 * i + k] = f.r_E[k], v.mutable_data()[3 * i + k] = f.v_E[k];
            sr.mutable_data()[3 * i + k] = f.sigma_r_ned[k], sv.mutable_data()[3 * i + k] = f.sigma_v_ned[k];
            er.mutable_data()[3 * i + k] = sim.error_r_ned[std::size_t(i)][k];
            ev.mutable_data()[3 * i + k] = sim.error_v_ned[std::size_t(i)][k];
          }
        }
        py::dict d;
        d["t"] = t, d["t_arrival"] = ta, d["index"] = idx, d["r_E"] = r, d["v_E"] = v;
        d["sigma_r_ned"] = sr, d["sigma_v_ned"] = sv, d["error_r_ned"] = er, d["error_v_ned"] = ev;
        d["has_position"] = with_position, d["has_velocity"] = with_velocity;
        d["scheduled"] = sim.scheduled;
        py::list removed;
        for (std::size_t j = 0; j < p.n_outages; ++j) removed.append(sim.removed[j]);
        d["removed"] = removed;
        d["outage_names"] = names;
        return d;
      },
      py::arg("truth"), py::arg("base"), py::arg("rate_hz") = 1.0, py::arg("first_fix_t") = py::none(),
      py::arg("sigma_r_white_ned") = 0.0, py::arg("sigma_v_white_ned") = 0.0, py::arg("sigma_r_gm_ned") = 0.0,
      py::arg("tau_r_gm") = 100.0, py::arg("latency") = 0.0, py::arg("lever_arm_S") = 0.0,
      py::arg("with_position") = true, py::arg("with_velocity") = true, py::arg("report_model_sigma") = true,
      py::arg("reported_sigma_r_ned") = 1.0, py::arg("reported_sigma_v_ned") = 1.0,
      py::arg("outages") = py::list(), py::arg("seed") = 0, py::arg("realization") = 0,
      "GNSS fixes simulated from a truth (analysis/gnss_simulation.hpp, docs/gnss_simulation.md): the truth\n"
      "dict (t, R_B, V_B, q_B_S, omega_S, f_S, dtheta_S, dv_S) in the BaseFrame `base`; fix rate [Hz], first fix\n"
      "time (default the truth's first), white position/velocity sigma and Gauss-Markov position sigma per N, E, D\n"
      "[m, m/s] (a number or three), its correlation time [s], latency [s], antenna lever arm (body axes) [m],\n"
      "outage windows (start, end[, name]) [s]; counter-based streams (seed, realization: SensorId.gnss).\n"
      "Returns dict t (time of validity), t_arrival, index, r_E, v_E, sigma_r_ned, sigma_v_ned, error_r_ned,\n"
      "error_v_ned (n, 3), scheduled, removed (per outage).");
}

}  // namespace sins_py
