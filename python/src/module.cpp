// The riskplan Python module: module definition, the error types, and the helpers the
// binding sources share (common.h).

#include <riskplan/core/version.h>
#include <riskplan/eval/campaign.h>
#include <riskplan/scenario/input_error.h>

#include "common.h"

namespace riskplan_python {

Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>> pointRows(
    const Points& points, const char* name) {
  using Rows = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>;
  if (points.ndim() == 1 && points.shape(0) == 2) return Rows(points.data(), 1, 2);
  if (points.ndim() == 2 && points.shape(1) == 2) return Rows(points.data(), points.shape(0), 2);
  throw std::invalid_argument(std::string(name) + " must have shape (2,) or (n, 2)");
}

py::object vectorOut(const Eigen::VectorXd& values, bool scalar) {
  if (scalar) return py::float_(values(0));
  return py::cast(values);
}

py::object pointsOut(const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>& values,
                     bool scalar) {
  if (scalar) return py::cast(Eigen::Vector2d(values.row(0).transpose()));
  return py::cast(values);
}

void ErrorSink::capture(py::error_already_set& error) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!error_) error_.emplace(std::move(error));
}

bool ErrorSink::failed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return error_.has_value();
}

void ErrorSink::raiseIfFailed() {
  std::optional<py::error_already_set> error;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    error.swap(error_);
  }
  if (error) throw std::move(*error);
}

void ErrorSink::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  error_.reset();
}

void UserTerms::clear() {
  for (const auto& sink : sinks) sink->clear();
}

void UserTerms::raiseIfFailed() {
  for (const auto& sink : sinks) sink->raiseIfFailed();
}

UserTerms userTerms(const std::vector<std::shared_ptr<riskplan::CostTerm>>& terms) {
  UserTerms out;
  for (const auto& term : terms) {
    if (!term) throw std::invalid_argument("user_terms: None is not a cost term");
    out.terms.push_back(term);
    if (const auto* python = dynamic_cast<const PythonTerm*>(term.get())) {
      out.sinks.push_back(python->sink());
    }
  }
  return out;
}

}  // namespace riskplan_python

namespace py = pybind11;

PYBIND11_MODULE(_riskplan, m) {
  m.doc() = "riskplan: risk-aware motion planning (C++ library bindings; docs/python.md)";
  m.attr("__version__") = riskplan::versionString();

  // ScenarioError(ValueError): what() is the CLI's one-line message; file, line, column, key
  // and detail (the message without location and key) are attributes.
  static py::exception<riskplan::ScenarioError> scenario_error(m, "ScenarioError",
                                                               PyExc_ValueError);
  static py::exception<riskplan::CampaignDirectoryError> directory_error(
      m, "CampaignDirectoryError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr pointer) {
    try {
      if (pointer) std::rethrow_exception(pointer);
    } catch (const riskplan::ScenarioError& e) {
      py::object error = py::reinterpret_borrow<py::object>(scenario_error.ptr())(e.what());
      error.attr("file") = e.location().file;
      error.attr("line") = e.location().line;
      error.attr("column") = e.location().column;
      error.attr("key") = e.keyPath();
      error.attr("detail") = e.message();
      PyErr_SetObject(scenario_error.ptr(), error.ptr());
    } catch (const riskplan::CampaignDirectoryError& e) {
      directory_error(e.what());
    } catch (const riskplan_python::PythonError& e) {
      // Only when a sink was not consulted (a bug here): still a Python exception, no abort.
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  riskplan_python::bindCore(m);
  riskplan_python::bindGp(m);
  riskplan_python::bindOptim(m);
  riskplan_python::bindScenario(m);
  riskplan_python::bindCampaign(m);
}
