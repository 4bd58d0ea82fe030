"""McPherson dynamics: equilibrium, a second formulation, energy, actuator, batching."""

import numpy as np
import pytest
from _mcpherson_reference import G, Reference
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from macpherson_gym.models import mcpherson, quarter_car
from macpherson_gym.models.mcpherson_kinematics import linkage_pose
from macpherson_gym.models.mcpherson_linear import second_order_matrices

HUREL = mcpherson.preset("hurel2013")
# Bounded steps: a solve that starts at rest sees zero derivatives and would pick a first step
# spanning the whole bump (0.8 s); the DOP853 stages of such a trial step grow like (h lambda)^8
# and overflow on some float paths. 10 ms keeps h |lambda| <= ~1.1 for the fastest mode (the
# wheel on a bump stop, sqrt(5e5 / 40) rad/s) and is a tenth of the bump's 0.1 s duration.
TIGHT = {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12, "max_step": 0.01}


def bump_road(height=0.05, length=1.0, speed=10.0, start_s=0.05):
    """1 - cos bump: ``t -> (z_r, dz_r/dt)``."""

    def road(t):
        x = (t - start_s) * speed
        if not 0.0 <= x <= length:
            return 0.0, 0.0
        k = 2.0 * np.pi / length
        return 0.5 * height * (1.0 - np.cos(k * x)), 0.5 * height * k * speed * np.sin(k * x)

    return road


@pytest.mark.parametrize("name", ["hurel2013", "ride"])
def test_design_pose_is_the_static_equilibrium(name):
    p = mcpherson.preset(name)
    state = mcpherson.equilibrium(p)
    np.testing.assert_array_equal(state, np.zeros(4))
    residual = mcpherson.derivatives(state, 0.0, 0.0, 0.0, p)
    assert np.max(np.abs(residual)) < 1e-12 * G
    out = mcpherson.outputs(state, 0.0, 0.0, 0.0, p)
    assert out["tyre_force_n"] == pytest.approx(p.static_tyre_load_n, rel=1e-12)
    for key in quarter_car.OUTPUT_NAMES:
        assert abs(out[key]) < 1e-12, key


def test_preload_and_tyre_load_from_the_constrained_statics():
    """Solve the absolute-coordinate statics f_grav + F0 g_strut + W g_tyre + G^T lam = 0."""
    ref = Reference(HUREL)
    x0, rest = np.array([0.0, HUREL.c_y, HUREL.c_z, 0.0]), np.zeros(4)
    base = ref.element_forces(x0, rest, 0.0, 0.0, 0.0)
    strut_dir = ref.element_forces(x0, rest, 1.0, 0.0, 0.0) - base  # unit force along the strut
    tyre_dir = ref.element_forces(x0, rest, 0.0, 1.0 / HUREL.kt, 0.0) - base  # +1 N tyre load
    gravity = np.array([-HUREL.ms * G, 0.0, -HUREL.mu * G, 0.0])
    lhs = np.column_stack([strut_dir, tyre_dir, ref.constraint_jacobian(x0).T])
    preload, tyre_load, *_ = np.linalg.solve(lhs, -gravity)
    assert preload == pytest.approx(HUREL.strut_preload_n, rel=1e-10)
    assert tyre_load == pytest.approx(HUREL.static_tyre_load_n, rel=1e-10)
    assert HUREL.strut_free_length_m == pytest.approx(
        HUREL.design_strut_length_m + preload / HUREL.ks, rel=1e-12
    )


@pytest.mark.parametrize("nudge_m", [0.0, 1e-15])
def test_bump_response_matches_the_constrained_absolute_formulation(nudge_m):
    """``nudge_m`` shifts the start by round-off, as another CPU's float path would."""
    road, t_end = bump_road(), 0.8
    times = np.linspace(0.0, t_end, 161)
    main = solve_ivp(
        lambda t, y: mcpherson.derivatives(y, 0.0, *road(t), HUREL),
        (0.0, t_end),
        np.zeros(4),
        t_eval=times,
        **TIGHT,
    )
    ref = Reference(HUREL)
    x0 = np.array([0.0, HUREL.c_y, HUREL.c_z, 0.0])
    dae = solve_ivp(
        lambda t, y: ref.rhs(t, y, road),
        (0.0, t_end),
        np.concatenate([x0 + nudge_m, np.zeros(4)]),
        t_eval=times,
        **TIGHT,
    )
    assert main.success and dae.success
    out = mcpherson.outputs(main.y.T, 0.0, 0.0, 0.0, HUREL)
    assert np.max(np.abs(out["body_disp_m"])) > 0.01  # a real response
    np.testing.assert_allclose(out["body_disp_m"], dae.y[0], atol=1e-7)
    np.testing.assert_allclose(out["wheel_disp_m"], dae.y[2] - HUREL.c_z, atol=1e-7)
    np.testing.assert_allclose(out["camber_deg"], -np.degrees(dae.y[3]), atol=1e-4)
    np.testing.assert_allclose(out["wheel_vel_mps"], dae.y[6], atol=1e-5)


