"""Measured road profiles from files: CSV and ASAM OpenCRG (``.crg``), read as data only.

:func:`read_profile` reads a file once, when the road is built, and returns a
:class:`~macpherson_gym.roads.Profile` that *holds* the data (with the file's absolute path and
SHA-256 as provenance), so copies, pickles, subprocess vector envs and the config's
``to_dict()`` work without the file. Nothing in a file is executed or unpickled.

* **CSV**: columns ``distance_m`` and ``elevation_m`` in metres, found by name in a header row
  (other columns are ignored); without a header the first two columns are taken. Lines
  starting with ``#`` are comments. Distances must increase strictly.
* **OpenCRG**: read by `pyopencrg <https://pypi.org/project/pyopencrg/>`_ (Apache-2.0, pure
  numpy; ``pip install macpherson-gym[crg]``), any of the KRBI, KDBI, LRFI and LDFI formats.
  A planar car needs one track: the surface elevation (grid plus reference-line elevation and
  banking) along the reference line at the lateral offset ``lateral_offset_m`` (default 0, the
  reference line); ``u`` is the distance.

Then, for both: distances start at 0 (the first sample); the profile is put on a uniform grid
at its median spacing (linear interpolation, only where the spacing varies); the grade is
removed by :func:`~macpherson_gym.road_resample.highpass` (the least-squares line, then a
zero-phase high-pass at ``highpass_n`` = 0.01 cycles/m, the lower end of the ISO 8608 band,
so wavelengths over 100 m are taken out: the env's heights are from a flat-road
equilibrium). A bad file raises `ValueError` naming the file and the problem: missing
columns, unreadable or non-finite numbers, non-increasing distance, a spacing outside
1 mm-1 m or heights over 0.5 m after grade removal (wrong units, e.g. km or mm), a lateral
offset outside the CRG road, or missing values on the track.
"""

from __future__ import annotations

import csv
import hashlib
import os
from typing import Any

import numpy as np

from . import road_resample
from .road_shapes import Profile

__all__ = ["read_profile", "read_csv", "read_crg", "file_sha256", "HIGHPASS_N"]

HIGHPASS_N = 0.01  # [cycles/m] default grade high-pass (ISO 8608 band's lower end)
MAX_HEIGHT_M = 0.5  # [m] largest |height| after grade removal that is taken as metres
SPACING_M = (1e-3, 1.0)  # [m] accepted sample spacing


def file_sha256(path: str) -> str:
    """Hex SHA-256 of the bytes of ``path``."""
    with open(path, "rb") as handle:
        return hashlib.sha256(handle.read()).hexdigest()


