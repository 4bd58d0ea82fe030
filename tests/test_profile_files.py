"""Measured profiles from CSV and OpenCRG files: reading, checks, specs, envs."""

import copy
import json
import pickle

import gymnasium as gym
import numpy as np
import pytest

import macpherson_gym  # noqa: F401  (registers the envs)
from macpherson_gym import road_resample
from macpherson_gym.profile_files import read_profile
from macpherson_gym.road_spec import road_from_spec, road_to_spec
from macpherson_gym.roads import Profile

DX = 0.05  # [m]


def write_csv(path, x, z, header="distance_m,elevation_m,lane"):
    lines = ["# a test profile", header] if header else []
    lines += [f"{float(a)!r},{float(b)!r},1" for a, b in zip(x, z, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture
def wavy(tmp_path):
    x = 100.0 + DX * np.arange(4001)  # 200 m, starting at 100 m
    z = 3.0 + 0.02 * (x - 100.0) + 0.004 * np.sin(2 * np.pi * x / 5.0)  # 2 % grade + 5 m waves
    return write_csv(tmp_path / "wavy.csv", x, z), x, z


def test_csv_is_read_with_grade_removed_and_provenance(wavy):
    path, x, z = wavy
    p = Profile.from_file(path)
    assert p.path == str(path.resolve()) and len(p.sha256) == 64
    assert p.x[0] == 0.0 and p.x[-1] == pytest.approx(200.0) and p.end == "error"
    waves = 0.004 * np.sin(2 * np.pi * x / 5.0)
    inner = slice(400, -400)  # 20 m from the ends
    np.testing.assert_allclose(p.z[inner], waves[inner], atol=2e-4)  # 5 m waves kept
    headerless = write_csv(path.with_name("plain.csv"), x, z, header=None)
    np.testing.assert_array_equal(Profile.from_file(headerless).z, p.z)


def test_highpass_gain_is_as_stated():
    n = 2**14
    x = DX * np.arange(n)
    for nu, gain in ((0.01, 0.5), (0.05, 625 / 626)):
        wave = np.cos(2 * np.pi * nu * x)
        out = road_resample.highpass(wave, DX, 0.01)
        mid = slice(n // 4, 3 * n // 4)
        ratio = np.std(out[mid]) / np.std(wave[mid])
        assert ratio == pytest.approx(gain, rel=0.05)


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("d,e\n0,0\n1,0\n", "lacks column"),
        ("distance_m,elevation_m\n0,0\n0.1,x\n0.2,0\n0.3,0\n", "no number"),
        ("distance_m,elevation_m\n0,0\n0.1,nan\n0.2,0\n0.3,0\n", "non-finite"),
        ("distance_m,elevation_m\n0,0\n0.2,0\n0.1,0\n0.3,0\n", "not strictly increasing"),
        ("0,0\n0.0001,0\n0.0002,0\n0.0003,0\n0.0004,0\n", "in metres"),  # km
        ("0,0\n0.1,4\n0.2,-3\n0.3,2\n0.4,-1\n0.5,2\n", "in metres"),  # mm
    ],
)
def test_bad_files_raise_naming_file_and_problem(tmp_path, text, problem):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError, match=problem) as err:
        read_profile(path)
    assert "bad.csv" in str(err.value)
    for name in ("missing.csv", "road.txt"):
        (tmp_path / "road.txt").write_text("0,0\n")
        with pytest.raises(ValueError, match=name):
            read_profile(tmp_path / name)


def test_spec_round_trips_without_rereading_the_file(wavy, tmp_path, monkeypatch):
    path, _, _ = wavy
    monkeypatch.chdir(tmp_path)
    road = road_from_spec({"type": "Profile", "path": "wavy.csv", "end": "loop"})
    assert road.path == str(path) and road.end == "loop"  # resolved at construction
    spec = road_to_spec(road)
    assert {"x", "z", "path", "sha256", "highpass_n", "max_frequency_hz"} <= set(spec)
    text = json.dumps(spec, allow_nan=False)
    path.write_text("distance_m,elevation_m\n0,0\n1,1\n")  # the file changes ...
    again = road_from_spec(json.loads(text))
    assert again == road and hash(again) == hash(road)  # ... the data spec does not read it
    assert pickle.loads(pickle.dumps(road)) == road and copy.deepcopy(road) == road
    with pytest.raises(ValueError, match="changed"):
        road_from_spec({"type": "Profile", "path": "wavy.csv", "sha256": road.sha256})
    with pytest.raises(ValueError, match="x and z come from the file"):
        road_from_spec({"type": "Profile", "path": "wavy.csv", "speed": 3})