def test_energy_is_conserved_without_damping():
    p = HUREL.replace(cs=0.0, ct=0.0, cl=0.0)
    theta0 = float(mcpherson.kinematics(-0.02, p)["arm_angle_rad"])
    state0 = np.array([0.02, theta0, 0.1, 0.5])
    times = np.linspace(0.0, 1.0, 41)
    sol = solve_ivp(
        lambda t, y: mcpherson.derivatives(y, 0.0, 0.0, 0.0, p),
        (0.0, 1.0),
        state0,
        t_eval=times,
        method="DOP853",
        rtol=1e-12,
        atol=1e-13,
    )
    out = mcpherson.outputs(sol.y.T, 0.0, 0.0, 0.0, p)
    assert np.all(out["tyre_force_n"] > 0.0) and np.all(out["bump_stop_force_n"] == 0.0)
    ref = Reference(p)
    energy = np.array([ref.energy(*ref.absolute_state(s)) for s in sol.y.T])
    rest = ref.energy(*ref.absolute_state(np.zeros(4)))
    assert energy[0] - rest > 1.0  # [J] a real oscillation
    assert np.max(np.abs(energy - energy[0])) < 1e-8 * (energy[0] - rest)


def test_mass_matrix_matches_the_absolute_kinetic_energy():
    ref = Reference(HUREL)
    jac = np.column_stack([ref.absolute_state(v)[1] for v in ([0, 0, 1, 0], [0, 0, 0, 1.0])])
    mass = jac.T @ np.diag([HUREL.ms, HUREL.mu, HUREL.mu, HUREL.Iu]) @ jac
    np.testing.assert_allclose(second_order_matrices(HUREL)["mass"], mass, rtol=1e-10)


def test_positive_force_lifts_the_body_with_the_wheel_held():
    p = HUREL.replace(kt=1e8, ct=0.0)  # a nearly rigid tyre holds the wheel centre
    force = 1000.0
    acc = mcpherson.derivatives(np.zeros(4), force, 0.0, 0.0, p)
    assert acc[2] > 0.0 and acc[3] < 0.0  # body up, arm towards rebound, at once

    def static(q):
        return mcpherson.derivatives(np.array([*q, 0.0, 0.0]), force, 0.0, 0.0, p)[2:]

    q, info, status, message = fsolve(static, [0.0, 0.0], xtol=1e-12, full_output=True)
    assert status == 1, message
    out = mcpherson.outputs(np.array([*q, 0.0, 0.0]), force, 0.0, 0.0, p)
    assert out["body_disp_m"] > 0.03  # roughly force / wheel rate
    assert abs(out["tyre_deflection_m"]) < 1e-6  # contact point held
    # the wheel centre moves only by the camber change, R (1 - cos phi)
    assert abs(out["wheel_disp_m"]) < 0.01 * out["body_disp_m"]
    assert out["strut_length_change_m"] > 0.0 and out["suspension_travel_m"] < 0.0


def test_actuator_power_is_force_times_strut_rate():
    """Generalised actuator force (from the response, with an independent mass matrix)."""
    ref = Reference(HUREL)
    state, force = np.array([0.01, 0.12, 0.3, -0.7]), 800.0
    d_acc = (
        mcpherson.derivatives(state, force, 0.0, 0.0, HUREL)
        - mcpherson.derivatives(state, 0.0, 0.0, 0.0, HUREL)
    )[2:]
    base = [state[0], state[1]]
    jac = np.column_stack([ref.absolute_state([*base, *v])[1] for v in ([1.0, 0], [0, 1.0])])
    mass = jac.T @ np.diag([HUREL.ms, HUREL.mu, HUREL.mu, HUREL.Iu]) @ jac
    generalised = mass @ d_acc
    assert abs(generalised[0]) < 1e-9 * force  # no direct actuator force on z_s
    x, xd = ref.absolute_state(state)
    pts = ref.points(x)
    axis = (pts["N"] - pts["M"]) / np.linalg.norm(pts["N"] - pts["M"])
    n_vel = xd[1:3] + xd[3] * np.array([-(pts["N"] - x[1:3])[1], (pts["N"] - x[1:3])[0]])
    ref_strut_rate = axis @ (n_vel - np.array([0.0, xd[0]]))
    assert mcpherson.strut_rate(state, HUREL) == pytest.approx(ref_strut_rate, rel=1e-10)
    assert generalised @ state[2:] == pytest.approx(force * ref_strut_rate, rel=1e-9)


