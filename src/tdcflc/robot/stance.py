"""Stance states of the humanoid and what M-bar they admit (SPEC §1; docs/robot.md).

:func:`stance_states` gives three states: double support in the embrace posture and in a deeper
crouch (both settled 1 s under a joint PD), and left single support (kinematic: weight shifted
over the left foot, right foot lifted, left sole flat on the floor; contacts as found there).
:func:`mbar_report` evaluates, per state, the joints' mass-matrix diagonal and the largest
alpha for M-bar = alpha * diag(M) by three full-matrix checks (locked base, free base, and
MuJoCo's one-step response with joint friction off), plus rho for the paper's scalar M-bar = 1.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco
import numpy as np

from tdcflc.errors import ParameterError, check_positive
from tdcflc.robot.joints import JOINT_NAMES
from tdcflc.robot.model import (
    build_model,
    joint_dof_indices,
    joint_qpos_indices,
    key_qpos,
    qpos_index,
)
from tdcflc.robot.params import RobotParams

PD_KP_NM_PER_RAD = 20.0
PD_KD_NMS_PER_RAD = 0.5
SHIFT_ROLL_RAD = 0.30
"""Hip/ankle roll that puts the pelvis over the left foot (legs stay parallel)."""
LIFT_RAD = 0.25
"""Extra right hip/knee/ankle pitch (-a, +2a, -a) that lifts the right foot."""
CROUCH_KNEE_RAD = 1.0


@dataclass(frozen=True, kw_only=True)
class StanceState:
    name: str
    qpos: np.ndarray
    qvel: np.ndarray
    ncon: int


def _settle(model, qpos, seconds: float) -> mujoco.MjData:
    d = mujoco.MjData(model)
    d.qpos[:] = qpos
    qi, di = joint_qpos_indices(model), joint_dof_indices(model)
    q0 = qpos[qi].copy()
    for _ in range(round(seconds / model.opt.timestep)):
        d.ctrl[:] = PD_KP_NM_PER_RAD * (q0 - d.qpos[qi]) - PD_KD_NMS_PER_RAD * d.qvel[di]
        mujoco.mj_step(model, d)
    mujoco.mj_forward(model, d)
    return d


def _place_on_left_sole(model, qpos, penetration_m: float = 2e-4) -> np.ndarray:
    d = mujoco.MjData(model)
    d.qpos[:] = qpos
    mujoco.mj_kinematics(model, d)
    q = qpos.copy()
    q[2] -= d.site("l_sole").xpos[2] + penetration_m
    return q


def stance_states(model: mujoco.MjModel, *, settle_s: float = 1.0) -> list[StanceState]:
    """The three stance states (floating-base model built by :func:`build_model`).

    ``settle_s`` [s] (> 0) is how long the two double-support states settle under the PD.
    """
    if model.nq != 7 + len(JOINT_NAMES):
        raise ParameterError(
            f"stance_states needs the floating-base model (fixed_base=False): nq must be "
            f"{7 + len(JOINT_NAMES)}, got {model.nq}"
        )
    check_positive("settle_s", settle_s)
    out = []
    d = _settle(model, key_qpos(model, "embrace"), settle_s)
    out.append(
        StanceState(
            name="double support, embrace", qpos=d.qpos.copy(), qvel=d.qvel.copy(), ncon=d.ncon
        )
    )
    q = key_qpos(model, "embrace")
    for s in "lr":
        q[qpos_index(model, f"{s}_hip_pitch")] = -CROUCH_KNEE_RAD / 2
        q[qpos_index(model, f"{s}_knee_pitch")] = CROUCH_KNEE_RAD
        q[qpos_index(model, f"{s}_ankle_pitch")] = -CROUCH_KNEE_RAD / 2
    q = _place_on_left_sole(model, q, penetration_m=0.0)
    d = _settle(model, q, settle_s)
    out.append(
        StanceState(
            name=f"double support, crouch (knee {CROUCH_KNEE_RAD:g} rad)",
            qpos=d.qpos.copy(),
            qvel=d.qvel.copy(),
            ncon=d.ncon,
        )
    )
    q = key_qpos(model, "embrace")
    for s in "lr":
        q[qpos_index(model, f"{s}_hip_roll")] = -SHIFT_ROLL_RAD
        q[qpos_index(model, f"{s}_ankle_roll")] = SHIFT_ROLL_RAD
    q[qpos_index(model, "r_hip_pitch")] -= LIFT_RAD
    q[qpos_index(model, "r_knee_pitch")] += 2 * LIFT_RAD
    q[qpos_index(model, "r_ankle_pitch")] -= LIFT_RAD
    q = _place_on_left_sole(model, q)
    d = mujoco.MjData(model)
    d.qpos[:] = q
    mujoco.mj_forward(model, d)
    out.append(
        StanceState(name="single support, left", qpos=q, qvel=np.zeros(model.nv), ncon=d.ncon)
    )
    return out


@dataclass(frozen=True, kw_only=True)
class MbarRow:
    """Admissibility of M-bar = alpha diag(M) at one state for one armature."""

    state: str
    armature_kgm2: float
    ncon: int
    diag_kgm2: np.ndarray
    alpha_locked: float
    alpha_free: float
    alpha_response: float
    rho_mbar1_locked: float
    rho_mbar1_response: float
    scalar_mbar_max_kgm2: float
    """Largest scalar M-bar (same on every joint) admitted by the response check."""
    limiting_joints: tuple[str, ...]
    """The joints with the largest share of the limiting eigenvector (response check)."""


def mbar_report(armatures=(0.005, 0.02, 0.045), *, params: RobotParams | None = None):
    """One :class:`MbarRow` per (armature, stance state).

    ``armatures`` [kg m^2] (each > 0) replace ``params.armature_kgm2`` (default RobotParams());
    every other model parameter is kept.
    """
    from tdcflc.control.stability import (
        max_alpha,
        spectral_radius,
        spectral_radius_response,
    )
    from tdcflc.robot.inertia import (
        free_base_mass_samples,
        mass_matrix_samples,
        one_step_response,
    )

    if params is not None and not isinstance(params, RobotParams):
        raise ParameterError(f"params must be a RobotParams or None, got {type(params).__name__}")
    base = params or RobotParams()
    arms = tuple(armatures)
    if not arms:
        raise ParameterError("armatures must name at least one armature [kg m^2], got none")
    for a in arms:  # all checked before the first (slow) model is built
        check_positive("armatures [kg m^2]", a)
    rows = []
    for arm in arms:
        m = build_model(replace(base, armature_kgm2=float(arm)))
        for st in stance_states(m):
            M = mass_matrix_samples(m, st.qpos, JOINT_NAMES)[0]
            Mf = free_base_mass_samples(m, st.qpos, JOINT_NAMES)[0]
            A = one_step_response(m, st.qpos, st.qvel, JOINT_NAMES)
            D = np.diag(M).copy()
            mu, vec = np.linalg.eig(A @ np.diag(D))
            k = int(np.argmax(np.abs(mu)))
            share = np.abs(vec[:, k]) / np.max(np.abs(vec[:, k]))
            top = tuple(JOINT_NAMES[i] for i in np.argsort(-share)[:4] if share[i] > 0.3)
            rows.append(
                MbarRow(
                    state=st.name,
                    armature_kgm2=arm,
                    ncon=st.ncon,
                    diag_kgm2=D,
                    alpha_locked=max_alpha(M, D),
                    alpha_free=max_alpha(Mf, D),
                    alpha_response=max_alpha(A, D, kind="response"),
                    rho_mbar1_locked=float(spectral_radius(M, 1.0)),
                    rho_mbar1_response=float(spectral_radius_response(A, 1.0)),
                    scalar_mbar_max_kgm2=max_alpha(A, np.ones(len(D)), kind="response"),
                    limiting_joints=top,
                )
            )
    return rows


def mbar_markdown(rows) -> str:
    """The tables of docs/robot.md (diagonal per joint; alpha_max and rho per state)."""
    states = list(dict.fromkeys(r.state for r in rows))
    arms = list(dict.fromkeys(r.armature_kgm2 for r in rows))
    a0 = arms[0]
    by = {(r.armature_kgm2, r.state): r for r in rows}
    lines = [
        f"Mass-matrix diagonal M_ii [kg m^2] with armature {a0:g} included, per joint and state "
        "(another armature adds its difference to every entry):",
        "",
        "| joint | " + " | ".join(states) + " |",
        "|---" * (1 + len(states)) + "|",
    ]
    for i, j in enumerate(JOINT_NAMES):
        cells = [f"{by[(a0, s)].diag_kgm2[i]:.4f}" for s in states]
        lines.append(f"| {j} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Largest admissible alpha for M-bar = alpha diag(M) (rho(I - B M-bar) < 1; B = M_jj^-1 "
        "with the base locked, the joint block of M^-1 with the base free and no contact, or "
        "A_d from mjd_transitionFD with the state's contacts and joint friction off), the "
        "largest admissible scalar M-bar, and rho for the paper's scalar M-bar = 1:",
        "",
        "| armature [kg m^2] | state | contacts | alpha_max locked | alpha_max free | "
        "alpha_max response | limiting mode (response) | largest scalar M-bar [kg m^2] | "
        "rho(M-bar = 1), M_jj | rho(M-bar = 1), response |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.armature_kgm2:g} | {r.state} | {r.ncon} | {r.alpha_locked:.3f} | "
            f"{r.alpha_free:.3f} | {r.alpha_response:.3f} | {', '.join(r.limiting_joints)} | "
            f"{r.scalar_mbar_max_kgm2:.4f} | {r.rho_mbar1_locked:.0f} | "
            f"{r.rho_mbar1_response:.0f} |"
        )
    return "\n".join(lines)
