#pragma once
// Shared by the binding sources of the riskplan Python module (python/src/*.cpp). Only the
// library's public headers are included here.

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <riskplan/optim/cost_term.h>
#include <riskplan/optim/online_planner.h>

namespace riskplan_python {

namespace py = pybind11;

// (n, 2) float64 array of positions, C-contiguous (converted once if it is not).
using Points = py::array_t<double, py::array::c_style | py::array::forcecast>;
// Rows of a (n, 2) array (a (2,) array is one row); throws std::invalid_argument otherwise.
Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>> pointRows(
    const Points& points, const char* name);
// A 1-D array of length n; a 1-D input gives a scalar when `scalar`.
py::object vectorOut(const Eigen::VectorXd& values, bool scalar);
// (n, 2) array, or a (2,) array when `scalar`.
py::object pointsOut(const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>& values,
                     bool scalar);

// The first Python exception raised inside a user cost term (or a progress callback) while
// the library ran with the GIL released; the binding that started the run raises it after
// the run returns. Shared by a term and every cost function it made.
class ErrorSink {
 public:
  // Stores the exception being handled (call with the GIL held, from a catch block).
  void capture(py::error_already_set& error);
  bool failed() const;
  // Raises the stored Python exception (GIL held) and clears it; no-op when none.
  void raiseIfFailed();
  void clear();

 private:
  mutable std::mutex mutex_;
  std::optional<py::error_already_set> error_;
};

// Thrown in C++ after a Python exception was stored in a sink, so that it unwinds the library
// as an ordinary std::exception (the Python object stays in the sink).
class PythonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Implemented by the two Python cost-term trampolines.
class PythonTerm {
 public:
  virtual ~PythonTerm() = default;
  const std::shared_ptr<ErrorSink>& sink() const { return sink_; }

 private:
  std::shared_ptr<ErrorSink> sink_ = std::make_shared<ErrorSink>();
};

// User terms given from Python, and the sinks of those written in Python.
struct UserTerms {
  std::vector<std::shared_ptr<const riskplan::CostTerm>> terms;
  std::vector<std::shared_ptr<ErrorSink>> sinks;
  void clear();           // clears the sinks before a run
  void raiseIfFailed();   // after a run, GIL held
};
UserTerms userTerms(const std::vector<std::shared_ptr<riskplan::CostTerm>>& terms);

// Runs f with the GIL released; raises the first Python exception a user term stored while
// it ran (also when the library went on after it: a failed evaluation is a failed solve).
template <typename F>
auto withoutGil(UserTerms& terms, F&& f) {
  terms.clear();
  std::optional<decltype(f())> result;
  try {
    py::gil_scoped_release release;
    result.emplace(f());
  } catch (...) {
    terms.raiseIfFailed();
    throw;
  }
  terms.raiseIfFailed();
  return std::move(*result);
}

// A reference as an (m, 1 + 2d) array: columns t, q (d), q_dot (d).
py::array_t<double> referenceArray(const std::vector<riskplan::ReferenceSample>& reference);
// PlanUpdate as a dict (plan as referenceArray).
py::dict planUpdateDict(const riskplan::PlanUpdate& update);
// A RobotState from t, q and q_dot (zeros when None).
riskplan::RobotState robotState(double t, const Eigen::VectorXd& q,
                                const std::optional<Eigen::VectorXd>& q_dot);

void bindCore(py::module_& m);
void bindGp(py::module_& m);
void bindOptim(py::module_& m);
void bindScenario(py::module_& m);
void bindCampaign(py::module_& m);

}  // namespace riskplan_python

