"""Component loads of the wheel assembly: statics, an independent formulation, consistency."""

import numpy as np
import pytest
from _mcpherson_reference import G, Reference

from macpherson_gym.models import mcpherson
from macpherson_gym.models.mcpherson_loads import (
    LOAD_NAMES,
    component_loads,
    free_body_residual_n,
)

HUREL = mcpherson.preset("hurel2013")
RNG = np.random.default_rng(7)
STATES = RNG.normal(size=(6, 4)) * [0.02, 0.12, 0.3, 1.5]
FORCES = RNG.normal(size=6) * 800.0
ROAD_Z = RNG.normal(size=6) * 0.01
ROAD_ZD = RNG.normal(size=6) * 0.2


def test_design_pose_statics_by_a_direct_three_by_three_solve():
    """At rest: tyre load W at T, weight at C, arm along P-Q, strut force through M."""
    p = HUREL
    q, m = np.array([p.q_y, p.q_z]), np.array([p.m_y, p.m_z])
    pt, c = np.array([p.p_y, p.p_z]), np.array([p.c_y, p.c_z])
    t = c - np.array([0.0, p.wheel_radius])
    e = (pt - m) / np.linalg.norm(pt - m)
    n, u = np.array([-e[1], e[0]]), (q - pt) / np.linalg.norm(q - pt)

    def moment(r, f):  # about M
        return (r - m)[0] * f[1] - (r - m)[1] * f[0]

    # unknowns: arm tension, strut axial (compression), strut side force
    lhs = np.array([[u[0], e[0], n[0]], [u[1], e[1], n[1]], [moment(pt, u), 0.0, 0.0]])
    external = np.array([0.0, p.static_tyre_load_n - p.mu * G])
    ext_moment = moment(t, (0.0, p.static_tyre_load_n)) + moment(c, (0.0, -p.mu * G))
    arm, axial, side = np.linalg.solve(lhs, -np.append(external, ext_moment))
    loads = component_loads(np.zeros(4), 0.0, 0.0, 0.0, p)
    assert loads["arm_force_n"] == pytest.approx(arm, rel=1e-10)
    assert loads["strut_force_n"] == pytest.approx(axial, rel=1e-10)
    assert axial == pytest.approx(p.strut_preload_n, rel=1e-10)
    assert loads["strut_side_force_n"] == pytest.approx(side, rel=1e-10)
    assert loads["strut_moment_nm"] == pytest.approx(-side * p.design_strut_length_m, rel=1e-10)


@pytest.mark.parametrize("name", ["hurel2013", "ride"])
def test_third_newton_euler_equation_holds(name):
    """The unused balance along the strut axis reproduces the constitutive strut force."""
    p = mcpherson.preset(name)
    residual = free_body_residual_n(STATES, FORCES, ROAD_Z, ROAD_ZD, p)
    assert residual.shape == (6,)
    assert np.max(np.abs(residual)) < 1e-8 * p.static_tyre_load_n


def test_loads_match_the_multipliers_of_the_absolute_coordinate_formulation():
    """Lagrange multipliers of |P - Q|^2 = L^2 and (M - P).n = 0 give the arm and side forces."""
    ref = Reference(HUREL)
    for state, force, z, zd in zip(STATES[:3], FORCES[:3], ROAD_Z[:3], ROAD_ZD[:3], strict=True):
        x, xd = ref.absolute_state(state)
        acc = ref.rhs(0.0, np.concatenate([x, xd]), lambda t, z=z, zd=zd: (z, zd), force)[4:]
        mass = np.diag([HUREL.ms, HUREL.mu, HUREL.mu, HUREL.Iu])
        generalised = mass @ acc - ref.element_forces(x, xd, force, z, zd)
        lam, *_ = np.linalg.lstsq(ref.constraint_jacobian(x).T, generalised, rcond=None)
        loads = component_loads(state, force, z, zd, HUREL)
        assert loads["arm_force_n"] == pytest.approx(-2.0 * lam[0] * ref.arm, rel=1e-6)
        assert loads["strut_side_force_n"] == pytest.approx(-lam[1], rel=1e-6)


def test_batch_equals_single_evaluations_and_keys():
    batch = component_loads(STATES, FORCES, ROAD_Z, ROAD_ZD, HUREL)
    assert tuple(batch) == LOAD_NAMES
    for i in range(len(STATES)):
        single = component_loads(STATES[i], FORCES[i], ROAD_Z[i], ROAD_ZD[i], HUREL)
        for key in LOAD_NAMES:
            assert batch[key].shape == (len(STATES),)
            assert float(single[key]) == pytest.approx(float(batch[key][i]), rel=1e-12)


def test_actuator_force_adds_to_the_strut_axial_force():
    base = component_loads(STATES, 0.0, ROAD_Z, ROAD_ZD, HUREL)["strut_force_n"]
    pushed = component_loads(STATES, 500.0, ROAD_Z, ROAD_ZD, HUREL)["strut_force_n"]
    np.testing.assert_allclose(pushed - base, 500.0, rtol=1e-12)


def test_lifted_tyre_leaves_only_inertia_and_weight():
    """Wheel in the air, at rest: the assembly's weight alone loads arm and strut."""
    state = np.array([0.3, 0.0, 0.0, 0.0])  # chassis 0.3 m up: tyre off the road
    out = mcpherson.outputs(state, 0.0, 0.0, 0.0, HUREL)
    assert out["tyre_force_n"] == 0.0
    loads = component_loads(state, 0.0, 0.0, 0.0, HUREL)
    assert np.isfinite(list(loads.values())).all()
    assert abs(free_body_residual_n(state, 0.0, 0.0, 0.0, HUREL)) < 1e-8
