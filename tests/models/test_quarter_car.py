"""The quarter-car model against closed forms, finite differences and a linear solver."""

import control
import numpy as np
import pytest

from macpherson_gym.models import quarter_car as qc


def test_presets_and_bad_params():
    assert qc.preset("swift").ms == 422.0 and qc.preset("benchmark").ms == 300.0
    with pytest.raises(ValueError, match="preset"):
        qc.preset("sedan")
    for field, value in [("ms", -1.0), ("kt", 0.0), ("cs", -5.0), ("travel_limit_m", 2.0)]:
        with pytest.raises(ValueError, match=field):
            qc.QuarterCarParams(**{field: value})
    with pytest.raises(ValueError, match="QuarterCarParams field.*msass"):
        qc.preset("swift").replace(msass=400.0)


def test_static_load_follows_the_masses_and_tyre():
    p = qc.preset("benchmark").replace(ms=np.array([300.0, 400.0]))
    np.testing.assert_array_equal(p.static_tyre_load_n, (p.ms + 60.0) * 9.81)
    np.testing.assert_array_equal(p.static_tyre_deflection_m, p.static_tyre_load_n / 190_000.0)


@pytest.mark.parametrize("name", ["swift", "benchmark"])
def test_undamped_natural_frequencies_equal_closed_form(name):
    p = qc.preset(name).replace(cs=0.0, ct=0.0)
    ms, mu, ks, kt = p.ms, p.mu, p.ks, p.kt
    # ms mu w^4 - (ks mu + (ks + kt) ms) w^2 + ks kt = 0
    b = ks * mu + (ks + kt) * ms
    disc = np.sqrt(b**2 - 4 * ms * mu * ks * kt)
    w2 = np.array([(b - disc), (b + disc)]) / (2 * ms * mu)
    modes = qc.linear_modes(p)
    np.testing.assert_allclose(modes["frequency_hz"], np.sqrt(w2) / (2 * np.pi), rtol=1e-10)
    np.testing.assert_allclose(modes["damping_ratio"], 0.0, atol=1e-10)


def test_damped_modes_match_eigenvalues():
    a = qc.linearize()[0]
    lam = np.linalg.eigvals(a)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))]
    modes = qc.linear_modes()
    np.testing.assert_allclose(modes["frequency_hz"], np.abs(lam) / (2 * np.pi), rtol=1e-10)
    np.testing.assert_allclose(modes["damping_ratio"], -lam.real / np.abs(lam), rtol=1e-10)


@pytest.mark.parametrize("ct", [0.0, 500.0])
@pytest.mark.parametrize("name", ["swift", "benchmark"])
def test_damped_modes_are_the_roots_of_the_characteristic_polynomial(name, ct):
    """The roots of ``det(M s^2 + C s + K)``, expanded by hand, against ``linear_modes``::

    (ms s^2 + cs s + ks)(mu s^2 + (cs + ct) s + ks + kt) - (cs s + ks)^2 = ms mu s^4
    + (ms (cs + ct) + mu cs) s^3 + (ms (ks + kt) + mu ks + cs ct) s^2 + (cs kt + ks ct) s + ks kt
    """
    p = qc.preset(name).replace(ct=ct)
    ms, mu, ks, cs, kt = p.ms, p.mu, p.ks, p.cs, p.kt
    coef = np.array([ks * kt, cs * kt + ks * ct, ms * (ks + kt) + mu * ks + cs * ct,
                     ms * (cs + ct) + mu * cs, ms * mu])  # fmt: skip
    lam = np.polynomial.polynomial.polyroots(coef)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))]
    assert lam.size == 2  # two underdamped modes
    # a root's relative condition number to relative coefficient errors, sum_j |a_j| |l|^j /
    # (|l|^2 |p'(l)|), times a backward error of 1e3 eps (coefficients, companion eigenvalues)
    dp = np.polynomial.polynomial.polyval(lam, np.polynomial.polynomial.polyder(coef))
    absum = np.polynomial.polynomial.polyval(np.abs(lam), np.abs(coef))
    rtol = np.max(absum / (np.abs(lam) ** 2 * np.abs(dp))) * 1e3 * np.finfo(float).eps
    assert rtol < 1e-9  # well-separated simple roots
    modes = qc.linear_modes(p)
    np.testing.assert_allclose(modes["frequency_hz"], np.abs(lam) / (2 * np.pi), rtol=rtol)
    # the damping ratio -Re/|l|: its absolute error is at most the root's relative error
    np.testing.assert_allclose(modes["damping_ratio"], -lam.real / np.abs(lam), rtol=0, atol=rtol)


