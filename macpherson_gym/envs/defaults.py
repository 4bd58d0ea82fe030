"""Each model's env defaults per env version: preset, road, tyre load and reward weights.

:data:`ENV_MODELS` maps the ``model`` name of an :class:`~.config.EnvConfig` to its
:class:`ModelEntry`, :data:`VERSION_DEFAULTS` the ``env_version`` to the road and tyre load of
that version (what changed in v1: :mod:`macpherson_gym.versions`); the env classes and the
config read the defaults only from here.
"""

from __future__ import annotations

from typing import Any, NamedTuple

from ..models import mcpherson, quarter_car
from ..models.contract import SuspensionModel
from ..rewards import RewardWeights
from ..roads import Mix

__all__ = [
    "ModelEntry",
    "ENV_MODELS",
    "VERSION_DEFAULTS",
    "MCPHERSON_WEIGHTS",
    "QUARTER_CAR_WEIGHTS",
    "MCPHERSON_V1_WEIGHTS",
    "QUARTER_CAR_V1_WEIGHTS",
]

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

#: Default reward weights of McPherson-v1, the output of
#: ``python -m benchmarks.calibrate_rewards --env macpherson_gym/McPherson-v1`` (100 episodes,
#: seeds 0-99: mean raw comfort 1.66, handling 0.0421, camber 0.284, travel 0.0220, no
#: bump-stop contact, off the road 0.106 % of the time).
MCPHERSON_V1_WEIGHTS = RewardWeights(
    comfort=1.0,
    handling=39.5,
    camber=0.586,
    travel=7.55,
    effort=1.66,
    bump_stop=1.66,
    contact_loss=39.5,
)

#: Default reward weights of QuarterCar-v1, the output of
#: ``python -m benchmarks.calibrate_rewards --env macpherson_gym/QuarterCar-v1`` (100 episodes,
#: seeds 0-99: mean raw comfort 2.55, handling 0.0561, travel 0.0193, no bump-stop contact, off
#: the road 0.237 % of the time).
QUARTER_CAR_V1_WEIGHTS = RewardWeights(
    comfort=1.0,
    handling=45.4,
    camber=0.0,
    travel=13.2,
    effort=2.55,
    bump_stop=2.55,
    contact_loss=45.4,
)


class ModelEntry(NamedTuple):
    """What an env needs to know of a model beyond the model contract."""

    module: SuspensionModel  # the model (models.contract)
    default_preset: str  # the parameters when neither preset nor params is given
    default_weights: RewardWeights  # the v0 reward weights when none are given
    has_camber: bool  # the wheel cambers (a camber observation channel and reward term)
    info_extra: tuple[str, ...]  # info keys beyond config.INFO_KEYS
    #: the reward weights of later env versions (``{version: weights}``; v0: default_weights)
    version_weights: dict[int, RewardWeights] = {}

    def weights(self, env_version: int) -> RewardWeights:
        """The default reward weights of ``env_version``."""
        return self.version_weights.get(env_version, self.default_weights)


#: The models an env config may name. A new model adds one entry (tests add theirs).
ENV_MODELS: dict[str, ModelEntry] = {
    "quarter_car": ModelEntry(
        quarter_car, "swift", QUARTER_CAR_WEIGHTS, False, (), {1: QUARTER_CAR_V1_WEIGHTS}
    ),
    "mcpherson": ModelEntry(
        mcpherson,
        "ride",
        MCPHERSON_WEIGHTS,
        True,
        ("camber_deg", "track_change_m"),
        {1: MCPHERSON_V1_WEIGHTS},
    ),
}

#: Each env version's default road and tyre load (``EnvConfig.env_version``).
VERSION_DEFAULTS: dict[int, dict[str, Any]] = {
    0: {"road": Mix(), "tyre_load": "spring"},
    1: {
        "road": Mix(
            classes=("A", "B", "C", "D"),
            event_kinds=("bump", "pothole", "step_up", "step_down", "hump"),
            fft_size="fast",
        ),
        "tyre_load": "contact",
    },
}
