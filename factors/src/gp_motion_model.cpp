#include "riskplan/factors/gp_motion_model.h"
#include "riskplan/core/format.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string>

namespace riskplan {
namespace {

void requirePositiveTime(double tau_s, const char* what) {
  if (!(tau_s > 0.0) || !std::isfinite(tau_s)) {
    throw std::invalid_argument(std::string(what) + " must be positive and finite, got " +
                                formatNumber(tau_s));
  }
}

// Qc⁻¹ via Cholesky; rejects a Qc that is not symmetric positive definite.
template <int D>
ConfigMatrix<D> spdInverse(const ConfigMatrix<D>& qc) {
  constexpr double kSymmetryTolerance = 1e-12;
  if (!qc.allFinite() ||
      (qc - qc.transpose()).cwiseAbs().maxCoeff() > kSymmetryTolerance * (1.0 + qc.norm())) {
    throw std::invalid_argument("Qc must be a finite symmetric matrix");
  }
  Eigen::LLT<ConfigMatrix<D>> llt(qc);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument("Qc must be positive definite");
  }
  return llt.solve(ConfigMatrix<D>::Identity());
}

}  // namespace

template <int D>
StateMatrix<D> gpTransition(double tau_s) {
  StateMatrix<D> phi = StateMatrix<D>::Identity();
  phi.template topRightCorner<D, D>().diagonal().setConstant(tau_s);
  return phi;
}

template <int D>
StateMatrix<D> gpProcessCovariance(double tau_s, const ConfigMatrix<D>& qc) {
  requirePositiveTime(tau_s, "GP interval tau_s");
  spdInverse<D>(qc);  // validation only
  const double t2 = tau_s * tau_s;
  StateMatrix<D> q;
  q.template topLeftCorner<D, D>() = (t2 * tau_s / 3.0) * qc;
  q.template topRightCorner<D, D>() = (t2 / 2.0) * qc;
  q.template bottomLeftCorner<D, D>() = (t2 / 2.0) * qc;
  q.template bottomRightCorner<D, D>() = tau_s * qc;
  return q;
}

template <int D>
StateMatrix<D> gpProcessInformation(double tau_s, const ConfigMatrix<D>& qc) {
  requirePositiveTime(tau_s, "GP interval tau_s");
  const ConfigMatrix<D> qc_inv = spdInverse<D>(qc);
  const double t2 = tau_s * tau_s;
  StateMatrix<D> info;
  info.template topLeftCorner<D, D>() = (12.0 / (t2 * tau_s)) * qc_inv;
  info.template topRightCorner<D, D>() = (-6.0 / t2) * qc_inv;
  info.template bottomLeftCorner<D, D>() = (-6.0 / t2) * qc_inv;
  info.template bottomRightCorner<D, D>() = (4.0 / tau_s) * qc_inv;
  return info;
}

template <int D>
StateMatrix<D> gpWhitening(double tau_s, const ConfigMatrix<D>& qc) {
  const StateMatrix<D> info = gpProcessInformation<D>(tau_s, qc);
  Eigen::LLT<StateMatrix<D>> llt(info);
  if (llt.info() != Eigen::Success) {
    throw std::invalid_argument(
        "Q(tau)^-1 is not positive definite (tau_s = " + formatNumber(tau_s) + ")");
  }
  return llt.matrixU();
}

GpInterpolationCoefficients gpInterpolationCoefficients(double tau_s, double dt_s) {
  requirePositiveTime(dt_s, "GP interval dt_s");
  if (!(tau_s >= 0.0 && tau_s <= dt_s)) {
    throw std::invalid_argument("interpolation time tau_s = " + formatNumber(tau_s) +
                                " must lie in [0, dt_s = " + formatNumber(dt_s) + "]");
  }
  const double s = tau_s / dt_s;
  const double s2 = s * s;
  const double s3 = s2 * s;
  GpInterpolationCoefficients c;
  c.lambda_qq = 1.0 - 3.0 * s2 + 2.0 * s3;
  c.lambda_qv = dt_s * (s - 2.0 * s2 + s3);
  c.lambda_vq = -6.0 * s * (1.0 - s) / dt_s;
  c.lambda_vv = 1.0 - 4.0 * s + 3.0 * s2;
  c.psi_qq = 3.0 * s2 - 2.0 * s3;
  c.psi_qv = dt_s * (s3 - s2);
  c.psi_vq = 6.0 * s * (1.0 - s) / dt_s;
  c.psi_vv = 3.0 * s2 - 2.0 * s;
  return c;
}

namespace {
template <int D>
StateMatrix<D> expandBlocks(double qq, double qv, double vq, double vv) {
  StateMatrix<D> m = StateMatrix<D>::Zero();
  m.template topLeftCorner<D, D>().diagonal().setConstant(qq);
  m.template topRightCorner<D, D>().diagonal().setConstant(qv);
  m.template bottomLeftCorner<D, D>().diagonal().setConstant(vq);
  m.template bottomRightCorner<D, D>().diagonal().setConstant(vv);
  return m;
}
}  // namespace

template <int D>
StateMatrix<D> gpInterpolationLambda(const GpInterpolationCoefficients& c) {
  return expandBlocks<D>(c.lambda_qq, c.lambda_qv, c.lambda_vq, c.lambda_vv);
}

template <int D>
StateMatrix<D> gpInterpolationPsi(const GpInterpolationCoefficients& c) {
  return expandBlocks<D>(c.psi_qq, c.psi_qv, c.psi_vq, c.psi_vv);
}

template StateMatrix<2> gpTransition<2>(double);
template StateMatrix<3> gpTransition<3>(double);
template StateMatrix<2> gpProcessCovariance<2>(double, const ConfigMatrix<2>&);
template StateMatrix<3> gpProcessCovariance<3>(double, const ConfigMatrix<3>&);
template StateMatrix<2> gpProcessInformation<2>(double, const ConfigMatrix<2>&);
template StateMatrix<3> gpProcessInformation<3>(double, const ConfigMatrix<3>&);
template StateMatrix<2> gpWhitening<2>(double, const ConfigMatrix<2>&);
template StateMatrix<3> gpWhitening<3>(double, const ConfigMatrix<3>&);
template StateMatrix<2> gpInterpolationLambda<2>(const GpInterpolationCoefficients&);
template StateMatrix<3> gpInterpolationLambda<3>(const GpInterpolationCoefficients&);
template StateMatrix<2> gpInterpolationPsi<2>(const GpInterpolationCoefficients&);
template StateMatrix<3> gpInterpolationPsi<3>(const GpInterpolationCoefficients&);

}  // namespace riskplan
