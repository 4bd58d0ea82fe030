"""Discrete events drawn per episode (road_events): the hump's geometry and the draws."""

import numpy as np
import pytest

from macpherson_gym.road_events import EVENT_KINDS, EVENT_RANGES, Hump
from macpherson_gym.road_spec import road_from_spec, road_to_spec
from macpherson_gym.roads import Bump, Mix, Pothole, Step, Sum


def test_hump_is_a_circular_arc_of_its_height_and_length():
    hump = Hump(height=0.1, length=3.7, start_m=2.0)
    x = np.linspace(0.0, 8.0, 8001)
    z, slope = hump.realize(x, 10.0, np.random.default_rng(0), 0.005)
    assert z.max() == pytest.approx(0.1, abs=1e-9) and x[np.argmax(z)] == pytest.approx(3.85)
    assert np.all(z[(x <= 2.0) | (x >= 5.7)] == 0.0) and np.all(z >= -1e-15)
    # every point of the arc lies on one circle: centre (3.85, 0.1 - R), R from the chord
    radius = (1.85**2 + 0.1**2) / 0.2
    inside = (x > 2.0) & (x < 5.7)
    np.testing.assert_allclose(np.hypot(x[inside] - 3.85, z[inside] - 0.1 + radius), radius,
                               rtol=1e-12)  # fmt: skip
    # the slope is the derivative of the height (central differences, O(dx^2 z''') error)
    dz = np.gradient(z, x)
    far = inside & (np.abs(x - 2.0) > 0.01) & (np.abs(x - 5.7) > 0.01)
    np.testing.assert_allclose(slope[far], dz[far], atol=1e-6)
    with pytest.raises(ValueError, match="length"):
        Hump(height=0.1, length=0.3)


def test_mix_draws_each_kind_from_its_stated_ranges():
    mix = Mix(classes=("B",), event_probability=1.0, event_kinds=EVENT_KINDS)
    rng = np.random.default_rng(4)
    seen = {}
    for _ in range(400):
        event = mix.sample(rng, 200.0).parts[1]
        seen.setdefault(type(event).__name__ + ("" if not isinstance(event, Step) else
                                                ("_up" if event.height > 0 else "_down")),
                        []).append(event)  # fmt: skip
    assert sorted(seen) == ["Bump", "Hump", "Pothole", "Step_down", "Step_up"]
    for kind, name in (("hump", "Hump"), ("step_up", "Step_up"), ("step_down", "Step_down")):
        (lo, hi), (llo, lhi) = EVENT_RANGES[kind]
        for e in seen[name]:
            size = abs(e.height)
            length = e.length if kind == "hump" else e.rise_m
            assert lo <= size <= hi and llo <= length <= lhi and 1.0 <= e.start_m <= 200.0
    for e in seen["Bump"] + seen["Pothole"]:
        assert 0.02 <= getattr(e, "height", getattr(e, "depth", 0)) <= 0.08


def test_the_v0_kinds_draw_what_v0_drew():
    """With the default kinds the draws are the v0 envs' (a bump when uniform() < 0.5)."""
    mix, rng, twin = Mix(event_probability=1.0), np.random.default_rng(9), np.random.default_rng(9)
    for _ in range(50):
        road = mix.sample(rng, 100.0)
        twin.integers(3)
        twin.uniform()
        is_bump = twin.uniform() < 0.5
        h, length = twin.uniform(0.02, 0.08), twin.uniform(0.5, 2.0)
        start = twin.uniform(1.0, max(1.0, 100.0 - length))
        expected = Bump(h, length, start) if is_bump else Pothole(h, length, start)
        assert road.parts[1] == expected


def test_events_and_kinds_are_plain_config():
    mix = Mix(event_kinds=["hump", "step_down"], fft_size="fast")
    assert road_from_spec(road_to_spec(mix)) == mix and hash(mix) == hash(
        road_from_spec(road_to_spec(mix))
    )
    hump = Sum((Hump(0.08, 3.5, 10.0),))
    assert road_from_spec(road_to_spec(hump)) == hump
    with pytest.raises(ValueError, match="event_kinds"):
        Mix(event_kinds=("bump", "speed_table"))
    with pytest.raises(ValueError, match="distinct"):
        Mix(event_kinds=("bump", "bump"))