def _fd_jacobians(model, params, eps=1e-6):
    """Central differences of derivatives and outputs at equilibrium w.r.t. (x, F, z_r, zd_r)."""
    x0 = model.equilibrium(params)
    n = x0.size

    def f(v):
        x, force, z, zd = v[:n], v[n], v[n + 1], v[n + 2]
        out = model.outputs(x, force, z, zd, params)
        y = np.array([out[k] for k in model.OUTPUT_NAMES])
        return np.concatenate([model.derivatives(x, force, z, zd, params), y])

    v0 = np.concatenate([x0, [0.0, 0.0, 0.0]])
    scale = np.concatenate([np.full(n, 1e-3), [10.0, 1e-3, 1e-3]])
    jac = np.empty((n + len(model.OUTPUT_NAMES), v0.size))
    for j in range(v0.size):
        dv = np.zeros_like(v0)
        dv[j] = eps * scale[j] / 1e-3
        jac[:, j] = (f(v0 + dv) - f(v0 - dv)) / (2 * dv[j])
    return jac[:n, :n], jac[:n, n : n + 1], jac[:n, n + 1 :], jac[n:, :n], jac[n:, n:]


def test_linearize_matches_finite_differences():
    p = qc.preset("swift").replace(ct=500.0)
    fd = _fd_jacobians(qc, p)
    for analytic, numeric in zip(qc.linearize(p), fd, strict=False):
        np.testing.assert_allclose(analytic, numeric, rtol=1e-6, atol=1e-6)


def test_static_equilibrium_residual_is_zero():
    for name in qc.PRESETS:
        p = qc.preset(name)
        np.testing.assert_allclose(
            qc.derivatives(qc.equilibrium(p), 0.0, 0.0, 0.0, p), 0.0, atol=1e-12
        )
        out = qc.outputs(qc.equilibrium(p), 0.0, 0.0, 0.0, p)
        assert out["tyre_force_n"] == pytest.approx(p.static_tyre_load_n)


def test_batch_equals_single_calls():
    rng = np.random.default_rng(0)
    x = rng.normal(scale=0.02, size=(6, 4))
    force, z, zd = rng.normal(scale=500, size=6), rng.normal(scale=0.01, size=6), rng.normal(size=6)
    p = qc.preset("swift").replace(ct=300.0)
    batch = qc.derivatives(x, force, z, zd, p)
    for i in range(6):
        np.testing.assert_array_equal(batch[i], qc.derivatives(x[i], force[i], z[i], zd[i], p))


def test_per_env_parameter_arrays_broadcast():
    ms = np.array([300.0, 400.0, 500.0])
    p = qc.preset("swift").replace(ms=ms)
    x = np.tile([0.01, 0.0, 0.0, 0.0], (3, 1))
    d = qc.derivatives(x, np.zeros(3), np.zeros(3), np.zeros(3), p)
    for i in range(3):
        single = qc.derivatives(x[i], 0.0, 0.0, 0.0, qc.preset("swift").replace(ms=ms[i]))
        np.testing.assert_allclose(d[i], single, rtol=1e-14)


def test_tyre_lifts_off_and_bump_stop_engages():
    p = qc.preset("swift")
    lifted = np.array([0.0, p.static_tyre_deflection_m + 0.01, 0.0, 0.0])
    out = qc.outputs(lifted, 0.0, 0.0, 0.0, p)
    assert out["tyre_force_n"] == 0.0
    jounce = np.array([0.0, p.travel_limit_m + 0.002, 0.0, 0.0])
    out = qc.outputs(jounce, 0.0, 0.0, 0.0, p)
    assert out["bump_stop_force_n"] == pytest.approx(p.bump_stop_stiffness * 0.002)


def test_invariant_points_hold_for_any_feedback():
    """Hedrick & Butsuen: with ct = 0, body acceleration / road at sqrt(kt/mu) is kt/ms."""
    p = qc.preset("swift")
    a, b, e, c, d = qc.linearize(p)
    i_acc = qc.OUTPUT_NAMES.index("body_acc_mps2")
    i_trav = qc.OUTPUT_NAMES.index("suspension_travel_m")
    w_hop, w_rattle = np.sqrt(p.kt / p.mu), np.sqrt(p.kt / (p.ms + p.mu))
    rng = np.random.default_rng(1)
    checked = 0
    for _ in range(20):
        k = rng.normal(scale=[2e4, 2e4, 2e3, 2e3])  # arbitrary full-state feedback F = -k x
        a_cl = a - b @ k[None, :]
        c_cl = c - d[:, :1] @ k[None, :]
        sys = control.ss(a_cl, e[:, :1], c_cl, d[:, 1:2])  # road height input
        if np.any(np.linalg.eigvals(a_cl).real >= 0):
            continue
        acc = abs(control.evalfr(sys[i_acc, 0], 1j * w_hop))
        trav = abs(control.evalfr(sys[i_trav, 0], 1j * w_rattle))
        assert acc == pytest.approx(p.kt / p.ms, rel=1e-9)
        assert trav == pytest.approx((p.ms + p.mu) / p.ms, rel=1e-9)
        checked += 1
    assert checked >= 3
