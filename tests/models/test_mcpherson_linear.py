"""The McPherson car's analytic linearisation against finite differences of the nonlinear model."""

import numpy as np
import pytest

from macpherson_gym.models import mcpherson
from macpherson_gym.models.linear import modes_from_state_matrix


def _central_jacobians(fun, n_out, steps):
    """Central differences of ``fun(state, force, z_r, dz_r)`` w.r.t. state and inputs."""
    jac = np.zeros((n_out, 7))
    for j, h in enumerate(steps):
        delta = np.zeros(7)
        delta[j] = h
        up, down = fun(*np.split(delta, [4])), fun(*np.split(-delta, [4]))
        jac[:, j] = (up - down) / (2.0 * h)
    return jac[:, :4], jac[:, 4:]


def _args(x, u):
    return x, u[0], u[1], u[2]


def _assert_rows_close(actual, expected, rel):
    scale = np.maximum(np.abs(expected).max(axis=1, keepdims=True), 1e-300)
    np.testing.assert_allclose(actual / scale, expected / scale, rtol=0, atol=rel)


STEPS = [1e-6, 1e-6, 1e-5, 1e-5, 1e-2, 1e-6, 1e-5]


@pytest.mark.parametrize("name", ["hurel2013", "ride"])
def test_linearize_matches_finite_differences(name):
    p = mcpherson.preset(name)
    a, b, e, c, d = mcpherson.linearize(p)
    assert (a.shape, b.shape, e.shape) == ((4, 4), (4, 1), (4, 2))
    names = mcpherson.OUTPUT_NAMES
    assert c.shape == (len(names), 4) and d.shape == (len(names), 3)

    def deriv(x, u):
        return mcpherson.derivatives(*_args(x, u), p)

    def outs(x, u):
        out = mcpherson.outputs(*_args(x, u), p)
        return np.array([out[k] for k in names])

    a_fd, bu_fd = _central_jacobians(deriv, 4, STEPS)
    _assert_rows_close(a, a_fd, 1e-6)
    _assert_rows_close(np.hstack([b, e]), bu_fd, 1e-6)
    c_fd, d_fd = _central_jacobians(outs, len(names), STEPS)
    _assert_rows_close(c, c_fd, 1e-6)
    _assert_rows_close(d, d_fd, 1e-6)


def test_linear_modes():
    modes = {n: mcpherson.linear_modes(mcpherson.preset(n)) for n in ("hurel2013", "ride")}
    np.testing.assert_allclose(modes["hurel2013"]["frequency_hz"], [1.0825, 8.4053], atol=1e-4)
    np.testing.assert_allclose(modes["hurel2013"]["damping_ratio"], [0.2269, 0.5527], atol=1e-4)
    np.testing.assert_allclose(modes["ride"]["frequency_hz"], [1.0865, 8.3739], atol=1e-4)
    np.testing.assert_allclose(modes["ride"]["damping_ratio"], [0.2235, 0.2688], atol=1e-4)
    default = mcpherson.linear_modes()
    np.testing.assert_array_equal(default["frequency_hz"], modes["ride"]["frequency_hz"])
    assert modes_from_state_matrix(mcpherson.linearize()[0])["frequency_hz"].shape == (2,)