def test_event_ranges_override_the_kinds_ranges_and_keep_the_draw_order():
    """``Mix.event_ranges``: the named kinds draw from the given ranges, the others as before,
    from the same generator calls (a mix without overrides draws what it drew)."""
    ranges = (("step_up", (0.10, 0.14), (0.01, 0.05)), ("bump", (0.10, 0.14), (0.4, 1.2)))
    harsh = Mix(event_probability=1.0, event_kinds=("bump", "step_up", "hump"),
                event_ranges=ranges)  # fmt: skip
    plain = Mix(event_probability=1.0, event_kinds=("bump", "step_up", "hump"))
    rng, twin = np.random.default_rng(5), np.random.default_rng(5)
    kinds = set()
    for _ in range(200):
        e, p = harsh.sample(rng, 100.0).parts[1], plain.sample(twin, 100.0).parts[1]
        assert type(e) is type(p)  # the same generator calls draw the same kind
        kinds.add(type(e).__name__)
        if isinstance(e, Step):
            assert 0.10 <= e.height <= 0.14 and 0.01 <= e.rise_m <= 0.05
        elif isinstance(e, Bump):
            assert 0.10 <= e.height <= 0.14 and 0.4 <= e.length <= 1.2
        else:  # not overridden: the same draw
            assert e == p
    assert kinds == {"Step", "Bump", "Hump"}
    assert road_from_spec(road_to_spec(harsh)) == harsh
    assert "event_ranges" not in road_to_spec(plain)  # old specs (and track hashes) unchanged


@pytest.mark.parametrize(
    "ranges, match",
    [
        ((("kerb", (0.1, 0.2), (0.01, 0.02)),), "event_ranges"),
        ((("bump", (0.2, 0.1), (0.5, 1.0)),), "bump size high"),
        ((("bump", (0.1, 0.2), (0.5, 1.0)), ("bump", (0.1, 0.2), (0.5, 1.0))), "twice"),
        ((("hump", (0.1, 0.2), (0.3, 1.0)),), "invalid event"),
        (("bump",), "entries"),
    ],
)
def test_bad_event_ranges_raise(ranges, match):
    with pytest.raises(ValueError, match=match):
        Mix(event_ranges=ranges)


def test_events_evaluated_on_their_window_give_the_whole_grid_bits():
    """Bumps, potholes and humps compute their shape on their own points only: the same bits as
    the shape written over the whole grid (zero outside), as the first releases computed it."""
    draws = np.random.default_rng(2)
    for _ in range(30):
        x = np.arange(8001) * draws.uniform(0.005, 0.05)
        start, length = draws.uniform(0.0, 150.0), draws.uniform(0.3, 3.0)
        for event in (Bump(0.05, length, start), Pothole(0.07, length, start)):
            sign, size = (1.0, 0.05) if isinstance(event, Bump) else (-1.0, 0.07)
            s = (x - start) / max(length, 0.005 * 20.0)
            inside = (s > 0.0) & (s < 1.0)
            height, long = sign * size, max(length, 0.005 * 20.0)
            z = np.where(inside, 0.5 * height * (1.0 - np.cos(2.0 * np.pi * s)), 0.0)
            slope = np.where(inside, np.pi * height / long * np.sin(2.0 * np.pi * s), 0.0)
            got = event.realize(x, 20.0, None, 0.005)
            assert got[0].tobytes() == z.tobytes() and got[1].tobytes() == slope.tobytes()
        hump = Hump(0.07, max(length, 0.3), start)
        h, half = hump.height, 0.5 * hump.length
        radius = (half**2 + h**2) / (2.0 * h)
        u = x - (start + half)
        inside = np.abs(u) < half
        root = np.sqrt(np.where(inside, radius**2 - u**2, radius**2))
        got = hump.realize(x, 20.0, None, 0.005)
        assert got[0].tobytes() == np.where(inside, root - (radius - h), 0.0).tobytes()
        assert got[1].tobytes() == np.where(inside, -u / root, 0.0).tobytes()
