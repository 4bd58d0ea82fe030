"""Road profiles: ISO 8608 spectra, event shapes, slope consistency, bad input."""

import numpy as np
import pytest
from scipy.signal import welch

from macpherson_gym import roads


@pytest.mark.parametrize("road_class", ["A", "D"])
def test_iso8608_welch_psd_lies_around_gd(road_class):
    dx, speed = 0.05, 5.0  # slow enough that the 50 Hz band limit is 10 cycles/m
    x = np.arange(200_000) * dx  # 10 km
    z, _ = roads.ISO8608(road_class).realize(x, speed, np.random.default_rng(42), 0.0)
    f, pxx = welch(z, fs=1.0 / dx, nperseg=8192)  # one-sided PSD [m^2/(cycles/m)] = [m^3]
    gd = roads.iso8608_psd(f[1:], road_class)
    ratio = pxx[1:] / gd
    # octave bands from 0.02 to 5 cycles/m, each band's mean within ±25 %
    edges = 0.02 * 2.0 ** np.arange(0, 9)
    for lo, hi in zip(edges[:-1], edges[1:], strict=False):
        band = (f[1:] >= lo) & (f[1:] < hi)
        assert 0.75 < ratio[band].mean() < 1.25, (lo, hi, ratio[band].mean())


def test_iso8608_uses_geometric_mean_class_values():
    assert roads.ISO8608_GD_N0["A"] == pytest.approx(16e-6)
    assert roads.ISO8608_GD_N0["C"] == pytest.approx(256e-6)
    assert roads.ISO8608_GD_N0["H"] == pytest.approx(262144e-6)
    assert roads.iso8608_psd(0.2, "C") == pytest.approx(64e-6)


def test_iso8608_band_limit_follows_speed():
    dx = 0.01
    x = np.arange(100_000) * dx
    z, _ = roads.ISO8608("C", max_frequency_hz=20.0).realize(x, 10.0, np.random.default_rng(0), 0)
    f, pxx = welch(z, fs=1 / dx, nperseg=8192)
    assert pxx[f > 2.5].max() < 1e-3 * roads.iso8608_psd(2.0, "C")  # nothing above 2 cycles/m


def test_iso8608_is_seeded():
    x = np.arange(1000) * 0.1
    a = roads.ISO8608("B").realize(x, 20.0, np.random.default_rng(1), 0.0)
    b = roads.ISO8608("B").realize(x, 20.0, np.random.default_rng(1), 0.0)
    c = roads.ISO8608("B").realize(x, 20.0, np.random.default_rng(2), 0.0)
    assert np.array_equal(a[0], b[0]) and not np.array_equal(a[0], c[0])


ROADS = [
    roads.ISO8608("C"),
    roads.Bump(0.05, 1.0, start_m=2.0),
    roads.Pothole(0.04, 0.8, start_m=2.0),
    roads.Step(0.05, start_m=2.0, rise_m=0.3),
    roads.Sine(0.01, 2.0),
    roads.Chirp(0.01, 0.5, 10.0, duration_s=0.5),
    roads.Sum((roads.ISO8608("A"), roads.Bump(0.03, 0.5, 3.0))),
]


@pytest.mark.parametrize("road", ROADS, ids=lambda r: type(r).__name__)
def test_slope_is_the_derivative_of_height(road):
    dx = 0.001
    x = np.arange(8000) * dx
    z, slope = road.realize(x, 10.0, np.random.default_rng(3), 0.0)
    np.testing.assert_allclose(
        np.diff(z) / dx, 0.5 * (slope[1:] + slope[:-1]), atol=2e-3 * max(1.0, np.abs(slope).max())
    )


def test_event_shapes():
    x = np.linspace(0, 5, 5001)
    z, _ = roads.Bump(0.05, 1.0, start_m=1.0).realize(x, 10.0, None, 0.0)
    assert z.max() == pytest.approx(0.05) and x[z.argmax()] == pytest.approx(1.5)
    z, _ = roads.Pothole(0.03, 1.0, start_m=1.0).realize(x, 10.0, None, 0.0)
    assert z.min() == pytest.approx(-0.03)
    z, _ = roads.Step(0.05, start_m=1.0, rise_m=0.5).realize(x, 10.0, None, 0.0)
    assert z[-1] == pytest.approx(0.05) and z[x < 1.0].max() == 0.0


