// Trajectories, the batch optimiser (TrajectoryOptimizer), the incremental planner
// (IncrementalGpmp2Planner) and user cost terms written in Python (trampolines of CostTerm and
// PointwiseCostTerm, and a ceres::CostFunction that calls Python).

#include <ceres/loss_function.h>

#include <algorithm>
#include <cmath>

#include <riskplan/core/robot_model.h>
#include <riskplan/core/world.h>
#include <riskplan/gp/risk_cost.h>
#include <riskplan/optim/cost_term.h>
#include <riskplan/optim/igpmp2_planner.h>
#include <riskplan/optim/trajectory.h>
#include <riskplan/optim/trajectory_optimizer.h>

#include "common.h"

namespace riskplan_python {

using namespace riskplan;

py::array_t<double> referenceArray(const std::vector<ReferenceSample>& reference) {
  const py::ssize_t d = reference.empty() ? 0 : reference.front().q.size();
  py::array_t<double> out({static_cast<py::ssize_t>(reference.size()), 1 + 2 * d});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const ReferenceSample& s = reference[i];
    a(i, 0) = s.t;
    for (py::ssize_t j = 0; j < d; ++j) {
      a(i, 1 + j) = s.q(j);
      a(i, 1 + d + j) = j < s.q_dot.size() ? s.q_dot(j) : 0.0;
    }
  }
  return out;
}

py::dict planUpdateDict(const PlanUpdate& update) {
  py::dict d;
  d["replanned"] = update.replanned;
  d["plan_usable"] = update.plan_usable;
  d["note"] = update.note;
  d["planning_time_s"] = update.planning_time_s;
  d["solver_iterations"] = update.solver_iterations;
  d["plan"] = referenceArray(update.plan);
  d["replan_trigger"] = update.replan_trigger ? py::cast(*update.replan_trigger) : py::none();
  d["plan_cost"] = update.plan_cost;
  d["infeasible"] = update.infeasible;
  if (update.global_search) {
    py::dict g;
    g["trigger"] = update.global_search->trigger;
    g["time_s"] = update.global_search->time_s;
    g["candidates"] = update.global_search->candidates;
    g["passed"] = update.global_search->passed;
    g["winner"] = update.global_search->winner;
    g["outcome"] = update.global_search->outcome;
    d["global_search"] = g;
  } else {
    d["global_search"] = py::none();
  }
  if (update.certified) {
    py::dict c;
    c["area_m2"] = update.certified->area_m2;
    c["reachable_area_m2"] = update.certified->reachable_area_m2;
    c["target"] = update.certified->target;
    c["target_cost_to_go_m"] = update.certified->target_cost_to_go_m;
    c["kind"] = update.certified->kind;
    d["certified"] = c;
  } else {
    d["certified"] = py::none();
  }
  return d;
}

RobotState robotState(double t, const Eigen::VectorXd& q, const std::optional<Eigen::VectorXd>& q_dot) {
  RobotState s;
  s.t = t;
  s.q = q;
  s.q_dot = q_dot ? *q_dot : Eigen::VectorXd::Zero(q.size());
  if (s.q_dot.size() != s.q.size()) throw std::invalid_argument("q_dot must have the length of q");
  return s;
}

namespace {

// A ceres::CostFunction whose Evaluate calls a Python object (the slow path, docs/python.md):
//   cost.num_residuals: int, cost.parameter_block_sizes: list of int,
//   cost.evaluate(parameters: list of 1-D arrays, need_jacobians: bool)
//       -> (residuals (num_residuals,), jacobians: None or list of (num_residuals, size) | None)
// Every evaluation takes the GIL and copies the blocks into numpy arrays. A Python exception
// is stored in the term's sink and the evaluation reports failure; the run that started the
// solve raises it.
class PythonCostFunction : public ceres::CostFunction {
 public:
  PythonCostFunction(py::object cost, std::shared_ptr<ErrorSink> sink)  // GIL held
      : cost_(std::move(cost)), sink_(std::move(sink)) {
    const int residuals = py::cast<int>(cost_.attr("num_residuals"));
    const auto sizes = py::cast<std::vector<int>>(cost_.attr("parameter_block_sizes"));
    if (residuals <= 0) throw std::invalid_argument("cost function: num_residuals must be positive");
    if (sizes.empty()) throw std::invalid_argument("cost function: parameter_block_sizes is empty");
    for (int size : sizes) {
      if (size <= 0) throw std::invalid_argument("cost function: parameter block sizes must be positive");
    }
    set_num_residuals(residuals);
    *mutable_parameter_block_sizes() = sizes;
  }