def test_vertical_momentum_balance():
    """Strut, bump stops and joints are internal: only the tyre and gravity move the centre of
    mass, ``ms a_s + mu a_C = F_tyre - (ms + mu) g``, lifted (F_tyre = 0) or not."""
    state, force, road, road_rate = _random_inputs(6, seed=3)
    road[:2] = -0.2  # two wheels in the air
    acc = mcpherson.derivatives(state, force, road, road_rate, HUREL)
    out = mcpherson.outputs(state, force, road, road_rate, HUREL)
    centre = linkage_pose(state[:, 1], HUREL.linkage).centre
    wheel_acc = acc[:, 2] + centre.dz * acc[:, 3] + centre.ddz * state[:, 3] ** 2
    weight = (HUREL.ms + HUREL.mu) * G
    np.testing.assert_allclose(
        HUREL.ms * acc[:, 2] + HUREL.mu * wheel_acc, out["tyre_force_n"] - weight, atol=1e-9
    )
    assert np.all(out["tyre_force_n"][:2] == 0.0) and np.all(out["lateral_tyre_force_n"][:2] == 0.0)
    assert np.count_nonzero(out["tyre_force_n"]) >= 2  # and some in contact


def test_bump_stop_is_a_spring_on_travel():
    ref = Reference(HUREL)
    theta = float(mcpherson.kinematics(0.12, HUREL)["arm_angle_rad"])
    state = np.array([0.0, theta, 0.0, 0.0])
    soft = HUREL.replace(bump_stop_stiffness=1e-9)
    d_acc = (mcpherson.derivatives(state, 0.0, 0.0, 0.0, HUREL)
             - mcpherson.derivatives(state, 0.0, 0.0, 0.0, soft))[2:]  # fmt: skip
    jac = np.column_stack([ref.absolute_state([0.0, theta, *v])[1] for v in ([1.0, 0], [0, 1.0])])
    generalised = jac.T @ np.diag([HUREL.ms, HUREL.mu, HUREL.mu, HUREL.Iu]) @ jac @ d_acc
    out = mcpherson.outputs(state, 0.0, 0.0, 0.0, HUREL)
    assert out["bump_stop_penetration_m"] == pytest.approx(0.02, abs=1e-12)
    assert out["bump_stop_force_n"] == pytest.approx(0.02 * 500_000.0, rel=1e-9)
    # virtual work -F_b d(travel): travel rate per unit (v_s, omega) from the absolute velocities
    travel_rate = jac[2] - jac[0]
    np.testing.assert_allclose(
        generalised, -out["bump_stop_force_n"] * travel_rate, rtol=1e-9, atol=1e-9
    )


def _random_inputs(n, seed=0):
    rng = np.random.default_rng(seed)
    state = rng.normal(scale=[0.02, 0.1, 0.3, 2.0], size=(n, 4))
    state[0, 1] = 0.5  # one state deep in a bump stop
    force, road = rng.normal(scale=500.0, size=n), rng.normal(scale=0.02, size=n)
    return state, force, road, rng.normal(size=n)


def test_batch_equals_single_calls():
    state, force, road, road_rate = _random_inputs(5)
    batch = mcpherson.derivatives(state, force, road, road_rate, HUREL)
    out = mcpherson.outputs(state, force, road, road_rate, HUREL)
    assert batch.shape == (5, 4)
    for i in range(5):
        single = mcpherson.derivatives(state[i], force[i], road[i], road_rate[i], HUREL)
        np.testing.assert_allclose(batch[i], single, rtol=1e-14, atol=1e-14)
        single_out = mcpherson.outputs(state[i], force[i], road[i], road_rate[i], HUREL)
        for key, value in single_out.items():
            assert out[key].shape == (5,)
            np.testing.assert_allclose(out[key][i], value, rtol=1e-14, atol=1e-14, err_msg=key)
    np.testing.assert_allclose(
        mcpherson.strut_rate(state, HUREL), [mcpherson.strut_rate(s, HUREL) for s in state]
    )


def test_parameter_arrays_equal_scalar_parameters():
    state, force, road, road_rate = _random_inputs(3, seed=1)
    ms, p_y = np.array([400.0, 453.0, 520.0]), np.array([0.245, 0.249, 0.255])
    batch = mcpherson.derivatives(state, force, road, road_rate, HUREL.replace(ms=ms, p_y=p_y))
    for i in range(3):
        single_p = HUREL.replace(ms=float(ms[i]), p_y=float(p_y[i]))
        single = mcpherson.derivatives(state[i], force[i], road[i], road_rate[i], single_p)
        np.testing.assert_allclose(batch[i], single, rtol=1e-12, atol=1e-12)


def test_interface_mirrors_the_quarter_car():
    assert mcpherson.OUTPUT_NAMES == quarter_car.OUTPUT_NAMES
    assert len(mcpherson.STATE_NAMES) == 4
    # a rigid vertical shift of car and road changes nothing but the gravity-free displacements
    shift = np.concatenate([mcpherson.VERTICAL_SHIFT, [0.0, 0.0]]) * 0.03
    np.testing.assert_allclose(
        mcpherson.derivatives(shift, 0.0, 0.03, 0.0, HUREL), np.zeros(4), atol=1e-12
    )