def read_csv(path: str) -> tuple[np.ndarray, np.ndarray]:
    """Distances [m] and elevations [m] of a CSV profile (see the module docs)."""
    with open(path, newline="") as handle:
        rows = [r for r in csv.reader(handle) if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise ValueError(f"{path}: no data rows")
    head = [c.strip().lower() for c in rows[0]]
    cols = (0, 1)
    if not _is_number(head[0]):
        missing = [c for c in ("distance_m", "elevation_m") if c not in head]
        if missing:
            raise ValueError(f"{path}: header {rows[0]} lacks column(s) {missing}")
        cols, rows = (head.index("distance_m"), head.index("elevation_m")), rows[1:]
    data = np.empty((len(rows), 2))
    for i, row in enumerate(rows):
        try:
            data[i] = [float(row[c]) for c in cols]
        except (ValueError, IndexError):
            raise ValueError(f"{path}: data row {i + 1} ({row}) has no number in column(s) "
                             f"{list(cols)}") from None  # fmt: skip
    return data[:, 0], data[:, 1]


def read_crg(path: str, lateral_offset_m: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Distances ``u`` [m] and surface elevations [m] of an OpenCRG file along one track."""
    try:
        import pyopencrg
    except ImportError:
        raise ImportError(
            f"{path}: reading OpenCRG files needs pyopencrg (pip install 'macpherson-gym[crg]')"
        ) from None
    try:
        road = pyopencrg.read(path)
    except (OSError, ValueError) as exc:  # its format errors are ValueErrors
        raise ValueError(f"{path}: not a readable OpenCRG file: {exc}") from None
    if not road.v_min <= lateral_offset_m <= road.v_max:
        raise ValueError(f"{path}: lateral_offset_m = {lateral_offset_m} m is outside the road "
                         f"({road.v_min:g} to {road.v_max:g} m)")  # fmt: skip
    u = np.asarray(road.u, dtype=float)
    z = np.asarray(road.uv_to_z(u, np.full_like(u, lateral_offset_m)), dtype=float)
    return u, z


def read_profile(
    path: str | os.PathLike[str],
    *,
    lateral_offset_m: float = 0.0,
    highpass_n: float = HIGHPASS_N,
    end: str = "error",
    max_frequency_hz: float = 50.0,
    sha256: str | None = None,
) -> Profile:
    """The :class:`~macpherson_gym.roads.Profile` of a ``.csv`` or ``.crg`` file.

    Parameters
    ----------
    path : str or path-like
        The file; a relative path is resolved against the working directory now.
    lateral_offset_m : float
        [m] CRG only: lateral position of the track (0: the reference line).
    highpass_n : float
        [cycles/m] grade high-pass cut-off (0: only the least-squares line is removed).
    end, max_frequency_hz
        The :class:`~macpherson_gym.roads.Profile` options (defaults: an error when the profile
        is too short; band-limited to 50 Hz at the speed, as the ISO 8608 roads).
    sha256 : str, optional
        The file's expected SHA-256: a `ValueError` if the file changed since.

    Raises
    ------
    ValueError
        A bad file (see the module docs), a changed file or an unknown extension.
    """
    full = os.path.abspath(os.fspath(path))
    if not os.path.isfile(full):
        raise ValueError(f"{full}: no such road profile file")
    digest = file_sha256(full)
    if sha256 is not None and sha256 != digest:
        raise ValueError(f"{full}: the file changed (sha256 {digest}, expected {sha256})")
    ext = os.path.splitext(full)[1].lower()
    if ext == ".csv":
        if lateral_offset_m != 0.0:
            raise ValueError(f"{full}: lateral_offset_m applies to OpenCRG files only")
        x, z = read_csv(full)
    elif ext == ".crg":
        x, z = read_crg(full, lateral_offset_m)
    else:
        raise ValueError(f"{full}: unknown profile format {ext!r} (.csv or .crg)")
    z = _prepare(full, x, z, highpass_n)
    dx = float(np.median(np.diff(x)))
    x_uniform = dx * np.arange(z.size)
    return Profile(
        x_uniform, z, end=end, max_frequency_hz=max_frequency_hz, path=full, sha256=digest,
        lateral_offset_m=lateral_offset_m, highpass_n=highpass_n,
    )  # fmt: skip


def _prepare(path: str, x: np.ndarray, z: np.ndarray, highpass_n: float) -> np.ndarray:
    """Checked, uniform, grade-free heights of a profile read from ``path``."""
    if x.size < 4:
        raise ValueError(f"{path}: {x.size} samples, at least 4 needed")
    bad = ~(np.isfinite(x) & np.isfinite(z))
    if bad.any():
        raise ValueError(f"{path}: non-finite value (NaN or inf) at sample {int(np.argmax(bad))}")
    step = np.diff(x)
    if np.any(step <= 0.0):
        at = int(np.argmax(step <= 0.0))
        raise ValueError(f"{path}: distance not strictly increasing at sample {at + 1} "
                         f"({x[at]:g} m then {x[at + 1]:g} m)")  # fmt: skip
    z, dx = road_resample.uniform(x - x[0], z)
    if not SPACING_M[0] <= dx <= SPACING_M[1]:
        raise ValueError(f"{path}: median spacing {dx:g} m is outside {SPACING_M} m: is the "
                         "distance in metres?")  # fmt: skip
    if highpass_n < 0.0:
        raise ValueError(f"highpass_n must be >= 0, got {highpass_n}")
    if highpass_n > 0.0:
        z = road_resample.highpass(z, dx, highpass_n)
    else:
        t = np.arange(z.size) * dx
        z = z - np.polyval(np.polyfit(t, z, 1), t)
    if np.max(np.abs(z)) > MAX_HEIGHT_M:
        raise ValueError(f"{path}: heights up to {np.max(np.abs(z)):.3g} m after grade removal "
                         f"(over {MAX_HEIGHT_M} m): is elevation_m in metres?")  # fmt: skip
    return z


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def options_of(spec: dict[str, Any]) -> dict[str, Any]:
    """The :func:`read_profile` keywords of a Profile spec that names a ``path``."""
    keys = ("lateral_offset_m", "highpass_n", "end", "max_frequency_hz", "sha256")
    return {k: spec[k] for k in keys if k in spec}