def test_env_drives_a_file_profile_from_a_spec(wavy):
    path, _, _ = wavy
    spec = {"type": "Profile", "path": str(path)}
    env = gym.make("macpherson_gym/QuarterCar-v0", road=spec, speed=15.0, duration_s=10.0)
    env.reset(seed=0)
    _, _, _, trunc, info = env.step(np.zeros(1, dtype=np.float32))
    assert np.isfinite(info["road_height_m"])
    assert env.unwrapped.config.to_dict()["road"]["sha256"] == Profile.from_file(path).sha256
    with pytest.raises(ValueError, match="is 200 m long"):  # 10 s at 30 m/s: 300 m
        env.reset(options={"road": spec, "speed": 30.0})
    looped = dict(spec, end="loop")
    env.reset(options={"road": looped, "speed": 30.0})  # a loop is long enough
    env.close()


def test_bandlimited_resampling_and_the_loop_seam():
    def waves(x):
        return 0.01 * np.sin(2 * np.pi * 2.0 * x) + 0.01 * np.sin(2 * np.pi * 0.2 * x)

    x = 0.1 * np.arange(1000)  # 100 m at 0.1 m
    z = waves(x)
    p = Profile(x, z, max_frequency_hz=50.0)
    grid = np.arange(0.0, 90.0, 0.01)
    slow, slow_slope = p.realize(grid, 10.0, None, 0.005)  # 5 cycles/m: both waves pass
    fast, _ = p.realize(grid, 40.0, None, 0.005)  # 1.25 cycles/m: the 2 cycles/m wave is cut
    inner = (grid > 10.0) & (grid < 80.0)
    np.testing.assert_allclose(slow[inner], waves(grid[inner]), atol=2e-4)
    np.testing.assert_allclose(fast[inner], 0.01 * np.sin(2 * np.pi * 0.2 * grid[inner]),
                               atol=2e-4)  # fmt: skip
    fd = np.gradient(slow, grid)  # the slope is the height's derivative
    np.testing.assert_allclose(slow_slope[inner], fd[inner], atol=2e-3)
    loop = Profile(x, z, end="loop")
    assert loop.length_m == np.inf
    period = x.size * 0.1 - road_resample.SEAM_M
    h, s = loop.realize(np.array([period - 1e-6, period, 2 * period]), 10.0, None, 0.005)
    assert h[0] == pytest.approx(h[1], abs=1e-6) and h[1] == pytest.approx(h[2], abs=1e-9)


def test_crg_track_at_a_lateral_offset(tmp_path):
    crg = pytest.importorskip("pyopencrg")
    rng = np.random.default_rng(0)
    v = np.linspace(-1.5, 1.5, 7)
    z = 0.003 * rng.standard_normal((2000, v.size))  # 200 m at 0.1 m
    path = tmp_path / "road.crg"
    crg.CrgRoad(z, u_inc=0.1, v=v).save(str(path), fmt="LDFI")
    p = Profile.from_file(path, lateral_offset_m=0.5, highpass_n=0.0)
    assert p.lateral_offset_m == 0.5 and p.x[-1] == pytest.approx(199.9)
    t = np.arange(2000) * 0.1
    column = z[:, 4] - np.polyval(np.polyfit(t, z[:, 4], 1), t)
    np.testing.assert_allclose(p.z, column, atol=2e-9)  # the text format's rounding
    assert road_from_spec(road_to_spec(p)) == p
    with pytest.raises(ValueError, match="outside the road"):
        Profile.from_file(path, lateral_offset_m=2.0)
    z[50, 3] = np.nan  # a hole on the reference line
    crg.CrgRoad(z, u_inc=0.1, v=v).save(str(path), fmt="LDFI")
    with pytest.warns(UserWarning, match="NaN"), pytest.raises(ValueError, match="non-finite"):
        Profile.from_file(path)
    (tmp_path / "junk.crg").write_text("not a crg file\n")
    with pytest.raises(ValueError, match="junk.crg"):
        Profile.from_file(tmp_path / "junk.crg")