  ~PythonCostFunction() override {
    // Deleted by the window's ceres::Problem, on a thread that may not hold the GIL.
    py::gil_scoped_acquire gil;
    cost_ = py::object();
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    py::gil_scoped_acquire gil;
    if (sink_->failed()) return false;
    try {
      const std::vector<int32_t>& sizes = parameter_block_sizes();
      py::list blocks;
      for (std::size_t b = 0; b < sizes.size(); ++b) {
        blocks.append(py::array_t<double>(sizes[b], parameters[b]));
      }
      const py::object out = cost_.attr("evaluate")(blocks, jacobians != nullptr);
      const py::tuple pair = py::cast<py::tuple>(out);
      if (pair.size() != 2) throw std::invalid_argument("evaluate must return (residuals, jacobians)");
      const auto r = py::cast<py::array_t<double, py::array::c_style | py::array::forcecast>>(pair[0]);
      if (r.size() != num_residuals()) {
        throw std::invalid_argument("evaluate returned " + std::to_string(r.size()) +
                                    " residuals, num_residuals is " + std::to_string(num_residuals()));
      }
      std::copy(r.data(), r.data() + r.size(), residuals);
      if (jacobians != nullptr) {
        if (pair[1].is_none()) throw std::invalid_argument("evaluate: jacobians were asked for and not returned");
        const py::sequence js = py::cast<py::sequence>(pair[1]);
        if (js.size() != sizes.size()) throw std::invalid_argument("evaluate: one jacobian per parameter block");
        for (std::size_t b = 0; b < sizes.size(); ++b) {
          if (jacobians[b] == nullptr) continue;
          const py::object jb = js[b];
          if (jb.is_none()) throw std::invalid_argument("evaluate: jacobian " + std::to_string(b) + " is None");
          const auto j = py::cast<py::array_t<double, py::array::c_style | py::array::forcecast>>(jb);
          if (j.size() != static_cast<py::ssize_t>(num_residuals()) * sizes[b]) {
            throw std::invalid_argument("evaluate: jacobian " + std::to_string(b) +
                                        " must be (num_residuals, block size), row-major");
          }
          std::copy(j.data(), j.data() + j.size(), jacobians[b]);
        }
      }
      for (int i = 0; i < num_residuals(); ++i) {
        if (!std::isfinite(residuals[i])) return false;  // as Ceres treats a bad evaluation
      }
      return true;
    } catch (py::error_already_set& e) {
      sink_->capture(e);
      return false;
    } catch (const std::exception& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
      py::error_already_set error;
      sink_->capture(error);
      return false;
    }
  }

 private:
  py::object cost_;
  std::shared_ptr<ErrorSink> sink_;
};

std::unique_ptr<ceres::LossFunction> makeLoss(const py::object& loss) {
  if (loss.is_none()) return nullptr;
  const py::tuple spec = py::cast<py::tuple>(loss);
  if (spec.size() != 2) throw std::invalid_argument("loss must be None or (name, scale)");
  const std::string name = py::cast<std::string>(spec[0]);
  const double a = py::cast<double>(spec[1]);
  if (!(a > 0.0)) throw std::invalid_argument("loss scale must be positive");
  if (name == "huber") return std::make_unique<ceres::HuberLoss>(a);
  if (name == "cauchy") return std::make_unique<ceres::CauchyLoss>(a);
  if (name == "soft_l1") return std::make_unique<ceres::SoftLOneLoss>(a);
  if (name == "arctan") return std::make_unique<ceres::ArctanLoss>(a);
  throw std::invalid_argument("loss '" + name + "': use huber, cauchy, soft_l1 or arctan");
}

// The window as Python sees it during CostTerm.add_residuals; unusable afterwards.
class ContextHandle {
 public:
  ContextHandle(CostTermContext* context, std::shared_ptr<ErrorSink> sink)
      : context_(context), sink_(std::move(sink)) {}
  CostTermContext& get() const {
    if (context_ == nullptr) {
      throw std::runtime_error("a CostTermContext is valid only inside add_residuals");
    }
    return *context_;
  }
  const std::shared_ptr<ErrorSink>& sink() const { return sink_; }
  void invalidate() { context_ = nullptr; }

