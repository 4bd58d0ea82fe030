"""ISO 8608 synthesis at fast FFT lengths (road_random.fast_length, ``fft_size="fast"``)."""

import numpy as np
import pytest

from macpherson_gym.road_random import FFT_SIZES, ISO8608, Mix, fast_length


def _smooth(m: int) -> bool:
    for p in (2, 3, 5):
        while m % p == 0:
            m //= p
    return m == 1


def test_fast_length_is_the_smallest_even_5_smooth_number_not_below_n():
    for n in [*range(1, 4000), 8002, 16002, 2**25 - 3]:
        f = fast_length(n)
        assert f >= n and f % 2 == 0 and _smooth(f), n
        if n < 4000:
            assert not any(m % 2 == 0 and _smooth(m) for m in range(n, f)), n
    assert fast_length(8002) == 8100 and fast_length(16002) == 16200


@pytest.mark.parametrize("fft_size", FFT_SIZES)
def test_the_variance_over_one_period_is_the_psd_integral(fft_size):
    """Over one whole FFT period the mean square of a harmonic sum is half the sum of its
    squared amplitudes, whatever the phases: sum of Gd(n_k) dn over the band, which tends to
    the integral Gd(n0) n0^2 (1/n_lo - 1/n_hi) of Gd = Gd(n0) (n0/n)^2 as dn shrinks."""
    road, dx, n_points = ISO8608("C", fft_size=fft_size), 0.05, 8001
    n_fft = road.fft_points(dx, n_points)
    assert n_fft == (fast_length(8002) if fft_size == "fast" else 8002)
    x = np.arange(n_fft) * dx  # the whole period
    z, _ = road.realize(x, 20.0, np.random.default_rng(0), 0.0)
    freqs = np.fft.rfftfreq(n_fft, dx)
    n_hi = min(road.n_max, road.max_frequency_hz / 20.0)
    band = (freqs >= road.n_min) & (freqs <= n_hi)
    gd = 256e-6 * (0.1 / freqs[band]) ** 2  # class C: Gd(n0) = 256e-6 m^3 (ISO 8608)
    expected = np.sum(gd) / (n_fft * dx)
    # the sum and the FFT of n_fft terms round at ~n_fft eps relative
    np.testing.assert_allclose(np.mean(z**2) - np.mean(z) ** 2, expected, rtol=1e-12 * n_fft)
    integral = 256e-6 * 0.1**2 * (1.0 / road.n_min - 1.0 / n_hi)
    # the sum is a right-Riemann sum of a decreasing function from n_min: within one
    # term's width of the integral (Gd(n_min) dn)
    assert abs(expected - integral) <= 256e-6 * (0.1 / road.n_min) ** 2 / (n_fft * dx)


def test_mix_draws_iso_roads_of_its_fft_size():
    rng = np.random.default_rng(1)
    road = Mix(fft_size="fast", event_probability=0.0).sample(rng, 100.0)
    assert road.parts[0].fft_size == "fast"
    with pytest.raises(ValueError, match="fft_size"):
        ISO8608(fft_size="slow")


def _full_band(road, x_m, speed, rng):
    """The synthesis written over every frequency (amplitude zero outside the band), as the v0
    and first v1 releases computed it: the band-only code must give the same bits."""
    from macpherson_gym.road_random import iso8608_psd

    dx = x_m[1] - x_m[0]
    n_fft = road.fft_points(dx, x_m.size)
    freqs = np.fft.rfftfreq(n_fft, d=dx)
    band = (freqs >= road.n_min) & (freqs <= min(road.n_max, road.max_frequency_hz / speed,
                                                 0.5 / dx))  # fmt: skip
    amplitude = np.zeros_like(freqs)
    amplitude[band] = np.sqrt(2.0 * iso8608_psd(freqs[band], road.road_class) / (n_fft * dx))
    spectrum = 0.5 * n_fft * amplitude * np.exp(1j * rng.uniform(0.0, 2.0 * np.pi, freqs.size))
    if x_m[0] != 0.0:
        spectrum = spectrum * np.exp(2j * np.pi * freqs * x_m[0])
    z = np.fft.irfft(spectrum, n=n_fft)[: x_m.size]
    return z, np.fft.irfft(2j * np.pi * freqs * spectrum, n=n_fft)[: x_m.size]


@pytest.mark.parametrize("fft_size", FFT_SIZES)
def test_band_only_synthesis_gives_the_full_band_bits(fft_size):
    draws = np.random.default_rng(5)
    for k in range(12):
        road = ISO8608(str(draws.choice(list("ABCDE"))), fft_size=fft_size)
        speed = float(draws.uniform(5.0, 30.0))
        x_m = float(draws.choice([0.0, 3.7])) + np.arange(8001) * (0.5 * speed * 0.0025)
        got = road.realize(x_m, speed, np.random.default_rng(k), 0.005)
        want = _full_band(road, x_m, speed, np.random.default_rng(k))
        for a, b in zip(got, want, strict=True):
            assert a.tobytes() == b.tobytes(), (k, fft_size)
