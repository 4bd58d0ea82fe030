"""The McPherson quarter car rebuilt in MuJoCo, from the same hardpoints and parameters.

MuJoCo model (world X longitudinal, Y lateral outboard, Z up, as in ``mcpherson-model.md``):

* ``chassis``: a body on a vertical slide joint (``heave``), mass ``ms``; sites Q and M.
* ``wheel``: the wheel assembly, child of the chassis, mass ``mu`` and inertia ``Iu`` about X at
  the wheel centre C. Its two joints *are* the strut: a hinge about X at the top mount M (the
  tube's pivot), then a slide along the strut axis (the rod in the tube). MuJoCo applies them in
  that order, so the slide axis turns with the hinge. The spring, damper and preload act on the
  slide (``springref`` in joint coordinates: the preload over ``ks``), the actuator too.
* ``arm``: the massless control arm is a spatial tendon Q-P held at its design length by a
  tendon equality constraint, the only constraint of the loop (no massless body with degrees of
  freedom of its own, which would make the solver ill-conditioned).
* the tyre (unilateral vertical and lateral spring-dampers at the contact point T, over the
  prescribed road) and the bump stops are generalised forces ``J^T f`` added in an
  ``mjcb_passive`` callback, so MuJoCo evaluates them at every RK4 stage, at the stage's time.

MuJoCo's constraints are soft: the arm tendon stretches under load by an amount set by
``solref``/``solimp``. :data:`TIGHT` (``solref`` = twice the time step, ``solimp`` 0.9999) keeps
that stretch to micrometres; :data:`MUJOCO_DEFAULTS` is MuJoCo's default softness, for showing
what it costs. Every sample reports the stretch as ``constraint_violation_m``.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import mujoco
import numpy as np

from macpherson_gym.models.mcpherson import McPhersonParams
from macpherson_gym.models.mcpherson_kinematics import STRUT_LOWER_POINT_FRACTION
from macpherson_gym.models.mcpherson_loads import LOAD_NAMES

__all__ = ["SolverSettings", "TIGHT", "MUJOCO_DEFAULTS", "build_mjcf", "MuJoCoCar", "RoadFunction"]

RoadFunction = Callable[[float], tuple[float, float]]  # t [s] -> (z_r [m], dz_r/dt [m/s])


@dataclass(frozen=True)
class SolverSettings:
    """Integration and constraint-softness settings of the MuJoCo model."""

    timestep_s: float = 0.0005  # [s] MuJoCo time step
    integrator: str = "RK4"  # MuJoCo integrator name
    solref: tuple[float, float] | None = None  # (time constant [s], damping ratio); None: 2 dt, 1
    solimp: tuple[float, ...] = (0.9999, 0.9999, 0.001, 0.5, 2.0)  # impedance (d0, dw, width...)

    @property
    def solref_used(self) -> tuple[float, float]:
        """``solref`` with the default (twice the time step, critically damped) filled in."""
        return self.solref if self.solref is not None else (2.0 * self.timestep_s, 1.0)

    def describe(self) -> str:
        """One line for reports."""
        ref, imp = self.solref_used, ", ".join(f"{v:g}" for v in self.solimp)
        return (
            f"{self.integrator}, timestep {self.timestep_s * 1e3:g} ms, "
            f"solref ({ref[0] * 1e3:g} ms, {ref[1]:g}), solimp ({imp})"
        )


TIGHT = SolverSettings()
MUJOCO_DEFAULTS = SolverSettings(solref=(0.02, 1.0), solimp=(0.9, 0.95, 0.001, 0.5, 2.0))


def _v(*values: float) -> str:
    return " ".join(f"{float(v):.17g}" for v in values)


def build_mjcf(params: McPhersonParams, settings: SolverSettings, kinematic: bool = False) -> str:
    """MJCF text of the quarter car at its design pose (``qpos0`` = design, all joints 0).

    ``kinematic=True`` builds the kinematic rig: chassis fixed, no gravity, spring or damper.
    """
    p, lk = params, params.linkage
    heave = "" if kinematic else '<joint name="heave" type="slide" axis="0 0 1"/>'
    gravity = "0 0 0" if kinematic else "0 0 -9.81"
    spring = f'stiffness="{_v(p.ks)}" springref="{_v(p.strut_preload_n / p.ks)}"'
    spring = "" if kinematic else f'{spring} damping="{_v(p.cs)}"'
    n_y = p.p_y + STRUT_LOWER_POINT_FRACTION * (p.m_y - p.p_y)
    n_z = p.p_z + STRUT_LOWER_POINT_FRACTION * (p.m_z - p.p_z)
    ref, imp = settings.solref_used, settings.solimp
    return f"""