 private:
  CostTermContext* context_;
  std::shared_ptr<ErrorSink> sink_;
};

class PyCostTerm : public CostTerm, public PythonTerm {
 public:
  void addResiduals(CostTermContext& context) const override {
    py::gil_scoped_acquire gil;
    if (sink()->failed()) throw PythonError("a Python cost term raised an exception");
    auto handle = std::make_shared<ContextHandle>(&context, sink());
    try {
      py::function override = py::get_override(static_cast<const CostTerm*>(this), "add_residuals");
      if (!override) {
        PyErr_SetString(PyExc_NotImplementedError,
                        "riskplan.CostTerm subclasses must define add_residuals(self, context)");
        throw py::error_already_set();
      }
      override(handle);
    } catch (py::error_already_set& e) {
      handle->invalidate();
      sink()->capture(e);
      throw PythonError("a Python cost term raised an exception");
    }
    handle->invalidate();
  }
};

class PyPointwiseCostTerm : public PointwiseCostTerm, public PythonTerm {
 public:
  using PointwiseCostTerm::PointwiseCostTerm;

  void addResiduals(CostTermContext& context) const override {
    {
      py::gil_scoped_acquire gil;
      if (sink()->failed()) throw PythonError("a Python cost term raised an exception");
    }
    PointwiseCostTerm::addResiduals(context);
  }

  std::unique_ptr<ceres::CostFunction> makeCost(const CostPoint& point) const override {
    py::gil_scoped_acquire gil;
    try {
      py::function override =
          py::get_override(static_cast<const PointwiseCostTerm*>(this), "make_cost");
      if (!override) {
        PyErr_SetString(PyExc_NotImplementedError,
                        "riskplan.PointwiseCostTerm subclasses must define make_cost(self, point)");
        throw py::error_already_set();
      }
      py::object cost = override(point);
      if (cost.is_none()) return nullptr;
      return std::make_unique<PythonCostFunction>(cost, sink());
    } catch (py::error_already_set& e) {
      sink()->capture(e);
      throw PythonError("a Python cost term raised an exception");
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
      py::error_already_set error;
      sink()->capture(error);
      throw PythonError(e.what());
    }
  }
};

// Cost functions handed to the context from Python become PythonCostFunctions.
std::unique_ptr<ceres::CostFunction> wrapCost(const ContextHandle& handle, const py::object& cost) {
  return std::make_unique<PythonCostFunction>(cost, handle.sink());
}

ceres::LinearSolverType parseLinearSolver(const std::string& name) {
  if (name == "sparse_normal_cholesky") return ceres::SPARSE_NORMAL_CHOLESKY;
  if (name == "dense_qr") return ceres::DENSE_QR;
  if (name == "dense_normal_cholesky") return ceres::DENSE_NORMAL_CHOLESKY;
  throw std::invalid_argument("linear_solver must be sparse_normal_cholesky, dense_qr or "
                              "dense_normal_cholesky, not '" + name + "'");
}

std::string linearSolverName(ceres::LinearSolverType type) {
  switch (type) {
    case ceres::SPARSE_NORMAL_CHOLESKY: return "sparse_normal_cholesky";
    case ceres::DENSE_QR: return "dense_qr";
    case ceres::DENSE_NORMAL_CHOLESKY: return "dense_normal_cholesky";
    default: return "other";
  }
}

py::dict costsDict(const FactorCosts& c) {
  py::dict d;
  d["prior"] = c.prior;
  d["obstacle"] = c.obstacle;
  d["risk"] = c.risk;
  d["nonholonomic"] = c.nonholonomic;
  d["velocity"] = c.velocity;
  d["user"] = c.user;
  d["total"] = c.total;
  return d;
}

py::dict solverDict(const SolverSummary& s) {
  py::dict d;
  d["solution_usable"] = s.solution_usable;
  d["iterations"] = s.iterations;
  d["solve_time_s"] = s.solve_time_s;
  d["termination_type"] = std::string(ceres::TerminationTypeToString(s.termination_type));
  d["report"] = s.solver_report;
  d["initial_cost"] = s.initial_cost;
  d["final_cost"] = s.final_cost;
  return d;
}

py::dict checkDict(const DenseCheck& c) {
  py::dict d;
  d["evaluated"] = c.evaluated;
  d["collision_free"] = c.collision_free;
  d["inside_bounds"] = c.inside_bounds;
  d["min_clearance_m"] = c.min_clearance_m;
  d["first_collision_time_s"] = c.first_collision_time_s;
  d["path_length_m"] = c.path_length_m;
  d["num_dense_points"] = c.num_dense_points;
  d["risk_evaluated"] = c.risk_evaluated;
  d["max_risk"] = c.max_risk;
  d["max_risk_point"] = c.max_risk_point;
  d["max_slip_angle_rad"] = c.max_slip_angle_rad;
  return d;
}

// TrajectoryOptimizer with the Python-side list of user terms (to raise their errors).
class PyOptimizer {
 public:
  PyOptimizer(std::shared_ptr<World> world, RobotModel robot, OptimizerSettings settings,
              std::shared_ptr<RiskCost> risk_cost,
              const std::vector<std::shared_ptr<CostTerm>>& user_terms)
      : terms_(userTerms(user_terms)),
        optimizer_(makeOptimizer(std::move(world), std::move(robot), std::move(settings),
                                 std::move(risk_cost), terms_)) {}

