// World, robot and hazard (core), the GP, risk metrics and the risk cost (gp).

#include <riskplan/core/hazard_field.h>
#include <riskplan/core/robot_model.h>
#include <riskplan/core/world.h>
#include <riskplan/gp/gaussian_process.h>
#include <riskplan/gp/risk_cost.h>
#include <riskplan/gp/risk_metric.h>

#include "common.h"

namespace riskplan_python {

using namespace riskplan;
using RowPoints = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

namespace {

// Posterior at many points: arrays of length n ((n, 2) for the gradients).
struct PredictionBatch {
  Eigen::VectorXd mean, variance, stddev;
  RowPoints d_mean, d_variance, d_stddev;
  bool with_gradient = false;
};

// Risk cost at many points.
struct RiskCostBatch {
  Eigen::VectorXd risk, phi, cost;
  RowPoints gradient;
};

RiskGradientForm parseGradientForm(const std::string& name) {
  if (name == "exact") return RiskGradientForm::kExact;
  if (name == "conservative") return RiskGradientForm::kConservative;
  throw std::invalid_argument("gradient must be 'exact' or 'conservative', not '" + name + "'");
}

py::dict hyperparameterDict(const GpHyperparameters& h) {
  py::dict d;
  d["signal_variance"] = h.signal_variance;
  d["length_scale"] = h.length_scale;
  d["noise_variance"] = h.noise_variance;
  return d;
}

GpHyperparameters hyperparameters(double signal_variance, double length_scale,
                                  double noise_variance) {
  GpHyperparameters h;
  h.signal_variance = signal_variance;
  h.length_scale = length_scale;
  h.noise_variance = noise_variance;
  return h;
}

}  // namespace

void bindCore(py::module_& m) {
  py::class_<World, std::shared_ptr<World>>(m, "World",
                                            "Occupancy grid, SDF and bounds of a scenario "
                                            "(Scenario.world()).")
      .def_property_readonly("bounds_min", [](const World& w) { return w.bounds.min; })
      .def_property_readonly("bounds_max", [](const World& w) { return w.bounds.max; })
      .def_property_readonly("resolution", [](const World& w) { return w.occupancy.resolution(); })
      .def_property_readonly("origin", [](const World& w) { return w.occupancy.origin(); })
      .def_property_readonly(
          "occupancy",
          [](const World& w) {
            const OccupancyGrid& g = w.occupancy;
            py::array_t<bool> out({g.height(), g.width()});
            auto cells = out.mutable_unchecked<2>();
            for (int iy = 0; iy < g.height(); ++iy)
              for (int ix = 0; ix < g.width(); ++ix) cells(iy, ix) = g.occupied(ix, iy);
            return out;
          },
          "(height, width) bool array, row iy = y index: occupancy[iy, ix] at cell centre "
          "origin + resolution * (ix + 0.5, iy + 0.5)")
      .def(
          "distance",
          [](const World& w, const Points& points) {
            const auto rows = pointRows(points, "points");
            Eigen::VectorXd out(rows.rows());
            for (Eigen::Index i = 0; i < rows.rows(); ++i)
              out(i) = w.sdf.distance(rows.row(i).transpose());
            return vectorOut(out, points.ndim() == 1);
          },
          py::arg("points"), "Signed distance (m) to obstacles and the bounds' walls.");

  py::class_<RobotModel>(m, "RobotModel")
      .def_property_readonly("type", [](const RobotModel& r) { return toString(r.type()); })
      .def_property_readonly("configuration_dim", &RobotModel::configurationDim)
      .def_property_readonly("state_dim", &RobotModel::stateDim)
      .def_property_readonly("bounding_radius", &RobotModel::boundingRadius)
      .def_property_readonly("spheres", [](const RobotModel& r) {
        py::list out;
        for (const BodySphere& s : r.spheres()) out.append(py::make_tuple(s.radius, s.offset));
        return out;
      });

  py::class_<HazardField>(m, "HazardField", "The true hazard g of a scenario.")
      .def(
          "__call__",
          [](const HazardField& h, const Points& points) {
            const auto rows = pointRows(points, "points");
            Eigen::VectorXd out(rows.rows());
            for (Eigen::Index i = 0; i < rows.rows(); ++i) out(i) = h.value(rows.row(i).transpose());
            return vectorOut(out, points.ndim() == 1);
          },
          py::arg("points"), "g at (2,) or (n, 2) positions.")
      .def(
          "gradient",
          [](const HazardField& h, const Points& points) {
            const auto rows = pointRows(points, "points");
            RowPoints out(rows.rows(), 2);
            for (Eigen::Index i = 0; i < rows.rows(); ++i) {
              Eigen::Vector2d g;
              h.value(rows.row(i).transpose(), &g);
              out.row(i) = g.transpose();
            }
            return pointsOut(out, points.ndim() == 1);
          },
          py::arg("points"))
      .def_property_readonly("peaks", [](const HazardField& h) {
        RowPoints out(h.sources().size(), 2);
        for (std::size_t i = 0; i < h.sources().size(); ++i) out.row(i) = h.sources()[i].peak();
        return out;
      });
}

void bindGp(py::module_& m) {
  py::class_<PredictionBatch>(m, "GpPrediction",
                              "Posterior of the latent hazard at the query points (arrays; "
                              "scalars/(2,) for a single (2,) query).")
      .def_readonly("mean", &PredictionBatch::mean)
      .def_readonly("variance", &PredictionBatch::variance)
      .def_readonly("stddev", &PredictionBatch::stddev)
      .def_property_readonly("d_mean", [](const PredictionBatch& p) -> py::object {
        if (!p.with_gradient) return py::none();
        return py::cast(p.d_mean);
      })
      .def_property_readonly("d_variance", [](const PredictionBatch& p) -> py::object {
        if (!p.with_gradient) return py::none();
        return py::cast(p.d_variance);
      })
      .def_property_readonly("d_stddev", [](const PredictionBatch& p) -> py::object {
        if (!p.with_gradient) return py::none();
        return py::cast(p.d_stddev);
      });

  py::class_<GaussianProcess, std::shared_ptr<GaussianProcess>>(
      m, "GaussianProcess",
      "Zero-mean GP over 2-D positions, squared-exponential kernel, grown online "
      "(gp/gaussian_process.h).")
      .def(py::init([](double signal_variance, double length_scale, double noise_variance) {
             return std::make_shared<GaussianProcess>(
                 hyperparameters(signal_variance, length_scale, noise_variance));
           }),
           py::arg("signal_variance") = 400.0, py::arg("length_scale") = 1.0,
           py::arg("noise_variance") = 0.5)
      .def(
          "add_sample",
          [](GaussianProcess& gp, const Eigen::Vector2d& x, double z) { gp.addSample(x, z); },
          py::arg("position"), py::arg("value"))
      .def(
          "add_samples",
          [](GaussianProcess& gp, const Points& positions,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& values) {
            const auto rows = pointRows(positions, "positions");
            if (values.ndim() != 1 || values.shape(0) != rows.rows())
              throw std::invalid_argument("values must have shape (n,) for positions of shape (n, 2)");
            for (Eigen::Index i = 0; i < rows.rows(); ++i)
              gp.addSample(rows.row(i).transpose(), values.data()[i]);
          },
          py::arg("positions"), py::arg("values"), "Appends samples in order (O(n^2) each).")
      .def_property_readonly("num_samples", &GaussianProcess::numSamples)
      .def_property_readonly("positions", [](const GaussianProcess& gp) {
        RowPoints out(gp.positions().size(), 2);
        for (std::size_t i = 0; i < gp.positions().size(); ++i) out.row(i) = gp.positions()[i];
        return out;
      })
      .def_property_readonly("values", [](const GaussianProcess& gp) {
        return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(gp.values().data(),
                                                                 gp.values().size()));
      })
      .def_property_readonly("hyperparameters",
                             [](const GaussianProcess& gp) { return hyperparameterDict(gp.hyperparameters()); })
      .def(
          "set_hyperparameters",
          [](GaussianProcess& gp, double signal_variance, double length_scale,
             double noise_variance) {
            gp.setHyperparameters(hyperparameters(signal_variance, length_scale, noise_variance));
          },
          py::arg("signal_variance"), py::arg("length_scale"), py::arg("noise_variance"))
      .def(
          "predict",
          [](const GaussianProcess& gp, const Points& points, bool with_gradient) {
            const auto rows = pointRows(points, "points");
            const Eigen::Index n = rows.rows();
            PredictionBatch out;
            out.with_gradient = with_gradient;
            out.mean.resize(n);
            out.variance.resize(n);
            out.stddev.resize(n);
            if (with_gradient) {
              out.d_mean.resize(n, 2);
              out.d_variance.resize(n, 2);
              out.d_stddev.resize(n, 2);
            }
            {
              // The GIL stays held: another Python thread could add a sample meanwhile, and
              // the GP needs exclusive access for that (gaussian_process.h).
              for (Eigen::Index i = 0; i < n; ++i) {
                const GpPrediction p = gp.predict(rows.row(i).transpose(), with_gradient);
                out.mean(i) = p.mean;
                out.variance(i) = p.variance;
                out.stddev(i) = p.stddev;
                if (with_gradient) {
                  out.d_mean.row(i) = p.d_mean.transpose();
                  out.d_variance.row(i) = p.d_variance.transpose();
                  out.d_stddev.row(i) = p.d_stddev.transpose();
                }
              }
            }
            return out;
          },
          py::arg("points"), py::arg("with_gradient") = false,
          "Posterior N(mean, variance) of the latent hazard (noise not added) at (n, 2) points.")
      .def(
          "predict_mean",
          [](const GaussianProcess& gp, const Points& points) {
            const auto rows = pointRows(points, "points");
            Eigen::VectorXd out(rows.rows());
            for (Eigen::Index i = 0; i < rows.rows(); ++i) out(i) = gp.predictMean(rows.row(i).transpose());
            return vectorOut(out, points.ndim() == 1);
          },
          py::arg("points"))
      .def("gradient_covariance", &GaussianProcess::gradientCovariance, py::arg("position"),
           "Cov[dg/dx | D] (2x2) at one position.")
      .def(
          "log_marginal_likelihood",
          [](const GaussianProcess& gp) {
            Eigen::Vector3d gradient;
            const double value = gp.logMarginalLikelihood(&gradient);
            return py::make_tuple(value, gradient);
          },
          "(log p(z | X), gradient w.r.t. (log s_f^2, log l, log sigma_n^2)).")
      .def(
          "fit_hyperparameters",
          [](GaussianProcess& gp, std::optional<py::dict> lower, std::optional<py::dict> upper) {
            GpHyperparameterBounds bounds;
            auto apply = [](const py::dict& d, GpHyperparameters& h) {
              for (auto item : d) {
                const std::string key = py::cast<std::string>(item.first);
                const double value = py::cast<double>(item.second);
                if (key == "signal_variance") h.signal_variance = value;
                else if (key == "length_scale") h.length_scale = value;
                else if (key == "noise_variance") h.noise_variance = value;
                else throw std::invalid_argument("unknown hyperparameter '" + key + "'");
              }
            };
            if (lower) apply(*lower, bounds.lower);
            if (upper) apply(*upper, bounds.upper);
            GpFitReport report;
            report = gp.fitHyperparameters(bounds);  // GIL held: the GP is being changed
            py::dict out;
            out["initial"] = hyperparameterDict(report.initial);
            out["fitted"] = hyperparameterDict(report.fitted);
            out["initial_log_likelihood"] = report.initial_log_likelihood;
            out["final_log_likelihood"] = report.final_log_likelihood;
            out["iterations"] = report.iterations;
            out["converged"] = report.converged;
            out["message"] = report.message;
            return out;
          },
          py::arg("lower") = py::none(), py::arg("upper") = py::none(),
          "Maximises the log marginal likelihood (L-BFGS in log space, within bounds given as "
          "dicts of hyperparameters); needs >= 2 samples. Returns the fit report as a dict.")
      .def_property_readonly("revision", &GaussianProcess::revision);

