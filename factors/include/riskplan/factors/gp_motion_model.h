#pragma once
// Constant-velocity Gaussian-process motion prior (white noise on acceleration),
// docs/math.md#gp-prior, #gp-interpolation. A support state is x = [q; q̇] ∈ R^{2d}; times in s.
//
//   Φ(τ)   = [[I, τI], [0, I]]
//   Q(τ)   = [[τ³/3·Qc, τ²/2·Qc], [τ²/2·Qc, τ·Qc]]
//   Q(τ)⁻¹ = [[12/τ³·Qc⁻¹, −6/τ²·Qc⁻¹], [−6/τ²·Qc⁻¹, 4/τ·Qc⁻¹]]
//
// Between support states x_i (t_i) and x_{i+1} (t_i + Δ) the GP mean at t_i + τ is
//   x(τ) = Λ(τ) x_i + Ψ(τ) x_{i+1},
//   Λ(τ) = Φ(τ) − Q(τ)Φ(Δ−τ)ᵀQ(Δ)⁻¹Φ(Δ),   Ψ(τ) = Q(τ)Φ(Δ−τ)ᵀQ(Δ)⁻¹.
// Every 2×2 block of Λ and Ψ is a scalar times I_d and does not depend on Qc; with s = τ/Δ
//   Λ = [[1−3s²+2s³, Δ(s−2s²+s³)], [−6s(1−s)/Δ, 1−4s+3s²]]
//   Ψ = [[3s²−2s³,   Δ(s³−s²)   ], [ 6s(1−s)/Δ, 3s²−2s  ]]
// so the position is the cubic Hermite spline through (q_i, q̇_i, q_{i+1}, q̇_{i+1}).
//
// The matrix functions are instantiated for d = 2 (point robot) and d = 3 (car).

#include <Eigen/Core>

namespace riskplan {

template <int D>
using ConfigMatrix = Eigen::Matrix<double, D, D>;
template <int D>
using StateVector = Eigen::Matrix<double, 2 * D, 1>;
template <int D>
using StateMatrix = Eigen::Matrix<double, 2 * D, 2 * D>;

// Φ(τ). Any τ (negative τ propagates backwards).
template <int D>
StateMatrix<D> gpTransition(double tau_s);

// Q(τ) and Q(τ)⁻¹. Throw std::invalid_argument for τ ≤ 0 (or non-finite) or a Qc that is
// not symmetric positive definite.
template <int D>
StateMatrix<D> gpProcessCovariance(double tau_s, const ConfigMatrix<D>& qc);
template <int D>
StateMatrix<D> gpProcessInformation(double tau_s, const ConfigMatrix<D>& qc);

// Upper-triangular U with UᵀU = Q(τ)⁻¹, so r = U e has ½‖r‖² = ½ eᵀQ(τ)⁻¹e. (The upper
// factor of the information matrix; L of LLᵀ = Q⁻¹ would need r = Lᵀe, which is the same.)
template <int D>
StateMatrix<D> gpWhitening(double tau_s, const ConfigMatrix<D>& qc);

// The scalar blocks of Λ(τ) and Ψ(τ) (each multiplies I_d). Rows: q, q̇; columns: q, q̇.
struct GpInterpolationCoefficients {
  double lambda_qq = 1.0, lambda_qv = 0.0, lambda_vq = 0.0, lambda_vv = 1.0;
  double psi_qq = 0.0, psi_qv = 0.0, psi_vq = 0.0, psi_vv = 0.0;
};

// Closed form above. Throws std::invalid_argument unless Δ > 0 and 0 ≤ τ ≤ Δ.
GpInterpolationCoefficients gpInterpolationCoefficients(double tau_s, double dt_s);

// Λ(τ), Ψ(τ) as full 2d×2d matrices (for tests and dense use).
template <int D>
StateMatrix<D> gpInterpolationLambda(const GpInterpolationCoefficients& c);
template <int D>
StateMatrix<D> gpInterpolationPsi(const GpInterpolationCoefficients& c);

// x(τ) = Λ x_i + Ψ x_{i+1} for configuration dimension d (arrays of 2d). Templated on the
// scalar so that autodiff twins in tests share it.
template <typename T>
void gpInterpolateState(const GpInterpolationCoefficients& c, int d, const T* x_i, const T* x_next,
                        T* x_tau) {
  for (int j = 0; j < d; ++j) {
    x_tau[j] = c.lambda_qq * x_i[j] + c.lambda_qv * x_i[d + j] + c.psi_qq * x_next[j] +
               c.psi_qv * x_next[d + j];
    x_tau[d + j] = c.lambda_vq * x_i[j] + c.lambda_vv * x_i[d + j] + c.psi_vq * x_next[j] +
                   c.psi_vv * x_next[d + j];
  }
}

// Only the configuration part q(τ) (array of d): what obstacle and risk factors need.
template <typename T>
void gpInterpolateConfiguration(const GpInterpolationCoefficients& c, int d, const T* x_i,
                                const T* x_next, T* q_tau) {
  for (int j = 0; j < d; ++j) {
    q_tau[j] = c.lambda_qq * x_i[j] + c.lambda_qv * x_i[d + j] + c.psi_qq * x_next[j] +
               c.psi_qv * x_next[d + j];
  }
}

// Chain rule for a residual that depends on q(τ) only: given d_r_d_q = ∂r/∂q(τ) (d values),
// writes its rows of ∂r/∂x_i and ∂r/∂x_{i+1} (2d values each, either may be null):
//   [λ_qq·∂r/∂q, λ_qv·∂r/∂q]  and  [ψ_qq·∂r/∂q, ψ_qv·∂r/∂q].
inline void gpChainConfigurationJacobian(const GpInterpolationCoefficients& c, int d,
                                         const double* d_r_d_q, double* d_r_d_x_i,
                                         double* d_r_d_x_next) {
  for (int j = 0; j < d; ++j) {
    if (d_r_d_x_i != nullptr) {
      d_r_d_x_i[j] = c.lambda_qq * d_r_d_q[j];
      d_r_d_x_i[d + j] = c.lambda_qv * d_r_d_q[j];
    }
    if (d_r_d_x_next != nullptr) {
      d_r_d_x_next[j] = c.psi_qq * d_r_d_q[j];
      d_r_d_x_next[d + j] = c.psi_qv * d_r_d_q[j];
    }
  }
}

extern template StateMatrix<2> gpTransition<2>(double);
extern template StateMatrix<3> gpTransition<3>(double);
extern template StateMatrix<2> gpProcessCovariance<2>(double, const ConfigMatrix<2>&);
extern template StateMatrix<3> gpProcessCovariance<3>(double, const ConfigMatrix<3>&);
extern template StateMatrix<2> gpProcessInformation<2>(double, const ConfigMatrix<2>&);
extern template StateMatrix<3> gpProcessInformation<3>(double, const ConfigMatrix<3>&);
extern template StateMatrix<2> gpWhitening<2>(double, const ConfigMatrix<2>&);
extern template StateMatrix<3> gpWhitening<3>(double, const ConfigMatrix<3>&);
extern template StateMatrix<2> gpInterpolationLambda<2>(const GpInterpolationCoefficients&);
extern template StateMatrix<3> gpInterpolationLambda<3>(const GpInterpolationCoefficients&);
extern template StateMatrix<2> gpInterpolationPsi<2>(const GpInterpolationCoefficients&);
extern template StateMatrix<3> gpInterpolationPsi<3>(const GpInterpolationCoefficients&);

}  // namespace riskplan