<mujoco model="mcpherson_quarter_car">
  <option timestep="{_v(settings.timestep_s)}" integrator="{settings.integrator}"
          gravity="{gravity}"><flag contact="disable"/></option>
  <worldbody>
    <body name="chassis">
      {heave}
      <inertial pos="0 0 0" mass="{_v(p.ms)}" diaginertia="1 1 1"/>
      <site name="Q" pos="0 {_v(p.q_y, p.q_z)}"/>
      <site name="M" pos="0 {_v(p.m_y, p.m_z)}"/>
      <body name="wheel" pos="0 {_v(p.c_y, p.c_z)}">
        <inertial pos="0 0 0" mass="{_v(p.mu)}" diaginertia="{_v(p.Iu)} 1 1"/>
        <joint name="strut_pivot" type="hinge" axis="1 0 0"
               pos="0 {_v(p.m_y - p.c_y, p.m_z - p.c_z)}"/>
        <joint name="strut_slide" type="slide" axis="0 {_v(lk.axis0_y, lk.axis0_z)}" {spring}/>
        <site name="P" pos="0 {_v(p.p_y - p.c_y, p.p_z - p.c_z)}"/>
        <site name="N" pos="0 {_v(n_y - p.c_y, n_z - p.c_z)}"/>
        <site name="T" pos="0 0 {_v(-p.wheel_radius)}"/>
      </body>
    </body>
  </worldbody>
  <tendon><spatial name="arm"><site site="Q"/><site site="P"/></spatial></tendon>
  <equality><tendon name="arm_length" tendon1="arm" solref="{_v(*ref)}" solimp="{_v(*imp)}"/>
  </equality>
  <actuator><motor name="strut_force" joint="strut_slide" gear="1"/></actuator>