  OptimizationResult optimize(const Trajectory& initial, int first_free) {
    return withoutGil(terms_, [&] { return optimizer_.optimize(initial, first_free); });
  }
  const TrajectoryOptimizer& optimizer() const { return optimizer_; }

 private:
  static TrajectoryOptimizer makeOptimizer(std::shared_ptr<World> world, RobotModel robot,
                                           OptimizerSettings settings,
                                           std::shared_ptr<RiskCost> risk_cost,
                                           const UserTerms& terms) {
    if (!world) throw std::invalid_argument("world must be a World, not None");
    settings.user_terms = terms.terms;
    return TrajectoryOptimizer(std::move(world), std::move(robot), std::move(settings),
                               std::move(risk_cost));
  }

  UserTerms terms_;
  TrajectoryOptimizer optimizer_;
};

class PyIncrementalPlanner {
 public:
  PyIncrementalPlanner(std::shared_ptr<World> world, RobotModel robot, OptimizerSettings settings,
                       std::shared_ptr<RiskCost> risk_cost, Eigen::VectorXd goal_q,
                       const std::vector<std::shared_ptr<CostTerm>>& user_terms,
                       int reference_points_per_interval, double nominal_speed_mps)
      : terms_(userTerms(user_terms)),
        planner_(makePlanner(std::move(world), std::move(robot), std::move(settings),
                             std::move(risk_cost), std::move(goal_q), terms_,
                             reference_points_per_interval, nominal_speed_mps)) {}

  py::dict start(const RobotState& state) {
    const PlanUpdate update = withoutGil(terms_, [&] { return planner_->start(state); });
    return planUpdateDict(update);
  }
  py::dict update(const RobotState& state) {
    const PlanUpdate update = withoutGil(terms_, [&] { return planner_->update(state); });
    return planUpdateDict(update);
  }
  const IncrementalGpmp2Planner& planner() const { return *planner_; }

 private:
  static std::unique_ptr<IncrementalGpmp2Planner> makePlanner(
      std::shared_ptr<World> world, RobotModel robot, OptimizerSettings settings,
      std::shared_ptr<RiskCost> risk_cost, Eigen::VectorXd goal_q, const UserTerms& terms,
      int reference_points_per_interval, double nominal_speed_mps) {
    if (!world) throw std::invalid_argument("world must be a World, not None");
    IncrementalPlannerSettings s;
    s.optimizer = std::move(settings);
    s.optimizer.user_terms = terms.terms;
    s.reference_points_per_interval = reference_points_per_interval;
    s.nominal_speed_mps = nominal_speed_mps;
    return std::make_unique<IncrementalGpmp2Planner>(std::move(world), std::move(robot), s,
                                                     std::move(risk_cost), std::move(goal_q));
  }

