"""The stability check on known matrices (analytic eigenvalues, brute force, the recursion)."""

import numpy as np
import pytest

from tdcflc.control import stability as S
from tdcflc.errors import ParameterError

# Two joints sharing a light link: eigenvalues of M are 1.9 and 0.1, so with D = I the
# eigenvalues of M^-1 D are 1/1.9 and 10: alpha_max = 2/10 = 0.2, while the per-joint test
# (Mbar_i < 2 M_ii = 2) passes for every alpha < 2.
COUPLED = np.array([[1.0, 0.9], [0.9, 1.0]])


def test_scalar_joint():
    assert S.spectral_radius(np.array([[2.0]]), 1.0) == pytest.approx(0.5)
    assert S.max_alpha(np.array([[0.05]])) == pytest.approx(2.0)
    mbar, alpha, rho = S.recommend_mbar(np.array([[0.05]]))
    assert alpha == pytest.approx(1.0, abs=1e-4)  # dead-beat for an exact scalar model
    assert mbar[0] == pytest.approx(0.05, rel=1e-4) and rho < 1e-3


def test_per_joint_test_passes_where_the_full_check_fails():
    mbar = 0.5 * np.diag(COUPLED)
    assert S.per_joint_admissible(COUPLED, mbar)
    assert S.spectral_radius(COUPLED, mbar) == pytest.approx(abs(1.0 - 0.5 * 10.0))  # 4
    assert S.max_alpha(COUPLED) == pytest.approx(0.2)
    # The recursion qdd_k = (I - M^-1 Mbar) qdd_{k-1} really diverges / converges.
    for alpha, grows in ((0.5, True), (0.19, False)):
        a = np.array([1.0, 0.0])
        step = np.eye(2) - np.linalg.solve(COUPLED, alpha * np.eye(2))
        for _ in range(200):
            a = step @ a
        assert bool(np.linalg.norm(a) > 1e3) == grows


def test_max_alpha_agrees_with_bisection_on_random_spd_batches():
    rng = np.random.default_rng(3)
    n, t = 5, 7
    a = rng.normal(size=(t, n, n))
    mass = a @ np.swapaxes(a, 1, 2) + 0.05 * np.eye(n)
    exact = S.max_alpha(mass)
    d = np.mean(np.diagonal(mass, axis1=1, axis2=2), axis=0)
    lo, hi = 0.0, 10.0
    for _ in range(60):  # bisection on the worst spectral radius (independent method)
        mid = 0.5 * (lo + hi)
        if np.max(S.spectral_radius(mass, mid * d)) < 1.0:
            lo = mid
        else:
            hi = mid
    assert exact == pytest.approx(lo, rel=1e-9)
    rho = S.spectral_radius(mass, 0.999 * exact * d)
    assert rho.shape == (t,) and np.max(rho) < 1.0


def test_response_samples_with_complex_eigenvalues():
    # A_d D = R diag-block with eigenvalues 1 +- 1j: |1 - alpha mu| < 1 iff alpha < 2 Re/|mu|^2 = 1.
    a_d = np.array([[1.0, -1.0], [1.0, 1.0]])
    d = np.ones(2)
    assert S.max_alpha(a_d, d, kind="response") == pytest.approx(1.0)
    assert (
        S.spectral_radius_response(a_d, 0.99 * d) < 1.0 < S.spectral_radius_response(a_d, 1.01 * d)
    )
    _, alpha, rho = S.recommend_mbar(a_d, margin=0.0, diag=d, kind="response")
    assert alpha == pytest.approx(0.5, abs=1e-3)  # minimiser of |1 - alpha (1 + j)|
    assert rho == pytest.approx(np.sqrt(0.5), abs=1e-3)


def test_recommendation_keeps_the_margin():
    _, alpha, rho = S.recommend_mbar(COUPLED, margin=0.25)
    assert alpha <= 0.75 * 0.2 + 1e-12 and rho < 1.0
    _, alpha0, rho0 = S.recommend_mbar(COUPLED, margin=0.0)
    lam = np.array([1 / 1.9, 10.0])
    assert alpha0 == pytest.approx(2.0 / lam.sum(), rel=1e-3)
    assert rho0 == pytest.approx((lam[1] - lam[0]) / lam.sum(), rel=1e-3)


def test_singular_directions_do_not_limit_alpha():
    # A closed-chain-like direction that torque cannot move within a step: mu = 0.
    a_d = np.diag([2.0, 0.0])
    assert S.max_alpha(a_d, np.ones(2), kind="response") == pytest.approx(1.0)
    assert S.spectral_radius_response(a_d, np.ones(2) * 0.5) == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: S.spectral_radius(np.ones((2, 3)), 1.0), "shape"),
        (lambda: S.spectral_radius(COUPLED, [1.0, -1.0]), "mbar"),
        (lambda: S.spectral_radius(COUPLED, [1.0, 1.0, 1.0]), "mbar"),
        (lambda: S.max_alpha(COUPLED, [1.0, 0.0]), "diag"),
        (lambda: S.max_alpha(COUPLED, kind="bogus"), "kind"),
        (lambda: S.max_alpha(np.eye(2), kind="response"), "diag"),
        (lambda: S.recommend_mbar(COUPLED, margin=1.0), "margin"),
        (lambda: S.spectral_radius(np.zeros((2, 2)), 1.0), "singular"),
        (lambda: S.spectral_radius(-np.eye(2), 1.0), "not positive definite"),
        (lambda: S.max_alpha([np.eye(2), [[1.0, 0.5], [0.2, 1.0]]]), r"M_samples\[1\].*symmetric"),
        (lambda: S.spectral_radius(COUPLED, np.full((2, 2), np.nan)), r"mbar .* finite"),
        (lambda: S.max_alpha(COUPLED, "ab"), "diag"),
        (lambda: S.max_alpha(COUPLED, zero_tol=float("nan")), "zero_tol"),
        (lambda: S.recommend_mbar(COUPLED, margin="a"), "margin"),
    ],
)
def test_bad_input_raises(call, match):
    with pytest.raises(ParameterError, match=match):
        call()