</mujoco>"""


class MuJoCoCar:
    """A compiled MuJoCo quarter car with its tyre/bump-stop callback and output extraction.

    Parameters
    ----------
    params : McPhersonParams
        Scalar parameters (e.g. the ``hurel2013`` preset).
    settings : SolverSettings
    kinematic : bool
        Build the kinematic rig (see :func:`build_mjcf`) instead of the dynamic car.
    """

    def __init__(
        self, params: McPhersonParams, settings: SolverSettings = TIGHT, kinematic: bool = False
    ) -> None:
        self.params, self.settings, self.kinematic = params, settings, kinematic
        mujoco.set_mjcb_passive(None)  # callbacks are global: never compile under another's
        self.model = mujoco.MjModel.from_xml_string(build_mjcf(params, settings, kinematic))
        self.data = mujoco.MjData(self.model)
        m = self.model
        self._sites = {name: m.site(name).id for name in "QMPNT"}
        self._wheel = m.body("wheel").id
        self._slide = m.joint("strut_slide").id
        self._heave_dof = None if kinematic else int(m.jnt_dofadr[m.joint("heave").id])
        self._jac = np.zeros((3, m.nv))
        self._jac_c = np.zeros((3, m.nv))
        self.road: RoadFunction = lambda t: (0.0, 0.0)
        self.driver: tuple[float, float, float] | None = None  # (target z_C [m], k, c)
        self.forces = {"tyre": np.zeros(3), "bump_wheel": np.zeros(3)}  # last callback [N]
        mujoco.mj_forward(m, self.data)
        self._design = {k: self.data.site_xpos[i].copy() for k, i in self._sites.items()}
        self._c0 = self.data.xipos[self._wheel].copy()
        self._strut0 = np.linalg.norm(self._design["M"] - self._design["N"])

    @property
    def design_wheel_centre(self) -> np.ndarray:
        """World position of the wheel centre C at the design pose [m], shape (3,)."""
        return self._c0.copy()

    # ------------------------------------------------------------------ forces
    def _passive(self, m: mujoco.MjModel, d: mujoco.MjData) -> None:
        """Tyre, bump stop (or the kinematic driver) as generalised forces, at every stage."""
        p = self.params
        mujoco.mj_jacBodyCom(m, d, self._jac_c, None, self._wheel)
        c_pos, c_vel = d.xipos[self._wheel], self._jac_c @ d.qvel
        if self.driver is not None:
            target, k, c = self.driver
            d.qfrc_passive[:] += self._jac_c[2] * (-k * (c_pos[2] - target) - c * c_vel[2])
            return
        mujoco.mj_jacSite(m, d, self._jac, None, self._sites["T"])
        t_pos, t_vel = d.site_xpos[self._sites["T"]], self._jac @ d.qvel
        z_r, zd_r = self.road(d.time)
        penetration = self._design["T"][2] + p.static_tyre_deflection_m + z_r - t_pos[2]
        tyre = np.zeros(3)
        if penetration > 0.0:
            tyre[2] = max(p.kt * penetration + p.ct * (zd_r - t_vel[2]), 0.0)
            tyre[1] = -p.kl * (t_pos[1] - self._design["T"][1]) - p.cl * t_vel[1]
        z_s = d.qpos[self._heave_dof]
        travel = c_pos[2] - z_s - self._c0[2]
        over = max(travel - p.travel_limit_m, 0.0) + min(travel + p.travel_limit_m, 0.0)
        bump = np.array([0.0, 0.0, -p.bump_stop_stiffness * over])  # on the wheel, at C
        d.qfrc_passive[:] += self._jac.T @ tyre + self._jac_c.T @ bump
        d.qfrc_passive[self._heave_dof] -= bump[2]  # reaction on the chassis
        self.forces = {"tyre": tyre, "bump_wheel": bump}

    @contextlib.contextmanager
    def installed(self) -> Iterator[None]:
        """Install this car's ``mjcb_passive`` callback (global in MuJoCo) for a block."""
        mujoco.set_mjcb_passive(self._passive)
        try:
            yield
        finally:
            mujoco.set_mjcb_passive(None)

    # ------------------------------------------------------------------ outputs
    def sample(self) -> dict[str, float]:
        """Outputs at the current state (recomputes kinematics, accelerations and loads).

        After ``mj_step`` MuJoCo's derived quantities belong to the previous state, so this calls
        ``mj_forward`` (with the callback installed by the caller) and ``mj_rnePostConstraint``.
        """
        m, d, p = self.model, self.data, self.params
        mujoco.mj_forward(m, d)
        mujoco.mj_rnePostConstraint(m, d)
        s = {k: d.site_xpos[i].copy() for k, i in self._sites.items()}
        c_pos = d.xipos[self._wheel]
        z_s = 0.0 if self.kinematic else float(d.qpos[self._heave_dof])
        rot = d.xmat[self._wheel].reshape(3, 3)
        strut = float(np.linalg.norm(s["M"] - s["N"]))
        penetration = self._design["T"][2] + p.static_tyre_deflection_m + self.road(d.time)[0]
        tyre_deflection = penetration - s["T"][2] - p.static_tyre_deflection_m
        out = {
            "time_s": float(d.time),
            "body_disp_m": z_s,
            "body_acc_mps2": 0.0 if self.kinematic else float(d.qacc[self._heave_dof]),
            "wheel_disp_m": float(c_pos[2] - self._c0[2]),
            "suspension_travel_m": float(c_pos[2] - z_s - self._c0[2]),
            "camber_deg": -float(np.degrees(np.arctan2(rot[2, 1], rot[1, 1]))),
            "track_change_m": float(s["T"][1] - self._design["T"][1]),
            "strut_length_change_m": strut - self._strut0,
            "tyre_force_n": float(self.forces["tyre"][2]),
            "dynamic_tyre_load_n": float(p.kt * tyre_deflection),
            "constraint_violation_m": float(d.ten_length[0] - m.tendon_length0[0]),
        }
        out.update(self._loads(s, strut))
        return out

    def _loads(self, s: dict[str, np.ndarray], strut: float) -> dict[str, float]:
        """Arm force from the constraint solver; strut action from MuJoCo's joint reactions.

        ``cfrc_int`` of the wheel body (MuJoCo's recursive Newton-Euler after the constraint
        solve) is everything the chassis passes to the wheel through the hinge and slide, plus
        the callback's forces (they enter as joint forces, not body forces): subtracting the
        tyre and bump-stop forces leaves the strut's action on the assembly.
        """
        m, d = self.model, self.data
        rows = np.flatnonzero(d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY)
        arm = -float(d.efc_force[rows].sum())
        origin = d.subtree_com[m.body_rootid[self._wheel]]
        torque, force = d.cfrc_int[self._wheel, :3], d.cfrc_int[self._wheel, 3:]
        tyre, bump = self.forces["tyre"], self.forces["bump_wheel"]
        force = force - tyre - bump
        torque = (
            torque - np.cross(s["T"] - origin, tyre) - np.cross(d.xipos[self._wheel] - origin, bump)
        )
        axis = d.xaxis[self._slide]
        normal = np.array([0.0, -axis[2], axis[1]])
        moment_n = torque[0] + np.cross(origin - s["N"], force)[0]
        moment_m = torque[0] + np.cross(origin - s["M"], force)[0]
        values = (arm, float(force @ axis), float(force @ normal), float(moment_n))
        return dict(zip(LOAD_NAMES, values, strict=True)) | {"strut_moment_about_m_nm": moment_m}

    # ------------------------------------------------------------------ runs
    def run(self, duration_s: float, sample_dt: float) -> dict[str, np.ndarray]:
        """Step from the current state, sampling every ``sample_dt`` [s] (a multiple of dt)."""
        n_sub = int(round(sample_dt / self.settings.timestep_s))
        if abs(n_sub * self.settings.timestep_s - sample_dt) > 1e-12 or n_sub < 1:
            raise ValueError("sample_dt must be a whole number of MuJoCo time steps")
        rows = []
        with self.installed():
            for _ in range(int(round(duration_s / sample_dt))):
                for _ in range(n_sub):
                    mujoco.mj_step(self.model, self.data)
                rows.append(self.sample())
        return {k: np.array([r[k] for r in rows]) for k in rows[0]}

    def reset(self) -> None:
        """Back to the design pose at rest, time 0."""
        mujoco.mj_resetData(self.model, self.data)
