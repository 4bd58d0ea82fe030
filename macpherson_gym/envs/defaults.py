"""Each model's env defaults: its default preset and reward weights, and what it reports.

:data:`ENV_MODELS` maps the ``model`` name of an :class:`~.config.EnvConfig` to its
:class:`ModelEntry`; the env classes and the config read the defaults only from here.
"""

from __future__ import annotations

from typing import NamedTuple

from ..models import mcpherson, quarter_car
from ..models.contract import SuspensionModel
from ..rewards import RewardWeights

__all__ = ["ModelEntry", "ENV_MODELS", "MCPHERSON_WEIGHTS", "QUARTER_CAR_WEIGHTS"]

#: Default reward weights of McPherson-v0, the output of
#: ``python -m benchmarks.calibrate_rewards --env macpherson_gym/McPherson-v0``.
MCPHERSON_WEIGHTS = RewardWeights(
    comfort=1.0, handling=34.8, camber=0.607, travel=7.95, effort=0.577, bump_stop=0.577
)

#: Default reward weights of QuarterCar-v0, the output of
#: ``python -m benchmarks.calibrate_rewards --env macpherson_gym/QuarterCar-v0``.
QUARTER_CAR_WEIGHTS = RewardWeights(
    comfort=1.0, handling=40.0, camber=0.0, travel=14.0, effort=0.896, bump_stop=0.896
)


class ModelEntry(NamedTuple):
    """What an env needs to know of a model beyond the model contract."""

    module: SuspensionModel  # the model (models.contract)
    default_preset: str  # the parameters when neither preset nor params is given
    default_weights: RewardWeights  # the reward weights when none are given
    has_camber: bool  # the wheel cambers (a camber observation channel and reward term)
    info_extra: tuple[str, ...]  # info keys beyond suspension_env.INFO_KEYS


#: The models an env config may name. A new model adds one entry (tests add theirs).
ENV_MODELS: dict[str, ModelEntry] = {
    "quarter_car": ModelEntry(quarter_car, "swift", QUARTER_CAR_WEIGHTS, False, ()),
    "mcpherson": ModelEntry(
        mcpherson, "ride", MCPHERSON_WEIGHTS, True, ("camber_deg", "track_change_m")
    ),
}