  UserTerms terms_;
  std::unique_ptr<IncrementalGpmp2Planner> planner_;
};

}  // namespace

void bindOptim(py::module_& m) {
  py::class_<Trajectory>(m, "Trajectory",
                         "N + 1 support states x_i = [q_i; q_dot_i] at t_i = i*dt "
                         "(optim/trajectory.h).")
      .def(py::init<int, int, double>(), py::arg("configuration_dim"), py::arg("num_intervals"),
           py::arg("dt"))
      .def_property_readonly("configuration_dim", &Trajectory::configurationDim)
      .def_property_readonly("num_intervals", &Trajectory::numIntervals)
      .def_property_readonly("num_states", &Trajectory::numStates)
      .def_property_readonly("dt", &Trajectory::dt)
      .def_property_readonly("total_time", &Trajectory::totalTime)
      .def_property_readonly(
          "states",
          [](py::object self) {
            Trajectory& t = py::cast<Trajectory&>(self);
            if (t.numStates() == 0) return py::array_t<double>(std::vector<py::ssize_t>{0, 0});
            const py::ssize_t cols = t.stateDim();
            return py::array_t<double>({static_cast<py::ssize_t>(t.numStates()), cols},
                                       {cols * static_cast<py::ssize_t>(sizeof(double)),
                                        static_cast<py::ssize_t>(sizeof(double))},
                                       t.state(0), self);
          },
          "(N + 1, 2d) array viewing the trajectory's own storage (no copy; writes change "
          "the trajectory)")
      .def_property_readonly("times", [](const Trajectory& t) {
        Eigen::VectorXd out(t.numStates());
        for (int i = 0; i < t.numStates(); ++i) out(i) = t.time(i);
        return out;
      })
      .def("set_state", &Trajectory::setState, py::arg("i"), py::arg("x"))
      .def("interpolate", &Trajectory::interpolate, py::arg("t"),
           "GP-mean state [q; q_dot] at time t (clamped to [0, T]).")
      .def("densify", [](const Trajectory& t, int m) { return densify(t, m); },
           py::arg("points_per_interval"))
      .def("length", [](const Trajectory& t) { return polylineLength(t); },
           "Planar polyline length of the support states, m.");

  m.def("straight_line_trajectory", &straightLineTrajectory, py::arg("start_q"),
        py::arg("goal_q"), py::arg("num_intervals"), py::arg("total_time_s"),
        py::arg("perpendicular_offset_m") = 0.0);

  py::class_<OptimizerSettings>(m, "OptimizerSettings",
                                "iGPMP2 window settings (optim/trajectory_optimizer.h); "
                                "Scenario.optimizer_settings() gives a scenario's.")
      .def(py::init<>())
      .def_readwrite("num_intervals", &OptimizerSettings::num_intervals)
      .def_readwrite("total_time_s", &OptimizerSettings::total_time_s)
      .def_readwrite("qc", &OptimizerSettings::qc)
      .def_readwrite("obstacle_sigma", &OptimizerSettings::obstacle_sigma)
      .def_readwrite("obstacle_epsilon_m", &OptimizerSettings::obstacle_epsilon_m)
      .def_readwrite("interpolation_points", &OptimizerSettings::interpolation_points)
      .def_readwrite("use_risk", &OptimizerSettings::use_risk)
      .def_readwrite("risk_sigma", &OptimizerSettings::risk_sigma)
      .def_readwrite("risk_at_interpolated_points", &OptimizerSettings::risk_at_interpolated_points)
      .def_readwrite("nonholonomic_sigma", &OptimizerSettings::nonholonomic_sigma)
      .def_readwrite("max_speed_mps", &OptimizerSettings::max_speed_mps)
      .def_readwrite("speed_sigma", &OptimizerSettings::speed_sigma)
      .def_readwrite("tie_break_offset_m", &OptimizerSettings::tie_break_offset_m)
      .def_property(
          "linear_solver", [](const OptimizerSettings& s) { return linearSolverName(s.linear_solver); },
          [](OptimizerSettings& s, const std::string& name) { s.linear_solver = parseLinearSolver(name); })
      .def_readwrite("max_iterations", &OptimizerSettings::max_iterations)
      .def_readwrite("function_tolerance", &OptimizerSettings::function_tolerance)
      .def_readwrite("gradient_tolerance", &OptimizerSettings::gradient_tolerance)
      .def_readwrite("parameter_tolerance", &OptimizerSettings::parameter_tolerance)
      .def_readwrite("max_solver_time_s", &OptimizerSettings::max_solver_time_s)
      .def_readwrite("compute_report", &OptimizerSettings::compute_report)
      .def_readwrite("report_max_step_m", &OptimizerSettings::report_max_step_m);

  py::class_<OptimizationResult>(m, "OptimizationResult")
      .def_readonly("trajectory", &OptimizationResult::trajectory)
      .def_property_readonly("costs", [](const OptimizationResult& r) { return costsDict(r.costs); })
      .def_property_readonly("solver", [](const OptimizationResult& r) { return solverDict(r.solver); })
      .def_property_readonly("check", [](const OptimizationResult& r) { return checkDict(r.check); });

  py::class_<ContextHandle, std::shared_ptr<ContextHandle>>(
      m, "CostTermContext", "The window being built, valid only inside add_residuals.")
      .def_property_readonly("configuration_dim", [](const ContextHandle& h) { return h.get().configurationDim(); })
      .def_property_readonly("state_dim", [](const ContextHandle& h) { return h.get().stateDim(); })
      .def_property_readonly("num_intervals", [](const ContextHandle& h) { return h.get().numIntervals(); })
      .def_property_readonly("dt", [](const ContextHandle& h) { return h.get().dt(); })
      .def("time", [](const ContextHandle& h, int i) { return h.get().time(i); }, py::arg("i"))
      .def_property_readonly("held_index", [](const ContextHandle& h) { return h.get().heldIndex(); })
      .def_property_readonly("first_free", [](const ContextHandle& h) { return h.get().firstFree(); })
      .def_property_readonly("last_free", [](const ContextHandle& h) { return h.get().lastFree(); })
      .def("state", [](const ContextHandle& h, int i) { return Eigen::VectorXd(h.get().state(i)); },
           py::arg("i"), "Warm-start value of state i in [held_index, N] (a copy).")
      .def_property_readonly("interpolation_times",
                             [](const ContextHandle& h) { return h.get().interpolationTimes(); })
      .def_property_readonly("num_added", [](const ContextHandle& h) { return h.get().numAdded(); })
      .def(
          "add_state_cost",
          [](const ContextHandle& h, int i, const py::object& cost, const py::object& loss) {
            h.get().addStateCost(i, wrapCost(h, cost), makeLoss(loss));
          },
          py::arg("i"), py::arg("cost"), py::arg("loss") = py::none())
      .def(
          "add_interval_cost",
          [](const ContextHandle& h, int i, const py::object& cost, const py::object& loss) {
            h.get().addIntervalCost(i, wrapCost(h, cost), makeLoss(loss));
          },
          py::arg("i"), py::arg("cost"), py::arg("loss") = py::none())
      .def(
          "add_interpolated_cost",
          [](const ContextHandle& h, int i, double tau, const py::object& cost, const py::object& loss) {
            h.get().addInterpolatedCost(i, tau, wrapCost(h, cost), makeLoss(loss));
          },
          py::arg("i"), py::arg("tau_s"), py::arg("cost"), py::arg("loss") = py::none());

  py::class_<CostPoint>(m, "CostPoint")
      .def_readonly("interval", &CostPoint::interval)
      .def_readonly("tau_s", &CostPoint::tau_s)
      .def_readonly("t_s", &CostPoint::t_s)
      .def_readonly("support", &CostPoint::support)
      .def_readonly("configuration_dim", &CostPoint::configuration_dim);

  py::class_<CostTerm, PyCostTerm, std::shared_ptr<CostTerm>>(
      m, "CostTerm",
      "Base of a user cost term written in Python: override add_residuals(self, context). "
      "Slow path (docs/python.md): every residual evaluation calls Python under the GIL.")
      .def(py::init<>());

  py::class_<PointwiseCostTerm, CostTerm, PyPointwiseCostTerm, std::shared_ptr<PointwiseCostTerm>>(
      m, "PointwiseCostTerm",
      "A cost on q (or x) at the obstacle factors' points: override make_cost(self, point) "
      "returning a cost function object or None.")
      .def(py::init<bool, bool>(), py::arg("at_support_states") = true,
           py::arg("at_interpolated_points") = true);

  py::class_<PyOptimizer>(m, "TrajectoryOptimizer",
                          "One batch GPMP2 solve on a world (optim/trajectory_optimizer.h).")
      .def(py::init<std::shared_ptr<World>, RobotModel, OptimizerSettings, std::shared_ptr<RiskCost>,
                    const std::vector<std::shared_ptr<CostTerm>>&>(),
           py::arg("world"), py::arg("robot"), py::arg("settings") = OptimizerSettings{},
           py::arg("risk_cost") = py::none(),
           py::arg("user_terms") = std::vector<std::shared_ptr<CostTerm>>{},
           py::keep_alive<1, 6>())
      .def("initial_trajectory",
           [](const PyOptimizer& o, const Eigen::VectorXd& start_q, const Eigen::VectorXd& goal_q) {
             return o.optimizer().initialTrajectory(start_q, goal_q);
           },
           py::arg("start_q"), py::arg("goal_q"))
      .def("optimize", &PyOptimizer::optimize, py::arg("initial"), py::arg("first_free") = 1,
           "Optimises a copy of initial, states [0, first_free) and the goal held. Releases "
           "the GIL; a Python user term's exception is raised here.")
      .def("evaluate_plan",
           [](const PyOptimizer& o, const Trajectory& t) { return checkDict(o.optimizer().evaluatePlan(t)); },
           py::arg("trajectory"));

  py::class_<PyIncrementalPlanner>(m, "IncrementalPlanner",
                                   "Risk-aware iGPMP2's replanning step (optim/igpmp2_planner.h).")
      .def(py::init<std::shared_ptr<World>, RobotModel, OptimizerSettings, std::shared_ptr<RiskCost>,
                    Eigen::VectorXd, const std::vector<std::shared_ptr<CostTerm>>&, int, double>(),
           py::arg("world"), py::arg("robot"), py::arg("settings"), py::arg("risk_cost"),
           py::arg("goal_q"), py::arg("user_terms") = std::vector<std::shared_ptr<CostTerm>>{},
           py::arg("reference_points_per_interval") = 20, py::arg("nominal_speed_mps") = 0.0,
           py::keep_alive<1, 7>())
      .def("start",
           [](PyIncrementalPlanner& p, double t, const Eigen::VectorXd& q,
              const std::optional<Eigen::VectorXd>& q_dot) { return p.start(robotState(t, q, q_dot)); },
           py::arg("t"), py::arg("q"), py::arg("q_dot") = py::none())
      .def("update",
           [](PyIncrementalPlanner& p, double t, const Eigen::VectorXd& q,
              const std::optional<Eigen::VectorXd>& q_dot) { return p.update(robotState(t, q, q_dot)); },
           py::arg("t"), py::arg("q"), py::arg("q_dot") = py::none(),
           "Replans at the next support time t (the robot's state there).")
      .def("next_move_end_time",
           [](const PyIncrementalPlanner& p, double t, const Eigen::VectorXd& q,
              const std::optional<Eigen::VectorXd>& q_dot) {
             return p.planner().nextMoveEndTime(robotState(t, q, q_dot));
           },
           py::arg("t"), py::arg("q"), py::arg("q_dot") = py::none())
      .def_property_readonly("trajectory", [](const PyIncrementalPlanner& p) { return p.planner().trajectory(); })
      .def_property_readonly("current_index", [](const PyIncrementalPlanner& p) { return p.planner().currentIndex(); })
      .def_property_readonly("last_result", [](const PyIncrementalPlanner& p) { return p.planner().lastResult(); });
}

}  // namespace riskplan_python
