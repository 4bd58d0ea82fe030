"""The envs' documented reward, written here so that a wrong weight or scale in the package fails
the tests that use it (not imported from ``macpherson_gym``).

Sources: the Rewards tables of the env docstrings (``envs/mcpherson.py``,
``envs/quarter_car.py``) and their Description (masses of the default presets, the ±0.1 m bump
stops).
"""

import numpy as np

MCPHERSON, QUARTER_CAR = "macpherson_gym/McPherson-v0", "macpherson_gym/QuarterCar-v0"
#: Default weights (comfort, handling, camber, travel, effort, bump_stop, contact_loss) of the
#: tables
WEIGHTS = {
    MCPHERSON: {"comfort": 1.0, "handling": 34.8, "camber": 0.607, "travel": 7.95,
                "effort": 0.577, "bump_stop": 0.577, "contact_loss": 0.0},
    QUARTER_CAR: {"comfort": 1.0, "handling": 40.0, "camber": 0.0, "travel": 14.0,
                  "effort": 0.896, "bump_stop": 0.896, "contact_loss": 0.0},
}  # fmt: skip
#: ms, mu [kg] of the default presets ("ride": 453 and 71 kg; "swift": 422 and 87.5 kg)
MASSES_KG = {MCPHERSON: (453.0, 71.0), QUARTER_CAR: (422.0, 87.5)}
GRAVITY = 9.81  # [m/s^2] the models' gravity (mcpherson-model.md), not the standard 9.80665
TRAVEL_LIMIT_M = 0.1  # the bump stops act past +-0.1 m of travel
BUMP_STOP_SCALE_M = 0.01  # the bump_stop row: "bump-stop penetration / 0.01 m"


def static_tyre_load_n(env_id):
    """The handling term's scale: the quarter car's weight (ms + mu) g [N]."""
    ms, mu = MASSES_KG[env_id]
    return (ms + mu) * GRAVITY


def raw_quantities(env_id, out):
    """Each term's squared dimensionless quantity (unweighted, >= 0) per step, from the physical
    signals a rollout records (``evaluation.rollout``)."""
    travel = out["suspension_travel_m"]
    # signed travel past either stop, from the travel itself (the info has no penetration)
    penetration = np.maximum(travel - TRAVEL_LIMIT_M, 0) - np.maximum(-travel - TRAVEL_LIMIT_M, 0)
    camber = out.get("camber_deg", np.zeros_like(travel))  # the quarter car has none
    return {
        "comfort": (out["body_acc_mps2"] / 1.0) ** 2,
        "handling": (out["dynamic_tyre_load_n"] / static_tyre_load_n(env_id)) ** 2,
        "camber": (camber / 1.0) ** 2,
        "travel": (travel / TRAVEL_LIMIT_M) ** 2,
        "effort": out["action"] ** 2,
        "bump_stop": (penetration / BUMP_STOP_SCALE_M) ** 2,
        "contact_loss": (out["tyre_force_n"] <= 0.0).astype(float),  # 1 off the road
    }


def expected_terms(env_id, out):
    """The reward terms as the infos give them (negative): ``-weight * quantity``."""
    weights = WEIGHTS[env_id]
    return {name: -weights[name] * q for name, q in raw_quantities(env_id, out).items()}