  m.def("standard_normal_quantile", &standardNormalQuantile, py::arg("p"));

  py::class_<RiskMetric>(m, "RiskMetric", "r = mean + c_beta * stddev (gp/risk_metric.h).")
      .def(py::init([](const std::string& kind, double beta) {
             return RiskMetric(parseRiskMetricKind(kind), beta);
           }),
           py::arg("kind") = "cvar", py::arg("beta") = 0.05)
      .def(
          "value",
          [](const RiskMetric& r, const py::object& mean, const py::object& stddev) {
            // mean + c_beta * stddev, broadcast by numpy (scalars or arrays).
            const py::module_ np = py::module_::import("numpy");
            return np.attr("add")(mean, np.attr("multiply")(r.coefficient(), stddev));
          },
          py::arg("mean"), py::arg("stddev"))
      .def_property_readonly("coefficient", &RiskMetric::coefficient)
      .def_property_readonly("kind", [](const RiskMetric& r) { return toString(r.kind()); })
      .def_property_readonly("beta", &RiskMetric::beta);

  py::class_<RiskCostBatch>(m, "RiskCostValue", "Risk cost at the query points (arrays).")
      .def_readonly("risk", &RiskCostBatch::risk)
      .def_readonly("phi", &RiskCostBatch::phi)
      .def_readonly("cost", &RiskCostBatch::cost)
      .def_readonly("gradient", &RiskCostBatch::gradient);

