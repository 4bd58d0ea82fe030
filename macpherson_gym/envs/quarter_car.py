"""``macpherson_gym/QuarterCar-v0``: the classic linear 2-DOF quarter car with a force actuator."""

from __future__ import annotations

from .defaults import QUARTER_CAR_WEIGHTS
from .suspension_env import SuspensionEnv

__all__ = ["QuarterCarEnv", "QUARTER_CAR_WEIGHTS"]


class QuarterCarEnv(SuspensionEnv):
    """Active suspension of the linear 2-DOF quarter car on random roads and discrete events.

    ## Description
    A body (sprung mass ``ms``) and a wheel (``mu``) joined by a spring ``ks``, a damper ``cs``
    and a force actuator; the wheel rides on a unilateral tyre spring ``kt`` (damper ``ct``) over
    a road profile at a fixed or sampled speed. Bump stops (stiff springs past ±0.1 m of travel)
    bound the travel. Presets: ``"swift"`` (default; ms 422 kg, mu 87.5 kg, ks 28 kN/m,
    cs 2 kN s/m, kt 190 kN/m) and ``"benchmark"`` (300 kg, 60 kg, 16 kN/m, 1 kN s/m, 190 kN/m).
    The actuator force is ``action * force_limit_n`` through a first-order lag (and an optional
    delay). Physics: :mod:`macpherson_gym.models.quarter_car`, integrated by RK4
    (:mod:`macpherson_gym.sim`). Sign conventions: z up; travel positive in jounce; actuator
    force positive in extension; tyre deflection positive in compression; displacements from
    the static equilibrium on a flat road.

    ## Action Space
    ``Box(-1, 1, (1,), float32)``: the force command as a fraction of ``force_limit_n``
    (default 3000 N). Out-of-range actions are clipped to [-1, 1]; NaN or inf raises
    ``ValueError``.

    ## Observation Space
    ``Box(-inf, inf, (n,), float32)``. With ``observation="state"`` (default):

    | Num | Observation                                  | Unit  | Scale (divided by)      |
    |-----|----------------------------------------------|-------|-------------------------|
    | 0   | suspension travel (jounce +)                 | m     | travel limit (0.1 m)    |
    | 1   | body vertical velocity                       | m/s   | 1 m/s                   |
    | 2   | wheel vertical velocity                      | m/s   | 1 m/s                   |
    | 3   | dynamic tyre deflection (compression +)      | m     | static tyre deflection  |
    | 4   | actuator force (extension +)                 | N     | force limit             |

    With ``observation="sensors"``: body acceleration [m/s^2] / 1, suspension travel / travel
    limit, travel rate [m/s] / 1, each plus Gaussian noise of std ``sensor_noise`` (in scaled
    units). Then, with a delay of ``d`` steps, the ``d`` buffered actions (oldest first); then,
    with ``preview=K``, the road heights ``s, 2s, ..., Ks`` control steps of travel ahead of
    the tyre (``s = preview_spacing``, default 1: spacing ``speed * dt``) relative to the height
    under the tyre, divided by 0.05 m (names ``preview_<n>``, ``n`` steps ahead); or, with
    ``preview_signal="velocity"``, the road's mean vertical velocity over each of those K
    segments (their height difference over ``s * dt``) divided by 1 m/s (names
    ``preview_velocity_<m>_<n>``, the segment from ``m`` to ``n`` steps ahead): on ISO 8608
    roads these are white and equally spread.

    Sensor options (``observation="sensors"``; :mod:`macpherson_gym.envs.sensors`):
    ``sensor_channels`` chooses the sensors, from body acceleration, suspension travel, travel
    rate and a wheel accelerometer (``wheel_acc_mps2`` / 10 m/s^2); ``sensor_std`` gives each
    one's noise as the std of a sample in its physical unit; with ``sensor_latency=L`` the
    observation is the measurement of ``L`` control steps ago; with ``frame_stack=k > 1`` it
    holds the last ``k`` measurements (newest first, ``<name>_<j>``) and the last ``k``
    actions (``last_action_<j>``). No single observation then holds the state: a policy must
    carry memory. ``lqg`` carries a state estimate (the linear model's states) and the ``L``
    actions since its newest measurement; its filter forgets in ~0.3 s (the optimal filter of
    the linear model ~60 s: the car's absolute vertical velocity is seen only through the
    tyre). A window of ``k`` frames is a finite-memory stand-in (the track's 10 frames span
    0.1 s). The ``...Sensors-v1`` ids are the
    sensors track (:data:`macpherson_gym.versions.TRACK_OPTIONS`); ``agents.make("lqg", env)``
    is its reference.

    ## Rewards
    Reward = -(sum of weighted terms), each in ``info["reward_terms"]`` (as negative
    contributions that sum to the reward):

    | Term        | Quantity squared                                    | Default weight |
    |-------------|-----------------------------------------------------|----------------|
    | comfort     | body acceleration / (1 m/s^2)                       | 1.0            |
    | handling    | dynamic tyre load / static tyre load                | 40.0           |
    | camber      | camber change / 1 deg (always 0: no camber here)    | 0.0            |
    | travel      | suspension travel / travel limit                    | 14.0           |
    | effort      | action (force command / force limit)                | 0.896          |
    | bump_stop   | bump-stop penetration / 0.01 m                      | 0.896          |
    | contact_loss| 1 while the tyre is off the road                    | 0.0            |
    | failure     | 1 on a diverging step (paid once)                   | 100            |

    Default weights (:data:`QUARTER_CAR_WEIGHTS`) are calibrated on the default road
    distribution with the passive car: the mean handling term equals the mean comfort term, the
    travel term is a tenth of it, a command of RMS 0.1 costs 1 % of it and a 1 cm bump-stop
    penetration as much as it. Output of
    ``python -m benchmarks.calibrate_rewards --env macpherson_gym/QuarterCar-v0`` (100 episodes,
    seeds 0-99): mean raw comfort 0.896 (body acceleration RMS 0.95 m/s^2), handling 0.0224
    (tyre-load ratio RMS 0.15), travel 0.00640 (travel RMS 6.4 mm), no bump-stop contact.

    The cost of an episode is the mean over its steps of ``-reward``.

    ## Starting State
    The static equilibrium on the road's starting height (the road is shifted to start at
    zero), at rest, with zero actuator force. Episode randomness is the road (and the speed if a
    range is given), drawn from the env's ``np_random`` at reset.

    ## Episode End
    - Truncation: after ``duration_s`` (default 10 s = 1000 steps), or at the end of a finite
      road (``Profile``).
    - Termination: only on a failure (non-finite state, or travel beyond 3 travel limits),
      which sets ``info["failure"]`` to the reason and returns the last finite observation.

    ## Info
    ``body_disp_m``, ``body_acc_mps2`` (inertial, gravity excluded, at the end of the step with
    the force acting then), ``wheel_disp_m``, ``suspension_travel_m``, ``tyre_force_n`` (total,
    unilateral), ``dynamic_tyre_load_n`` (``kt`` x deflection change, the spring part),
    ``actuator_force_n``, ``road_height_m``, ``tyre_airborne`` (1 while the tyre is off the road,
    else 0), ``reward_terms``; at reset also ``road`` (the
    episode's concrete road) and ``speed_mps``.

    ## Arguments
    ``gym.make("macpherson_gym/QuarterCar-v0", **options)``, keyword options only (unknown
    options raise ``ValueError``), checked together when the env is made; they make its
    ``env.unwrapped.config`` (:class:`~macpherson_gym.envs.config.EnvConfig`), the whole
    configuration as a frozen value (``to_dict``/``from_dict``):

    | Option             | Default             | Meaning                                         |
    |--------------------|---------------------|-------------------------------------------------|
    | ``preset``         | ``"swift"``         | parameter preset: ``"swift"`` or ``"benchmark"``|
    | ``params``         | None                | ``QuarterCarParams``, instead of ``preset``     |
    | ``road``           | ``Mix()``           | a road, or a spec dict (``road_spec``)          |
    | ``speed``          | ``(10, 30)``        | m/s, or a (low, high) range drawn per episode   |
    | ``dt``             | 0.01                | control period [s]                              |
    | ``substeps``       | 4                   | RK4 substeps per control period                 |
    | ``duration_s``     | 10                  | episode length [s]                              |
    | ``actuator``       | ``ActuatorConfig()``| config, dict of its fields, or ``"semi_active"``|
    | ``observation``    | ``"state"``         | ``"state"`` or ``"sensors"``                    |
    | ``preview``        | 0                   | road heights observed ahead [control steps]     |
    | ``preview_signal`` | ``"height"``        | ``"height"`` or ``"velocity"`` (see above)      |
    | ``preview_spacing``| 1                   | control steps between preview points            |
    | ``sensor_noise``   | 0                   | sensor noise std (scaled units), ``"sensors"``  |
    | ``sensor_channels``| None                | sensors (``"sensors"``); None: the three above  |
    | ``sensor_std``     | None                | ``{channel: std}``, physical units, per sample  |
    | ``sensor_latency`` | 0                   | measurement latency [control steps]             |
    | ``frame_stack``    | 1                   | last k measurements and actions observed        |
    | ``reward_weights`` | None                | ``RewardWeights`` or a dict of overrides        |
    | ``randomize``      | None                | ``{"ms": (0.9, 1.3), ...}``: per-episode factors|
    | ``render_mode``    | None                | ``"rgb_array"`` (front view) or ``"human"``     |
    | ``info_loads``     | False               | McPherson-v0 only: component loads in ``info``  |
    | ``tyre_load``      | the version's       | ``"spring"`` (v0) or ``"contact"`` (v1): below  |
    | ``env_version``    | 0                   | 0 or 1: the version's defaults (``-v1`` ids: 1) |
    | ``action_scale``   | 1                   | env action = scale x action (float32), clipped  |
    | ``reward_normalization`` | ``"none"``    | ``"passive"``: reward / passive car's cost      |
    | ``passive_cost_floor`` | 0.01            | floor of that divisor [cost per step]           |
    | ``config``         | None                | an ``EnvConfig``, instead of all the others     |

    Classes: :class:`~macpherson_gym.models.quarter_car.QuarterCarParams`,
    :class:`~macpherson_gym.actuator.ActuatorConfig`, :mod:`~macpherson_gym.road_spec`.
    ``reset(options={"road": ..., "speed": ...})`` overrides road and speed for one episode.
    ``get_state()``/``set_state()`` copy and restore the simulation state; ``linear_model()``
    publishes the linearisation of exactly what is simulated, of the nominal car
    (``linear_model(episode=True)``: of the episode's car, whose drawn parameters
    ``episode_params`` gives, never the observation).

    Training options: ``action_scale``, ``reward_normalization`` (with ``road`` and ``speed``)
    do in the env what the wrappers :class:`~macpherson_gym.wrappers.ActionScale`,
    :class:`~macpherson_gym.wrappers.PassiveRelativeReward` (and ``RoadDistribution``) do
    around it, bit for bit, so the native vector env trains on a training distribution:
    ``"passive"`` divides every reward (a failure's too; not ``reward_terms``) by the passive
    car's mean cost on the same episode (zero command, same road, speed and car), computed at
    reset by the compiled passive pass (:mod:`~macpherson_gym.envs.passive_kernel`), at least
    ``passive_cost_floor``, and reported as ``info["passive_cost"]``.

    ``tyre_load``: ``"spring"`` makes ``dynamic_tyre_load_n`` the tyre spring's change,
    ``kt`` x deflection change, which goes on below minus the static load while the tyre is off
    the road; ``"contact"`` makes it the vertical force the tyre carries minus the static load
    (never below minus the static load: an airborne tyre carries none), and the linear model's
    handling row the tyre force's linear part (spring and damper).

    ## Version History
    - v0: initial release.
    - v1 (``macpherson_gym/QuarterCar-v1``, ``env_version=1``): roads of ISO classes A-D at
      fast FFT lengths with events of five kinds drawn per episode (bumps, potholes, steps up
      and down, round-top humps), ``tyre_load="contact"``, the ``contact_loss`` term, weights
      recalibrated (:data:`~macpherson_gym.envs.defaults.QUARTER_CAR_V1_WEIGHTS`); what and why:
      :mod:`macpherson_gym.versions`. v0 is unchanged (its infos gained ``tyre_airborne`` and
      the ``contact_loss`` term, always 0).
    """

    model_name = "quarter_car"  # its defaults: .defaults.ENV_MODELS
