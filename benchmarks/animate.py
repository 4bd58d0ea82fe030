"""Animation of a passive run over a road, as a GIF (matplotlib's PillowWriter).

``python -m benchmarks.animate`` drives ``McPherson-v0`` (preset ``hurel2013``) over a 1-cos
bump 0.08 m high and 1 m long at 10 m/s and writes ``results/validation/bump.gif`` and one
frame, ``results/validation/frame.png``, with the drawings of :mod:`macpherson_gym.render`.
``--env QuarterCar-v0`` animates the quarter car; ``--road`` takes any road spec of
:func:`benchmarks.runs.parse_road`.
"""

from __future__ import annotations

import argparse
import pathlib

import numpy as np

from macpherson_gym.render import Renderer, road_window

from .runs import full_env_id, parse_road, run_env

__all__ = ["main", "frames"]

PROFILE_SPACING_M = 0.02  # [m] road samples of the side-view strip


def frames(
    run: dict, road, speed_mps: float, fps: float, width: int = 480, height: int = 480
) -> list[np.ndarray]:
    """RGB frames of a :func:`benchmarks.runs.run_env` output at ``fps`` frames per second."""
    dt = float(run["dt"])
    model = run["model_name"]
    every = max(1, int(round(1.0 / (fps * dt))))
    length = speed_mps * float(run["time_s"][-1]) + 5.0
    x_m = np.arange(0.0, length, PROFILE_SPACING_M)
    road_z, _ = road.realize(x_m, speed_mps, np.random.default_rng(0), 2.0 * dt)
    road_z = road_z - road_z[0]
    renderer = Renderer(model, width, height, (float(road_z.min()), float(road_z.max())))
    images = [
        renderer.frame(
            run["params"], np.zeros(4), 0.0, road_window(road_z, PROFILE_SPACING_M, 0), time_s=0.0
        )
    ]
    for k in range(every - 1, len(run["time_s"]), every):
        t = float(run["time_s"][k])
        index = int(round(speed_mps * t / PROFILE_SPACING_M))
        images.append(
            renderer.frame(
                run["params"],
                run["state"][k],
                float(run["road_height_m"][k]),
                road_window(road_z, PROFILE_SPACING_M, index),
                time_s=t,
            )
        )
    return images


def save_gif(images: list[np.ndarray], path: pathlib.Path, fps: float) -> None:
    """Write frames as a GIF with matplotlib's PillowWriter."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import PillowWriter

    h, w = images[0].shape[:2]
    fig = plt.figure(figsize=(w / 100, h / 100), dpi=100)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_axis_off()
    shown = ax.imshow(images[0])
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(path), dpi=100):
        for image in images:
            shown.set_data(image)
            writer.grab_frame()
    plt.close(fig)


def main(argv: list[str] | None = None) -> pathlib.Path:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="macpherson_gym/McPherson-v0")
    parser.add_argument("--preset", default=None, help="default: hurel2013 for McPherson")
    parser.add_argument("--road", default="bump:height=0.08,length=1.0")
    parser.add_argument("--speed", type=float, default=10.0, help="[m/s]")
    parser.add_argument("--duration", type=float, default=2.5, help="[s]")
    parser.add_argument("--fps", type=float, default=25.0)
    parser.add_argument(
        "--out", type=pathlib.Path, default=pathlib.Path("results/validation/bump.gif")
    )
    parser.add_argument(
        "--frame",
        type=pathlib.Path,
        default=None,
        help="PNG of the frame at the largest travel (default: frame.png beside the GIF)",
    )
    args = parser.parse_args(argv)
    env_id = full_env_id(args.env)
    is_mcpherson = env_id.endswith("McPherson-v0")
    preset = args.preset or ("hurel2013" if is_mcpherson else None)
    road = parse_road(args.road)
    run = run_env(env_id, road, args.speed, args.duration, dt=0.01, preset=preset)
    run["model_name"] = "mcpherson" if is_mcpherson else "quarter_car"
    images = frames(run, road, args.speed, args.fps)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    save_gif(images, args.out, args.fps)
    frame_path = args.frame or args.out.with_name("frame.png")
    every = max(1, int(round(1.0 / (args.fps * float(run["dt"])))))
    peak = int(np.argmax(np.abs(run["suspension_travel_m"][every - 1 :: every]))) + 1
    import matplotlib.image

    matplotlib.image.imsave(frame_path, images[peak])
    print(f"wrote {args.out} ({len(images)} frames) and {frame_path}")
    return args.out


if __name__ == "__main__":
    main()
