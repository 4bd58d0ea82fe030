"""Closed-form McPherson kinematics against a numerical loop-closure solve, and its conventions."""

import numpy as np
import pytest
from _mcpherson_reference import Reference

from macpherson_gym.models import mcpherson
from macpherson_gym.models.mcpherson_kinematics import linkage_pose

HUREL = mcpherson.preset("hurel2013")
TRAVELS = np.linspace(-0.1, 0.1, 21)


def _loop_closure_sweep(params, travels):
    """Camber, track, wheel-centre lateral and strut change from the raw joint constraints."""
    ref = Reference(params)
    rows, guess = [], (0.0, 0.0)
    strut0 = np.linalg.norm(ref.n0 - ref.m)
    for travel in travels:
        x = ref.loop_closure(travel, guess)
        guess = (x[1] - ref.c0[0], x[3])  # continuation along the sweep
        pts = ref.points(x)
        rows.append(
            [
                -np.degrees(x[3]),
                pts["T"][0] - ref.t0[0],
                x[1] - ref.c0[0],
                np.linalg.norm(pts["N"] - pts["M"]) - strut0,
            ]
        )
        assert np.max(np.abs(ref.constraints(x))) < 1e-14
    return np.array(rows).T


@pytest.mark.parametrize("travels", [TRAVELS, np.linspace(-0.2, 0.2, 9)])
def test_closed_form_matches_loop_closure(travels):
    kin = mcpherson.kinematics(travels, HUREL)
    expected = _loop_closure_sweep(HUREL, travels)
    keys = ("camber_deg", "track_change_m", "wheel_center_lateral_m", "strut_length_change_m")
    for key, want in zip(keys, expected, strict=True):
        np.testing.assert_allclose(kin[key], want, rtol=0, atol=1e-9, err_msg=key)


def test_camber_curve_is_asymmetric_and_sae_signed():
    kin = mcpherson.kinematics(np.array([-0.1, -0.05, 0.0, 0.05, 0.1]), HUREL)
    camber = kin["camber_deg"]
    # this geometry gains negative camber in jounce (top of the wheel leans inboard) and
    # positive camber in rebound, and much more in rebound than in jounce
    assert camber[2] == 0.0
    assert camber[3] < 0.0 and camber[4] < camber[3]
    assert camber[1] > 0.0 and camber[0] > camber[1]
    assert abs(camber[4] + camber[0]) > 1.0  # [deg] far from an odd (symmetric) curve
    np.testing.assert_allclose(camber, [4.6422, 2.0615, 0.0, -1.5654, -2.5526], atol=1e-4)
    # the contact point moves outboard in jounce and inboard in rebound; the strut shortens in
    # jounce (positive in extension)
    assert kin["track_change_m"][4] > 0.0 > kin["track_change_m"][0]
    assert kin["strut_length_change_m"][4] < 0.0 < kin["strut_length_change_m"][0]


def test_sae_sign_from_the_wheel_top():
    """Independent of phi: camber > 0 iff the top of the wheel leans outboard of its bottom."""
    ref = Reference(HUREL)
    travels = [-0.08, -0.01, 0.01, 0.08]
    cambers = mcpherson.kinematics(travels, HUREL)["camber_deg"]
    for travel, camber in zip(travels, cambers, strict=True):
        x = ref.loop_closure(travel)
        wheel_up = np.array([x[1], x[2]]) - ref.points(x)["T"]  # from contact point to centre
        assert np.sign(wheel_up[0]) == np.sign(camber) != 0.0


def test_outputs_agree_with_kinematics_on_the_state():
    kin = mcpherson.kinematics(TRAVELS, HUREL)
    state = np.zeros((TRAVELS.size, 4))
    state[:, 1] = kin["arm_angle_rad"]
    out = mcpherson.outputs(state, 0.0, 0.0, 0.0, HUREL)
    np.testing.assert_allclose(out["suspension_travel_m"], TRAVELS, atol=1e-14)
    for key in ("camber_deg", "track_change_m", "strut_length_change_m"):
        np.testing.assert_allclose(out[key], kin[key], atol=1e-14, err_msg=key)


def test_pose_derivatives_match_finite_differences():
    theta, h = np.array([-0.3, 0.0, 0.25]), 1e-5
    lk = HUREL.linkage
    pose, up, down = (linkage_pose(theta + dt, lk) for dt in (0.0, h, -h))

    def flat(ps):
        return np.array([ps.phi, ps.strut, *points(ps, ("y", "z"))])

    def points(ps, names):
        return [getattr(pt, a) for pt in (ps.centre, ps.contact) for a in names]

    first = np.array([pose.dphi, pose.dstrut, *points(pose, ("dy", "dz"))])
    second = np.array([pose.ddphi, pose.ddstrut, *points(pose, ("ddy", "ddz"))])
    np.testing.assert_allclose((flat(up) - flat(down)) / (2 * h), first, atol=1e-9)
    np.testing.assert_allclose((flat(up) - 2 * flat(pose) + flat(down)) / h**2, second, atol=1e-5)


def test_valid_range_and_travel_outside_it():
    low, high = HUREL.travel_range_m
    assert low < -1.5 * HUREL.travel_limit_m and high > 1.5 * HUREL.travel_limit_m
    # at the range edges the linkage folds: travel stops increasing with the arm angle
    for edge in HUREL.arm_angle_range_rad:
        assert abs(linkage_pose(edge, HUREL.linkage).centre.dz) < 1e-9
    for bad in (high + 1e-3, low - 1e-3, np.nan, [0.0, 1.0]):
        with pytest.raises(ValueError, match="travel_m"):
            mcpherson.kinematics(bad, HUREL)


def test_kinematics_shapes_and_default_preset():
    assert mcpherson.kinematics(0.02)["camber_deg"].shape == ()
    grid = np.linspace(-0.1, 0.1, 6).reshape(2, 3)
    kin = mcpherson.kinematics(grid)
    assert all(v.shape == (2, 3) for v in kin.values())
    # the ride preset differs from hurel2013 only in tyre damping: same kinematics
    hurel = mcpherson.kinematics(grid, HUREL)
    np.testing.assert_array_equal(kin["camber_deg"], hurel["camber_deg"])