  py::class_<RiskCost, std::shared_ptr<RiskCost>>(
      m, "RiskCost",
      "f(x) = max(exp(-gamma (alpha - r_beta(g(x)))), 1) on a GP it shares (gp/risk_cost.h): "
      "samples added to the GP later are seen by the next evaluation.")
      .def(py::init([](std::shared_ptr<GaussianProcess> gp, double alpha, double beta,
                       const std::string& metric, double gamma, const std::string& gradient) {
             if (!gp) throw std::invalid_argument("gp must be a GaussianProcess, not None");
             RiskCostParameters p;
             p.alpha = alpha;
             p.beta = beta;
             p.metric = parseRiskMetricKind(metric);
             p.gamma = gamma;
             p.gradient_form = parseGradientForm(gradient);
             return std::make_shared<RiskCost>(gp, p);
           }),
           py::arg("gp"), py::arg("alpha") = 30.0, py::arg("beta") = 0.05,
           py::arg("metric") = "cvar", py::arg("gamma") = 0.1, py::arg("gradient") = "exact",
           py::keep_alive<1, 2>())
      .def(
          "evaluate",
          [](const RiskCost& cost, const Points& points) {
            const auto rows = pointRows(points, "points");
            const Eigen::Index n = rows.rows();
            RiskCostBatch out;
            out.risk.resize(n);
            out.phi.resize(n);
            out.cost.resize(n);
            out.gradient.resize(n, 2);
            for (Eigen::Index i = 0; i < n; ++i) {
              const RiskCostValue v = cost.evaluate(rows.row(i).transpose(), true);
              out.risk(i) = v.risk;
              out.phi(i) = v.phi;
              out.cost(i) = v.cost;
              out.gradient.row(i) = v.gradient.transpose();
            }
            return out;
          },
          py::arg("points"), "r_beta, phi = alpha - r_beta, f and grad f at (n, 2) points.")
      .def(
          "risk",
          [](const RiskCost& cost, const Points& points) {
            const auto rows = pointRows(points, "points");
            Eigen::VectorXd out(rows.rows());
            for (Eigen::Index i = 0; i < rows.rows(); ++i) out(i) = cost.risk(rows.row(i).transpose());
            return vectorOut(out, points.ndim() == 1);
          },
          py::arg("points"))
      .def_property_readonly("alpha", [](const RiskCost& c) { return c.parameters().alpha; })
      .def_property_readonly("beta", [](const RiskCost& c) { return c.parameters().beta; })
      .def_property_readonly("gamma", [](const RiskCost& c) { return c.parameters().gamma; })
      .def_property_readonly("metric", [](const RiskCost& c) { return c.metric(); })
      .def_property_readonly("gp", [](const RiskCost& c) {
        // The same GP object the cost reads (shared, not a copy).
        return std::const_pointer_cast<GaussianProcess>(c.gpHandle());
      });
}

}  // namespace riskplan_python
