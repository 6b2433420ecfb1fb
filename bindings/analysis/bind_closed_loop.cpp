// bindings/analysis/bind_closed_loop.cpp — the closed-loop ascent study
// (include/sins/analysis/closed_loop.hpp). The Python-facing API (the comparison with the
// open-loop linear prediction, tables, figures) is python/sins/closed_loop.py.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "alignment_arg.hpp"
#include "bind_common.hpp"
#include "progress_arg.hpp"
#include "sins/analysis/closed_loop.hpp"
#include "truth/launch_arg.hpp"

namespace sins_py {
namespace {

/// dispersions = None or {"thrust": [-], "isp": [-], "payload_mass": [kg], "liftoff_attitude": [rad]}.
sins::VehicleDispersions dispersions_arg(const py::handle& obj) {
  sins::VehicleDispersions d;
  if (obj.is_none()) return d;
  if (!py::isinstance<py::dict>(obj))
    throw py::type_error("dispersions: expected a dict of thrust, isp, payload_mass, liftoff_attitude or None");
  for (auto item : py::reinterpret_borrow<py::dict>(obj)) {
    const std::string k = py::cast<std::string>(py::str(item.first));
    const std::string name = "dispersions." + k;
    double* field = k == "thrust"             ? &d.thrust
                    : k == "isp"              ? &d.isp
                    : k == "payload_mass"     ? &d.payload_mass
                    : k == "liftoff_attitude" ? &d.liftoff_attitude
                                              : nullptr;
    if (!field) throw py::value_error("dispersions: unknown field '" + k + "' (thrust, isp, payload_mass, liftoff_attitude)");
    *field = checked_scalar(py::cast<double>(item.second), name.c_str(), false, true);
  }
  const char* what = "";
  if (!is_ok(d.validate(&what))) throw py::value_error(std::string(what) + ": out of range (relative σ ≤ 0.2, payload σ ≤ 1e4 kg, attitude σ ≤ 0.2 rad)");
  return d;
}

array_d vector_out(const std::vector<double>& v) {
  array_d a = new_array(py::ssize_t(v.size()), -1);
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

}  // namespace

void bind_closed_loop(py::module_& m) {
  m.attr("closed_loop_record_width") = int(sins::cl_record_width);
  m.def(
      "closed_loop_record_names",
      [] {
        static const char* const elements[] = {"a", "e", "i", "raan", "u", "h_perigee", "h_apogee",
                                               "e_x", "e_y", "eq_k", "eq_h", "eq_p", "eq_q", "eq_L"};
        static_assert(sizeof elements / sizeof elements[0] == sins::kInjectionElementCount, "element names");
        std::vector<std::string> n;
        for (const char* e : elements) n.push_back(std::string("true.") + e);
        for (const char* e : elements) n.push_back(std::string("nav_minus_true.") + e);
        for (const char* e : {"cutoff_time", "propellant_margin", "nav.dR_B.x", "nav.dR_B.y", "nav.dR_B.z",
                              "nav.dV_B.x", "nav.dV_B.y", "nav.dV_B.z", "burnout", "stalled_cycles", "record_time",
                              "vehicle.thrust.stage1", "vehicle.thrust.stage2", "vehicle.isp.stage1",
                              "vehicle.isp.stage2", "vehicle.payload_mass", "vehicle.liftoff_attitude.x",
                              "vehicle.liftoff_attitude.y", "vehicle.liftoff_attitude.z"})
          n.push_back(e);
        if (n.size() != std::size_t(sins::cl_record_width)) throw std::logic_error("closed_loop_record_names");
        return n;
      },
      "Names of the columns of _closed_loop's records (analysis/closed_loop.hpp ClosedLoopRecord):\n"
      "true.<element> (the true orbit's injection elements, injection_element_names), nav_minus_true.<element>,\n"
      "cutoff_time [s], propellant_margin [kg], nav.dR_B.x..z [m], nav.dV_B.x..z [m/s] at the record time,\n"
      "burnout (0/1), stalled_cycles, record_time [s], and the realization's drawn vehicle dispersions:\n"
      "vehicle.thrust.stage1/2, vehicle.isp.stage1/2 [relative], vehicle.payload_mass [kg],\n"
      "vehicle.liftoff_attitude.x..z [rad, rotation vector in B].");
  m.def(
      "_closed_loop",
      [](const py::object& params_obj, double dt, const sins::SensorErrorParams<double>& gyro,
         const sins::SensorErrorParams<double>& accel, const std::vector<std::string>& terms, const py::object& init_obj,
         const py::object& dispersions_obj, std::uint64_t runs, std::uint64_t seed, unsigned threads,
         std::size_t block_size, std::size_t first_block, std::size_t end_block, int coning, int substeps,
         double reserve_time, double guidance_cycle, double terminal_time, int predictor_steps, int iterations,
         bool guide_on_truth, double trajectory_every, const py::object& node_reference_obj, const py::object& progress) {
        const sins::LaunchVehicleParams<double>& p = launch_params_arg(params_obj);
        sins::ClosedLoopConfig<double> cfg;
        cfg.vehicle = p;
        cfg.dt = checked_scalar(dt, "dt", true);
        const char* what = "";
        if (!is_ok(gyro.validate(&what))) throw py::value_error(std::string("gyro.") + what + ": must be finite and >= 0");
        if (!is_ok(accel.validate(&what))) throw py::value_error(std::string("accel.") + what + ": must be finite and >= 0");
        cfg.imu = {gyro, accel};
        for (const auto& t : terms)
          if (!is_ok(cfg.terms.add(t.c_str())))
            throw py::value_error("terms: unknown error term '" + t + "' (see sins.term_names())");
        cfg.init = init_arg(init_obj);
        cfg.dispersions = dispersions_arg(dispersions_obj);
        cfg.runs = runs;
        cfg.seed = seed;
        cfg.threads = threads;
        cfg.block_size = block_size;
        cfg.first_block = first_block;
        cfg.end_block = end_block;
        cfg.mechanization.coning_samples = coning;
        cfg.mechanization.gravity = p.gravity();
        cfg.substeps = substeps;
        cfg.reserve_time = reserve_time;
        cfg.guidance_cycle = guidance_cycle;
        cfg.terminal_time = terminal_time;
        cfg.predictor_steps = predictor_steps;
        cfg.iterations = iterations;
        cfg.guide_on_truth = guide_on_truth;
        cfg.trajectory_every = trajectory_every;
        cfg.equator.spin_axis_B = p.site.spin_axis_B();
        if (node_reference_obj.is_none()) {  // raan from the site's meridian at lift-off (sins.injection.equator_frame)
          const sins::Vec3<double> k = cfg.equator.spin_axis_B, y = sins::Vec3<double>::UnitY();
          const sins::Vec3<double> x0 = y - y.dot(k) * k;
          if (!(x0.norm() > 1e-9))
            throw py::value_error("node_reference_B: the site is at a pole, where its meridian defines no node origin; pass one");
          cfg.equator.node_reference_B = x0.normalized();
        } else {
          array_d x0 = checked(node_reference_obj, "node_reference_B", 3, -1);
          cfg.equator.node_reference_B = row3(x0, 0);
        }
        // The open-loop solution first (its programme flies the vehicle to the guidance's
        // engagement): an unreachable target is refused here, naming its field.
        sins::LaunchVehicleSolution<double> sol;
        sins::Status st;
        {
          py::gil_scoped_release release;
          st = sins::solve_launch(p, &sol);
        }
        if (!is_ok(st)) raise_launch_solution(sol);
        cfg.solution = sol;
        const sins::Status v = sins::validate(cfg, &what);
        if (!is_ok(v)) throw py::value_error(std::string(what) + ": " + sins::to_string(v));
        bool interrupted = false;
        const sins::ProgressFn fn = progress_arg(progress, &interrupted);
        sins::ClosedLoopOutput out;
        sins::Status s;
        {
          py::gil_scoped_release release;
          s = sins::run_closed_loop(cfg, out, fn, &what);
        }
        if (interrupted) throw py::error_already_set();
        py::dict d;
        if (s == sins::Status::cancelled) {
          d["cancelled"] = true;
          return d;
        }
        if (!is_ok(s)) throw py::value_error(std::string(what ? what : "closed_loop") + ": " + sins::to_string(s));
        const auto n = py::ssize_t(out.records.size() / std::size_t(sins::cl_record_width));
        array_d rec = new_array(n, sins::cl_record_width);
        std::copy(out.records.begin(), out.records.end(), rec.mutable_data());
        const auto n_traj = py::ssize_t(cfg.trajectory_count());
        array_d traj(std::vector<py::ssize_t>{n, n_traj, 2});
        std::copy(out.trajectories.begin(), out.trajectories.end(), traj.mutable_data());
        d["cancelled"] = false;
        d["records"] = rec;
        d["trajectories"] = traj;
        d["nominal"] = vector_out(out.nominal);
        array_d nominal_traj(std::vector<py::ssize_t>{n_traj, 2});
        std::copy(out.nominal_trajectory.begin(), out.nominal_trajectory.end(), nominal_traj.mutable_data());
        d["nominal_trajectory"] = nominal_traj;
        d["count"] = out.moments.count;
        d["mean"] = vector_out(out.moments.mean);
        d["m2"] = vector_out(out.moments.m2);
        d["first_run"] = out.first_run;
        d["solution"] = launch_solution_dict(sol);
        return d;
      },
      py::arg("params"), py::arg("dt"), py::arg("gyro"), py::arg("accel"), py::arg("terms"), py::arg("init") = py::none(),
      py::arg("dispersions") = py::none(), py::arg("runs") = 30, py::arg("seed") = 1, py::arg("threads") = 0,
      py::arg("block_size") = 4, py::arg("first_block") = 0, py::arg("end_block") = 0, py::arg("coning_samples") = 2,
      py::arg("substeps") = 1, py::arg("reserve_time") = 10.0, py::arg("guidance_cycle") = 1.0,
      py::arg("terminal_time") = 2.0, py::arg("predictor_steps") = 40, py::arg("iterations") = 1,
      py::arg("guide_on_truth") = false, py::arg("trajectory_every") = 0.0, py::arg("node_reference_B") = py::none(),
      py::arg("progress") = py::none(),
      "Low-level: the closed-loop ascent study (analysis/closed_loop.hpp): solve the open-loop launch,\n"
      "check the nominal closed loop, run the realizations of blocks [first_block, end_block) and return\n"
      "records (runs, closed_loop_record_width), trajectories (runs, n, 2: altitude [m], speed [m/s]),\n"
      "nominal (closed_loop_record_width,) and nominal_trajectory (n, 2) of the nominal run, the records'\n"
      "moments (count, mean, m2) and the open-loop solution. GIL released. Use\n"
      "sins.closed_loop.run_closed_loop() instead.");
}

}  // namespace sins_py