def test_events_are_stretched_to_what_the_integrator_resolves():
    x = np.linspace(0, 3, 30001)
    z, _ = roads.Step(0.05, start_m=1.0, rise_m=0.01).realize(x, 30.0, None, 0.005)
    rise = x[(z > 0) & (z < 0.05)]
    assert rise.max() - rise.min() == pytest.approx(0.15, abs=1e-3)


def test_profile_is_linear_between_samples():
    p = roads.Profile(np.array([0.0, 1.0, 3.0]), np.array([0.0, 0.1, -0.1]))
    z, slope = p.realize(np.array([0.5, 2.0]), 10.0, None, 0.0)
    np.testing.assert_allclose(z, [0.05, 0.0])
    np.testing.assert_allclose(slope, [0.1, -0.1])
    assert p.length_m == 3.0


def test_a_pothole_is_a_bump_upside_down():
    x = np.linspace(0, 5, 5001)
    for args in [(0.05, 1.0, 1.0), (0.2, 0.05, 2.3)]:
        bump = roads.Bump(*args).realize(x, 10.0, None, 0.005)
        pothole = roads.Pothole(*args).realize(x, 10.0, None, 0.005)
        assert all(np.array_equal(p, -b) for p, b in zip(pothole, bump, strict=True))
    assert repr(roads.Pothole()) == "Pothole(depth=0.05, length=1.0, start_m=1.0, length_m=inf)"


@pytest.mark.parametrize("road", [*ROADS, roads.Flat(), roads.Profile([0.0, 1.0], [0.0, 0.1])],
                         ids=lambda r: type(r).__name__)  # fmt: skip
def test_concrete_roads_sample_themselves_without_drawing(road):
    rng = np.random.default_rng(5)
    state = rng.bit_generator.state
    assert road.sample(rng, 100.0) is road and rng.bit_generator.state == state
    assert isinstance(road, roads.Road)


def test_profiles_compare_and_hash_by_content():
    a = roads.Profile([0.0, 1.0, 2.0], [0.0, 0.1, 0.0])
    b = roads.Profile(np.array([-0.0, 1.0, 2.0]), np.array([0.0, 0.1, 0.0]))
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    assert a != roads.Profile([0.0, 1.0, 2.0], [0.0, 0.2, 0.0]) and a != roads.Flat()
    with pytest.raises(ValueError, match="read-only"):
        a.z[0] = 1.0


def test_roads_hash_even_when_given_lists():
    mix = roads.Mix(classes=["A", "B"], event_height_m=[0.02, 0.05])
    assert mix == roads.Mix(classes=("A", "B"), event_height_m=(0.02, 0.05))
    assert hash(roads.Sum([mix, roads.Flat()])) == hash(roads.Sum((mix, roads.Flat())))


def test_mix_draws_class_and_events():
    rng = np.random.default_rng(0)
    draws = [roads.Mix().sample(rng, 200.0) for _ in range(400)]
    classes = {d.parts[0].road_class for d in draws}
    with_event = [d for d in draws if len(d.parts) == 2]
    assert classes == {"A", "B", "C"}
    assert 0.24 < len(with_event) / len(draws) < 0.36
    for d in with_event:
        ev = d.parts[1]
        size = ev.height if isinstance(ev, roads.Bump) else ev.depth
        assert 0.02 <= size <= 0.08 and 0.5 <= ev.length <= 2.0
        assert 1.0 <= ev.start_m <= 200.0 - ev.length


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: roads.ISO8608("Z"), "road_class"),
        (lambda: roads.ISO8608("C", n_min=-1.0), "n_min"),
        (lambda: roads.Bump(height=-0.1), "height"),
        (lambda: roads.Pothole(depth=0.05, length=0.0), "length"),
        (lambda: roads.Step(rise_m=0.0), "rise_m"),
        (lambda: roads.Sine(frequency=0.0), "frequency"),
        (lambda: roads.Mix(classes=("A", "Q")), "classes"),
        (lambda: roads.Mix(event_probability=1.5), "event_probability"),
        (lambda: roads.Profile(np.array([0.0, 0.0]), np.zeros(2)), "increasing"),
        (lambda: roads.Profile(np.array([0.0, 1.0]), np.array([0.0, np.nan])), "finite"),
    ],
)
def test_bad_roads_raise(make, field):
    with pytest.raises(ValueError, match=field):
        make()
