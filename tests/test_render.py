"""Offscreen drawings of both cars (macpherson_gym.render) and the animation command."""

import matplotlib
import numpy as np
import pytest

from macpherson_gym.models import mcpherson, quarter_car
from macpherson_gym.render import MODELS, Renderer, render_frame, road_window

PARAMS = {"mcpherson": mcpherson.preset("ride"), "quarter_car": quarter_car.preset("swift")}
SIZE = (160, 200)  # (height, width) [pixels]


@pytest.mark.parametrize("model", MODELS)
def test_frame_is_an_rgb_image_that_moves_with_the_state(model):
    backend = matplotlib.get_backend()
    p = PARAMS[model]
    rest = render_frame(model, p, np.zeros(4), width=SIZE[1], height=SIZE[0])
    assert rest.shape == (*SIZE, 3) and rest.dtype == np.uint8
    assert rest.min() < 100 < rest.max()  # something is drawn on the white background
    jounce = np.array([0.01, 0.2, 0.0, 0.0]) if model == "mcpherson" else np.array([0, 0.05, 0, 0])
    moved = render_frame(model, p, jounce, 0.02, width=SIZE[1], height=SIZE[0])
    assert np.mean(np.any(moved != rest, axis=-1)) > 0.01
    assert matplotlib.get_backend() == backend  # the global backend is left alone


def test_renderer_reuse_gives_the_same_frame_as_a_fresh_drawing():
    p = PARAMS["mcpherson"]
    z = np.concatenate([np.zeros(50), 0.02 * (1 - np.cos(np.linspace(0, 2 * np.pi, 50)))])
    profile = road_window(np.concatenate([z, np.zeros(200)]), 0.02, 40)
    state = np.array([0.005, -0.1, 0.3, 1.0, 250.0])  # full env state: force appended
    renderer = Renderer("mcpherson", SIZE[1], SIZE[0])
    renderer.frame(PARAMS["mcpherson"], np.zeros(4))
    again = renderer.frame(p, state, 0.01, profile, time_s=0.5)
    fresh = Renderer("mcpherson", SIZE[1], SIZE[0]).frame(p, state, 0.01, profile, time_s=0.5)
    np.testing.assert_array_equal(again, fresh)


def test_road_window_is_centred_on_the_tyre():
    x, z = road_window(np.arange(100.0), 0.5, 10, behind_m=2.0, ahead_m=3.0)
    assert x[0] == -2.0 and x[-1] == 3.0
    assert z[list(x).index(0.0)] == 10.0


def test_unknown_model_is_rejected():
    with pytest.raises(ValueError, match="model must be one of"):
        Renderer("bicycle")


def test_animation_command_writes_a_gif_and_a_frame(tmp_path):
    from PIL import Image

    from benchmarks import animate

    out = tmp_path / "qc.gif"
    animate.main(["--env", "QuarterCar-v0", "--duration", "0.4", "--fps", "10", "--out", str(out)])
    with Image.open(out) as gif:
        assert gif.n_frames == 5  # the rest state and 4 frames
    assert (tmp_path / "frame.png").stat().st_size > 0
