"""GP predictions against the closed form, gradients against finite differences; the risk
metrics' coefficients and the risk cost's gradient."""
import math

import numpy as np
import pytest
import riskplan

SF2, ELL, SN2 = 25.0, 0.8, 0.1
X = np.array([[0.0, 0.0], [1.0, 0.5], [2.0, -0.3], [0.4, 1.2]])
Z = np.array([3.0, 7.5, 1.0, 4.0])
QUERIES = np.array([[0.3, 0.2], [1.5, 0.1], [-0.5, 0.7], [2.2, 1.4]])
FD_STEP = 1e-6
FD_TOLERANCE = 1e-5


def kernel(a, b):
    d2 = ((a[:, None, :] - b[None, :, :]) ** 2).sum(-1)
    return SF2 * np.exp(-d2 / (2 * ELL**2))


@pytest.fixture
def gp():
    gp = riskplan.GaussianProcess(signal_variance=SF2, length_scale=ELL, noise_variance=SN2)
    gp.add_samples(X, Z)
    return gp


def test_prediction_is_the_closed_form(gp):
    K = kernel(X, X) + SN2 * np.eye(len(X))
    k = kernel(QUERIES, X)
    mean = k @ np.linalg.solve(K, Z)
    variance = SF2 - np.einsum("ij,ji->i", k, np.linalg.solve(K, k.T))
    p = gp.predict(QUERIES)
    np.testing.assert_allclose(p.mean, mean, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(p.variance, variance, rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(p.stddev, np.sqrt(variance), rtol=1e-8)
    np.testing.assert_allclose(gp.predict_mean(QUERIES), mean, rtol=1e-10, atol=1e-10)
    assert p.d_mean is None  # not asked for


def test_prior_without_samples():
    gp = riskplan.GaussianProcess(SF2, ELL, SN2)
    p = gp.predict(np.array([[3.0, 4.0]]))
    assert p.mean[0] == 0.0 and p.variance[0] == pytest.approx(SF2)


def test_gradients_match_finite_differences(gp):
    p = gp.predict(QUERIES, with_gradient=True)
    for axis in range(2):
        step = np.zeros(2)
        step[axis] = FD_STEP
        plus, minus = gp.predict(QUERIES + step), gp.predict(QUERIES - step)
        np.testing.assert_allclose(p.d_mean[:, axis], (plus.mean - minus.mean) / (2 * FD_STEP),
                                   atol=FD_TOLERANCE)
        np.testing.assert_allclose(p.d_variance[:, axis],
                                   (plus.variance - minus.variance) / (2 * FD_STEP), atol=FD_TOLERANCE)
        np.testing.assert_allclose(p.d_stddev[:, axis],
                                   (plus.stddev - minus.stddev) / (2 * FD_STEP), atol=FD_TOLERANCE)


def test_single_point_gives_scalars(gp):
    assert isinstance(gp.predict_mean(np.array([0.3, 0.2])), float)
    assert gp.num_samples == 4
    np.testing.assert_array_equal(gp.positions, X)
    np.testing.assert_array_equal(gp.values, Z)


def test_bad_input_raises(gp):
    with pytest.raises(ValueError):
        gp.add_sample(np.array([math.nan, 0.0]), 1.0)
    with pytest.raises(ValueError):
        gp.predict(np.zeros((3, 3)))
    with pytest.raises(ValueError):
        gp.add_samples(X, Z[:2])
    with pytest.raises(ValueError):
        riskplan.GaussianProcess(signal_variance=-1.0)


def test_log_likelihood_and_fit():
    rng = np.random.default_rng(3)
    positions = rng.uniform(0, 5, size=(40, 2))
    truth = 10 * np.exp(-((positions - 2.5) ** 2).sum(1) / 2)
    values = truth + rng.normal(0, 0.3, size=40)
    gp = riskplan.GaussianProcess(signal_variance=1.0, length_scale=0.1, noise_variance=1.0)
    gp.add_samples(positions, values)
    before, gradient = gp.log_marginal_likelihood()
    assert gradient.shape == (3,)
    report = gp.fit_hyperparameters()
    after, _ = gp.log_marginal_likelihood()
    assert after > before
    assert report["final_log_likelihood"] == pytest.approx(after)
    assert gp.hyperparameters == pytest.approx(report["fitted"])
    assert report["fitted"]["length_scale"] > 0.5


def test_risk_metric_coefficients():
    var = riskplan.RiskMetric("var", 0.05)
    cvar = riskplan.RiskMetric("cvar", 0.05)
    z = 1.6448536269514722  # Φ⁻¹(0.95)
    assert var.coefficient == pytest.approx(z, abs=1e-12)
    assert cvar.coefficient == pytest.approx(math.exp(-z * z / 2) / math.sqrt(2 * math.pi) / 0.05,
                                             abs=1e-10)
    assert riskplan.RiskMetric("expectation", 0.05).coefficient == 0.0
    assert riskplan.standard_normal_quantile(0.95) == pytest.approx(z, abs=1e-12)
    np.testing.assert_allclose(cvar.value(np.array([1.0, 2.0]), np.array([0.5, 1.0])),
                               [1 + 0.5 * cvar.coefficient, 2 + cvar.coefficient])
    with pytest.raises(ValueError):
        riskplan.RiskMetric("cvar", 1.5)
    with pytest.raises(ValueError):
        riskplan.RiskMetric("worst", 0.1)


def test_risk_cost_value_and_gradient(gp):
    alpha = 8.0
    cost = riskplan.RiskCost(gp, alpha=alpha, beta=0.1, metric="cvar", gamma=0.5, gradient="exact")
    # r_β above α at the first two and far away (the prior's c_β s_f = 8.8), under it elsewhere.
    points = np.array([[1.0, 0.4], [0.9, 0.6], [1.6, 0.0], [5.0, 5.0], [0.1, 0.1], [2.0, -0.3]])
    v = cost.evaluate(points)
    p = gp.predict(points)
    risk = p.mean + cost.metric.coefficient * p.stddev
    np.testing.assert_allclose(v.risk, risk, rtol=1e-10)
    np.testing.assert_allclose(v.phi, alpha - risk, rtol=1e-10)
    np.testing.assert_allclose(v.cost, np.maximum(np.exp(-0.5 * (alpha - risk)), 1.0), rtol=1e-10)
    np.testing.assert_array_equal(v.cost > 1.0, [True, True, False, True, False, False])
    np.testing.assert_array_equal(v.gradient[[2, 4, 5]], 0.0)  # f = 1 is flat
    for axis in range(2):
        step = np.zeros(2)
        step[axis] = FD_STEP
        fd = (cost.evaluate(points + step).cost - cost.evaluate(points - step).cost) / (2 * FD_STEP)
        np.testing.assert_allclose(v.gradient[:, axis], fd, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(cost.risk(points), risk, rtol=1e-10)


def test_risk_cost_sees_new_samples(gp):
    cost = riskplan.RiskCost(gp, alpha=5.0, beta=0.1)
    far = np.array([6.0, 6.0])
    before = cost.risk(far)
    gp.add_sample(far, 50.0)
    assert cost.risk(far) > before + 10
    assert cost.gp is not None and cost.gp.num_samples == 5
