"""Roads from plain data (JSON, YAML): ``{"type": "Mix", "classes": ["A", "B", "C", "D"]}``.

A spec is a dict with ``type``, the name of a road class of :mod:`macpherson_gym.roads`, and
that class's fields as keys (lists become tuples; ``Sum``'s ``parts`` is a list of specs). The
envs accept a spec wherever they accept a road (``road=`` and ``reset(options={"road": ...})``),
so a training distribution can be given on the command line
(``--env-kwargs '{"road": {"type": "Mix", "classes": ["A", "B", "C", "D"]}}'``) or in YAML
(a :class:`~macpherson_gym.wrappers.RoadDistribution` ``env_wrapper`` entry).

Examples
--------
>>> road_from_spec({"type": "Mix", "classes": ["A", "D"], "event_height_m": [0.02, 0.1]})
Mix(classes=('A', 'D'), event_probability=0.3, event_height_m=(0.02, 0.1), event_length_m=(0.5, 2.0), length_m=inf)
>>> road_from_spec({"type": "Sum", "parts": [{"type": "ISO8608", "road_class": "B"},
...                                          {"type": "Bump", "height": 0.05, "length": 1.0}]})
... # doctest: +ELLIPSIS
Sum(parts=(ISO8608(road_class='B', ...), Bump(height=0.05, length=1.0, ...)))
"""  # noqa: E501

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from . import roads

__all__ = ["ROAD_TYPES", "road_from_spec"]

#: Road classes a spec may name.
ROAD_TYPES = (
    "ISO8608", "Bump", "Pothole", "Step", "Sine", "Chirp", "Profile", "Flat", "Mix", "Sum"
)  # fmt: skip


def road_from_spec(spec: Any, name: str = "road") -> roads.Road:
    """The road a spec describes; a road object is returned unchanged.

    Parameters
    ----------
    spec : Road or mapping
        A road, or ``{"type": <one of ROAD_TYPES>, <field>: <value>, ...}``.
    name : str
        How to call the value in error messages (e.g. ``"options['road']"``).

    Raises
    ------
    ValueError
        If ``spec`` is neither a road nor a valid spec: unknown ``type`` or field, or a field
        value the road class rejects (its message names the field and the allowed range).
    """
    if isinstance(spec, roads.Road):
        return spec
    if not isinstance(spec, Mapping):
        raise ValueError(
            f"{name} must be a road from macpherson_gym.roads or a spec dict "
            f"{{'type': one of {ROAD_TYPES}, ...}}, got {spec!r}"
        )
    kind = spec.get("type")
    if kind not in ROAD_TYPES:
        raise ValueError(f"{name}['type'] must be one of {ROAD_TYPES}, got {kind!r}")
    cls = getattr(roads, kind)
    fields = [f.name for f in dataclasses.fields(cls) if f.init]
    kwargs = {}
    for key, value in spec.items():
        if key == "type":
            continue
        if key not in fields:
            raise ValueError(f"{name}: {kind} has no field {key!r} (fields: {fields})")
        if kind == "Sum" and key == "parts":
            if not isinstance(value, (list, tuple)):
                raise ValueError(f"{name}['parts'] must be a list of road specs, got {value!r}")
            value = tuple(road_from_spec(p, f"{name}['parts'][{i}]") for i, p in enumerate(value))
        elif isinstance(value, list):
            value = tuple(value)
        kwargs[key] = value
    try:
        return cls(**kwargs)
    except TypeError as exc:  # a missing required field
        raise ValueError(f"{name}: {kind} {exc}") from exc
