"""The MJCF of the 24-DOF humanoid, generated from the numbers in code.

``build_mjcf`` writes the XML text (so it can be exported and opened by MuJoCo's own viewer);
``build_model`` compiles it. Layout (x forward, y left, z up):

* ``torso`` carries the free joint ``root`` (or is welded to the world with ``fixed_base``), the
  IMU site ``imu`` and the tracking camera ``track``;
* two legs (hip yaw, roll, pitch; knee; ankle pitch, roll), two arms (shoulder pitch, roll, yaw;
  elbow; wrist yaw), a neck (yaw, pitch): the 24 hinges of :data:`JOINT_NAMES`, in that order;
* every hinge has a ``motor`` actuator of the same name (gear 1, torque in N m);
* only the sole boxes ``l_sole``/``r_sole`` make contact with the floor and with each other;
  the other geoms touch only the floor (so a fall is visible), never each other.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

from tdcflc.errors import LookupNameError, ParameterError
from tdcflc.robot.dimensions import DARWIN_LEG
from tdcflc.robot.joints import JOINT_NAMES
from tdcflc.robot.links import LINKS, WRIST_BELOW_ELBOW_M, LinkInertia
from tdcflc.robot.params import RobotParams

# Positions of the joint frames in their parent frames (left side), reference §2 (Webots).
NECK_IN_TORSO_M = (0.0, 0.0, 0.051)
SHOULDER_IN_TORSO_M = (0.0, 0.082, 0.0)
SHOULDER_ROLL_IN_SHOULDER_M = (0.0, 0.0, -0.016)
ELBOW_IN_UPPER_ARM_M = (0.016, 0.0, -0.060)
WRIST_IN_LOWER_ARM_M = (-0.016, 0.0075, -WRIST_BELOW_ELBOW_M)
IMU_IN_TORSO_M = (0.0, 0.0, -0.0684)
HEAD_TOP_ABOVE_NECK_M = 0.022 + 0.042
"""Head capsule centre height above the tilt axis plus its radius (0.064 m)."""

# Joint limits [rad] of the LEFT side in our axis convention (+x roll, +y pitch, +z yaw), from
# the Webots limits with the axis signs and zero offsets of reference §2 (derived there). The
# right side mirrors them: pitch limits equal, roll/yaw limits negated and swapped. The two added
# joints (shoulder yaw, wrist yaw) have no DARWIN-OP data: +-1.9 and +-1.57 rad (our choice).
LEFT_LIMITS_RAD: dict[str, tuple[float, float]] = {
    "hip_yaw": (-2.50, 0.69),
    "hip_roll": (-0.93, 1.00),
    "hip_pitch": (-1.68, 0.50),
    "knee_pitch": (-0.03, 2.25),
    "ankle_pitch": (-1.39, 1.22),
    "ankle_roll": (-1.02, 0.60),
    "shoulder_pitch": (-3.14, 2.85),
    "shoulder_roll": (-0.015, 3.035),
    "shoulder_yaw": (-1.9, 1.9),
    "elbow_pitch": (-2.751, 0.059),
    "wrist_yaw": (-1.57, 1.57),
    "neck_yaw": (-1.81, 1.81),
    "neck_pitch": (-0.155, 1.145),
}

EMBRACE_KNEE_RAD = 0.6
"""Knee flexion of the embrace keyframe (hip pitch = ankle pitch = -knee/2: feet flat)."""

EMBRACE_ARM_RAD: dict[str, float] = {
    # left arm; the right arm mirrors it (pitch equal, roll/yaw negated)
    "shoulder_pitch": -1.10,
    "shoulder_roll": 0.30,
    "shoulder_yaw": -1.00,
    "elbow_pitch": -1.20,
    "wrist_yaw": 0.0,
}
"""The tango hold: upper arms forward and out, forearms curved inward as around a partner."""

FLOOR = "floor"
SOLE_GEOMS = ("l_sole", "r_sole")
FOOT_BODIES = ("l_foot", "r_foot")
CAMERAS = ("side", "front", "track")


def joint_limits_rad(name: str) -> tuple[float, float]:
    """(lower, upper) limit [rad] of joint ``name`` in our axis convention."""
    side, base = name[0], name[2:]
    if name.startswith("neck"):
        return LEFT_LIMITS_RAD[name]
    lo, hi = LEFT_LIMITS_RAD[base]
    if side == "l" or base.endswith("pitch"):
        return lo, hi
    return -hi, -lo


def _fmt(v) -> str:
    return " ".join(f"{float(x):.9g}" for x in np.atleast_1d(v))


def _mirror(v, side: str) -> tuple[float, ...]:
    v = tuple(float(x) for x in v)
    return v if side == "l" else (v[0], -v[1], *v[2:])


def _look_at(pos, target) -> str:
    """MJCF ``xyaxes`` of a camera at ``pos`` looking at ``target`` with z up."""
    z = np.asarray(pos, float) - np.asarray(target, float)
    z /= np.linalg.norm(z)
    x = np.cross([0.0, 0.0, 1.0], z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return _fmt(np.concatenate([x, y]))


def _leg_chain(g):
    """(body = link, position in the parent, hinge, axis, geom, geom attributes) from the hip
    down to the ankle link, left side (a geom ``pos`` is mirrored for the right leg)."""
    box, capsule, servo, frame = {"type": "box"}, {"type": "capsule"}, "servo", "frame"
    thigh, shin = _fmt((0, 0, -0.015, 0, 0, -0.078)), _fmt((0, 0, -0.010, 0, 0, -0.080))
    return (
        ("hip_yaw_link", g.hip_in_torso_m, "hip_yaw", "0 0 1", "hip_yaw_geom",
         {**box, "size": "0.025 0.011 0.014", "pos": (0.001, 0, 0.017), "material": servo}),
        ("hip_roll_link", (0, 0, 0), "hip_roll", "1 0 0", "hip_roll_geom",
         {**box, "size": "0.0385 0.018 0.0215", "pos": (-0.023, 0, -0.0105), "material": servo}),
        ("thigh", (0, 0, 0), "hip_pitch", "0 1 0", "thigh_geom",
         {**capsule, "size": "0.02", "fromto": thigh, "material": frame}),
        ("shin", (0, 0, -g.thigh_m), "knee_pitch", "0 1 0", "shin_geom",
         {**capsule, "size": "0.02", "fromto": shin, "material": frame}),
        ("ankle_link", (0, 0, -g.shin_m), "ankle_pitch", "0 1 0", "ankle_geom",
         {**box, "size": "0.0415 0.018 0.0225", "pos": (-0.0205, 0, 0.010), "material": servo}),
    )  # fmt: skip


class _Builder:
    def __init__(self, params: RobotParams) -> None:
        self.p = params
        self.arm = dict(zip(JOINT_NAMES, params.armature, strict=True))
        self.damp = dict(zip(JOINT_NAMES, params.damping, strict=True))
        self.fric = dict(zip(JOINT_NAMES, params.frictionloss, strict=True))

    def link(self, name: str) -> LinkInertia:
        li = LINKS[name]
        m = self.p.link_masses_kg.get(name)
        if m is None:
            return li
        s = m / li.mass_kg
        return LinkInertia(
            mass_kg=m, com_m=li.com_m, inertia_kgm2=tuple(s * i for i in li.inertia_kgm2)
        )

    def body(self, parent: ET.Element, name: str, link: str, pos, side: str) -> ET.Element:
        b = ET.SubElement(parent, "body", name=name, pos=_fmt(_mirror(pos, side)))
        li = self.link(link)
        ET.SubElement(
            b,
            "inertial",
            pos=_fmt(_mirror(li.com_m, side)),
            mass=f"{li.mass_kg:.9g}",
            diaginertia=_fmt(li.inertia_kgm2),
        )
        return b

    def joint(self, body: ET.Element, name: str, axis: str) -> None:
        lo, hi = joint_limits_rad(name)
        ET.SubElement(
            body,
            "joint",
            name=name,
            type="hinge",
            axis=axis,
            range=_fmt((lo, hi)),
            armature=f"{self.arm[name]:.9g}",
            damping=f"{self.damp[name]:.9g}",
            frictionloss=f"{self.fric[name]:.9g}",
        )

    @staticmethod
    def geom(body: ET.Element, name: str, **attrs: str) -> None:
        ET.SubElement(body, "geom", name=name, **attrs)

    def segment(
        self,
        parent: ET.Element,
        s: str,
        body: str,
        link: str,
        at,
        joint: str,
        axis: str,
        geom: str,
        **geom_attrs: str,
    ) -> ET.Element:
        """Body ``{s}_{body}`` (mass of ``link``) at ``at`` in ``parent``, hinge ``{s}_{joint}``
        about ``axis``, and geom ``{s}_{geom}``."""
        b = self.body(parent, f"{s}_{body}", link, at, s)
        self.joint(b, f"{s}_{joint}", axis)
        self.geom(b, f"{s}_{geom}", **geom_attrs)
        return b

    # ----------------------------------------------------------------- limbs
    def leg(self, torso: ET.Element, side: str) -> None:
        g = DARWIN_LEG
        s = side
        parent = torso
        for body, at, joint, axis, geom, attrs in _leg_chain(g):
            attrs = {k: _fmt(_mirror(v, s)) if k == "pos" else v for k, v in attrs.items()}
            parent = self.segment(parent, s, body, body, at, joint, axis, geom, **attrs)
        ankle = parent
        foot = self.body(ankle, f"{s}_foot", "foot", (0, 0, 0), s)
        self.joint(foot, f"{s}_ankle_roll", "1 0 0")
        lx, ly, lz = g.foot_size_m
        c = g.foot_centre_in_ankle(side="left" if s == "l" else "right")
        self.geom(
            foot,
            f"{s}_sole",
            type="box",
            size=_fmt((lx / 2, ly / 2, lz / 2)),
            pos=_fmt((c[0], c[1], c[2] + lz / 2)),
            **{"class": "sole"},
        )
        # Sole site: centre of the sole, on the sole plane; its volume (2 mm margin around the
        # foot, +-5 mm about the plane) holds every foot-floor contact point (touch sensor).
        ET.SubElement(
            foot,
            "site",
            name=f"{s}_sole",
            type="box",
            pos=_fmt(c),
            size=_fmt((lx / 2 + 0.002, ly / 2 + 0.002, 0.005)),
            rgba="0 0.6 1 0.3",
            group="4",  # hidden in renders (MuJoCo shows site groups 0-2 by default)
        )

    def arm_chain(self, torso: ET.Element, side: str) -> None:
        s = side
        sh = self.segment(
            torso,
            s,
            "shoulder",
            "shoulder",
            SHOULDER_IN_TORSO_M,
            "shoulder_pitch",
            "0 1 0",
            "shoulder_geom",
            type="box",
            size="0.022 0.0135 0.011",
            pos=_fmt(_mirror((0, 0, -0.0065), s)),
            material="servo",
        )
        ua = self.body(sh, f"{s}_upper_arm", "upper_arm", SHOULDER_ROLL_IN_SHOULDER_M, s)
        # Shoulder roll then the added shoulder yaw, about the upper arm's long axis, at the
        # same point (one body, two hinges in series).
        self.joint(ua, f"{s}_shoulder_roll", "1 0 0")
        self.joint(ua, f"{s}_shoulder_yaw", "0 0 1")
        self.geom(
            ua,
            f"{s}_upper_arm_geom",
            type="capsule",
            size="0.019",
            fromto=_fmt((0, 0, -0.005, 0.003, 0, -0.062)),
            material="servo",
        )
        fl = WRIST_BELOW_ELBOW_M - 0.0165
        la = self.segment(
            ua,
            s,
            "lower_arm",
            "lower_arm",
            ELBOW_IN_UPPER_ARM_M,
            "elbow_pitch",
            "0 1 0",
            "lower_arm_geom",
            type="box",
            size=_fmt((0.018, 0.0135, fl / 2)),
            pos=_fmt(_mirror((-0.016, 0.0075, -(0.0165 + fl / 2)), s)),
            material="frame",
        )
        hl = 0.1295 - WRIST_BELOW_ELBOW_M
        self.segment(
            la,
            s,
            "hand",
            "hand",
            WRIST_IN_LOWER_ARM_M,
            "wrist_yaw",
            "0 0 1",
            "hand_geom",
            type="box",
            size=_fmt((0.018, 0.0135, hl / 2)),
            pos=_fmt((0, 0, -hl / 2)),
            material="servo",
        )

    def neck(self, torso: ET.Element) -> None:
        n = self.body(torso, "neck", "neck", NECK_IN_TORSO_M, "l")
        self.joint(n, "neck_yaw", "0 0 1")
        self.geom(
            n,
            "neck_geom",
            type="box",
            size="0.011 0.022 0.0215",
            pos="0 0 -0.009",
            material="servo",
        )
        h = self.body(n, "head", "head", (0, 0, 0), "l")
        self.joint(h, "neck_pitch", "0 1 0")
        self.geom(
            h,
            "head_geom",
            type="capsule",
            size="0.042",
            fromto=_fmt((-0.021, 0, 0.022, -0.003, 0, 0.022)),
            material="frame",
        )
        ET.SubElement(h, "site", name="eye", pos="0.036 0 0.0329", size="0.004", rgba="1 0 0 1")

    # ----------------------------------------------------------------- whole
    def build(self, fixed_base: bool) -> str:
        p, c = self.p, self.p.contact
        root = ET.Element("mujoco", model="tdcflc_darwin24")
        ET.SubElement(root, "compiler", angle="radian", autolimits="true")
        ET.SubElement(
            root,
            "option",
            timestep=f"{p.timestep_s:.9g}",
            integrator=p.integrator,
            cone=c.cone,
            impratio=f"{c.impratio:.9g}",
            noslip_iterations=str(c.noslip_iterations),
            gravity=_fmt((0, 0, -p.gravity_mps2)),
        )
        vis = ET.SubElement(root, "visual")
        ET.SubElement(vis, "global", offwidth="1920", offheight="1080")
        # No shadows: software (Mesa) rendering, the headless default here, speckles the floor
        # with shadow acne at every shadow-map setting tried, and shadows cost 40 % per frame.
        # The light follows the robot (mode="trackcom") so the walk is lit evenly.
        asset = ET.SubElement(root, "asset")
        ET.SubElement(
            asset,
            "texture",
            name="sky",
            type="skybox",
            builtin="gradient",
            rgb1="0.55 0.7 0.85",
            rgb2="0.1 0.12 0.15",
            width="256",
            height="256",
        )
        ET.SubElement(
            asset,
            "texture",
            name="grid",
            type="2d",
            builtin="checker",
            width="512",
            height="512",
            rgb1="0.85 0.85 0.85",
            rgb2="0.7 0.7 0.7",
        )
        ET.SubElement(
            asset, "material", name="floor", texture="grid", texrepeat="8 8", reflectance="0"
        )
        ET.SubElement(asset, "material", name="servo", rgba="0.2 0.2 0.22 1")
        ET.SubElement(asset, "material", name="frame", rgba="0.75 0.75 0.8 1")
        ET.SubElement(asset, "material", name="sole", rgba="0.9 0.45 0.1 1")
        default = ET.SubElement(root, "default")
        # Body geoms: collide with the floor (bit 2), not with each other; mass from <inertial>.
        ET.SubElement(default, "geom", contype="2", conaffinity="0", condim="3", group="1")
        ET.SubElement(default, "motor", gear="1")
        solref = _fmt((c.solref_timeconst_s, c.solref_dampratio))
        contact_attrs = {
            "solref": solref,
            "solimp": _fmt(c.solimp),
            "friction": _fmt(c.friction),
            "condim": str(c.condim),
        }
        sole = ET.SubElement(default, "default", **{"class": "sole"})
        ET.SubElement(
            sole, "geom", contype="1", conaffinity="1", material="sole", group="0", **contact_attrs
        )

        world = ET.SubElement(root, "worldbody")
        ET.SubElement(
            world,
            "light",
            name="sun",
            mode="trackcom",
            pos="0.5 -0.5 2.0",
            dir="-0.25 0.25 -1",
            directional="true",
            castshadow="false",
            diffuse="0.8 0.8 0.8",
        )
        ET.SubElement(
            world,
            "geom",
            name=FLOOR,
            type="plane",
            size="0 0 0.05",
            material="floor",
            contype="1",
            conaffinity="3",
            group="0",
            **contact_attrs,
        )
        target = (0.0, 0.0, 0.22)
        ET.SubElement(
            world,
            "camera",
            name="side",
            pos="0 -1.3 0.3",
            xyaxes=_look_at((0, -1.3, 0.3), target),
            fovy="30",
        )
        ET.SubElement(
            world,
            "camera",
            name="front",
            pos="1.3 0 0.3",
            xyaxes=_look_at((1.3, 0, 0.3), target),
            fovy="30",
        )

        z0 = embrace_torso_height_m()
        torso = ET.SubElement(world, "body", name="torso", pos=_fmt((0, 0, z0)))
        if not fixed_base:
            ET.SubElement(torso, "freejoint", name="root")
        li = self.link("torso")
        ET.SubElement(
            torso,
            "inertial",
            pos=_fmt(li.com_m),
            mass=f"{li.mass_kg:.9g}",
            diaginertia=_fmt(li.inertia_kgm2),
        )
        self.geom(
            torso,
            "torso_geom",
            type="box",
            size="0.056 0.057 0.0575",
            pos="-0.020 0 -0.031",
            material="frame",
        )
        ET.SubElement(
            torso, "site", name="imu", pos=_fmt(IMU_IN_TORSO_M), size="0.005", rgba="0 1 0 1"
        )
        track_pos = (0.55, -0.85, -0.02)
        ET.SubElement(
            torso,
            "camera",
            name="track",
            mode="track",
            pos=_fmt(track_pos),
            xyaxes=_look_at(track_pos, (0, 0, -0.12)),
            fovy="35",
        )
        # Children in the order of JOINT_NAMES: left leg, right leg, left arm, right arm, neck.
        self.leg(torso, "l")
        self.leg(torso, "r")
        self.arm_chain(torso, "l")
        self.arm_chain(torso, "r")
        self.neck(torso)

        act = ET.SubElement(root, "actuator")
        for j in JOINT_NAMES:
            attrs = {"name": j, "joint": j}
            if p.torque_limit_nm is not None:
                lim = _fmt((-p.torque_limit_nm, p.torque_limit_nm))
                attrs.update(ctrlrange=lim, forcerange=lim)
            ET.SubElement(act, "motor", **attrs)

        sens = ET.SubElement(root, "sensor")
        for s in "lr":
            ET.SubElement(sens, "touch", name=f"{s}_sole_touch", site=f"{s}_sole")
            # Net foot-floor wrench at the force-weighted contact centroid (the foot's CoP).
            ET.SubElement(
                sens,
                "contact",
                name=f"{s}_sole_cop",
                geom1=FLOOR,
                geom2=f"{s}_sole",
                num="1",
                reduce="netforce",
                data="found force torque pos",
            )
        ET.SubElement(sens, "framequat", name="imu_quat", objtype="site", objname="imu")
        ET.SubElement(sens, "gyro", name="imu_gyro", site="imu")
        ET.SubElement(sens, "accelerometer", name="imu_acc", site="imu")
        ET.SubElement(sens, "subtreecom", name="com", body="torso")

        key = ET.SubElement(root, "keyframe")
        for kname, q in (("embrace", embrace_joint_qpos()), ("straight", straight_joint_qpos())):
            zk = embrace_torso_height_m() if kname == "embrace" else straight_torso_height_m()
            if fixed_base:
                qpos = q
            else:
                qpos = np.concatenate([[0.0, 0.0, zk, 1.0, 0.0, 0.0, 0.0], q])
            ET.SubElement(key, "key", name=kname, qpos=_fmt(qpos), ctrl=_fmt(np.zeros(len(q))))
        ET.indent(root)
        return ET.tostring(root, encoding="unicode") + "\n"


def embrace_joint_qpos() -> np.ndarray:
    """The 24 joint angles [rad] of the "embrace" keyframe (JOINT_NAMES order)."""
    q = np.zeros(len(JOINT_NAMES))
    k = EMBRACE_KNEE_RAD
    for s in "lr":
        q[JOINT_NAMES.index(f"{s}_hip_pitch")] = -k / 2
        q[JOINT_NAMES.index(f"{s}_knee_pitch")] = k
        q[JOINT_NAMES.index(f"{s}_ankle_pitch")] = -k / 2
        for j, v in EMBRACE_ARM_RAD.items():
            sign = 1.0 if (s == "l" or j.endswith("pitch")) else -1.0
            q[JOINT_NAMES.index(f"{s}_{j}")] = sign * v + 0.0  # no -0.0
    return q


def straight_joint_qpos() -> np.ndarray:
    """Zero pose: straight legs, arms hanging, head level."""
    return np.zeros(len(JOINT_NAMES))


def embrace_torso_height_m() -> float:
    """Torso-origin height [m] with the soles flat on the floor in the embrace posture."""
    g = DARWIN_LEG
    leg = (g.thigh_m + g.shin_m) * math.cos(EMBRACE_KNEE_RAD / 2) + g.ankle_to_sole_m
    return -g.hip_in_torso_m[2] + leg


def straight_torso_height_m() -> float:
    """Torso-origin height [m] with straight legs (0.3417 m)."""
    return -DARWIN_LEG.hip_in_torso_m[2] + DARWIN_LEG.leg_length_m


def build_mjcf(params: RobotParams | None = None, *, fixed_base: bool = False) -> str:
    """The MJCF text of the humanoid. ``fixed_base=True`` welds the torso to the world."""
    if params is None:
        params = RobotParams()
    elif not isinstance(params, RobotParams):
        raise ParameterError(f"params must be a RobotParams or None, got {type(params).__name__}")
    return _Builder(params).build(bool(fixed_base))


def build_model(params: RobotParams | None = None, *, fixed_base: bool = False) -> mujoco.MjModel:
    """The compiled MuJoCo model (see :func:`build_mjcf`)."""
    return mujoco.MjModel.from_xml_string(build_mjcf(params, fixed_base=fixed_base))


# --------------------------------------------------------------------- indexing helpers
def _joint_id(model: mujoco.MjModel, name: str) -> int:
    jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
    if jid < 0:
        raise LookupNameError(
            f"joint {name!r} is not in the model; valid joints: {', '.join(JOINT_NAMES)}"
        )
    return jid


def qpos_index(model: mujoco.MjModel, name: str) -> int:
    """Index of hinge ``name`` in ``data.qpos``."""
    return int(model.jnt_qposadr[_joint_id(model, name)])


def dof_index(model: mujoco.MjModel, name: str) -> int:
    """Index of hinge ``name`` in ``data.qvel`` / ``qfrc_*`` / the mass matrix."""
    return int(model.jnt_dofadr[_joint_id(model, name)])


def joint_qpos_indices(model: mujoco.MjModel, names=JOINT_NAMES) -> np.ndarray:
    """qpos indices of ``names`` (default all 24 joints, in JOINT_NAMES order)."""
    return np.array([qpos_index(model, n) for n in names], dtype=int)


def joint_dof_indices(model: mujoco.MjModel, names=JOINT_NAMES) -> np.ndarray:
    """dof (qvel) indices of ``names`` (default all 24 joints, in JOINT_NAMES order)."""
    return np.array([dof_index(model, n) for n in names], dtype=int)


def key_qpos(model: mujoco.MjModel, name: str = "embrace") -> np.ndarray:
    """The qpos of keyframe ``name`` (a copy)."""
    kid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, name)
    if kid < 0:
        valid = ", ".join(repr(model.key(i).name) for i in range(model.nkey))
        raise LookupNameError(f"keyframe {name!r} is unknown; valid: {valid}")
    return model.key_qpos[kid].copy()


def standing_height_m(model: mujoco.MjModel, keyframe: str = "straight") -> float:
    """Floor to the top of the head [m] at ``keyframe`` (floating-base model)."""
    data = mujoco.MjData(model)
    data.qpos[:] = key_qpos(model, keyframe)
    mujoco.mj_kinematics(model, data)
    g = model.geom("head_geom")
    return float(data.geom("head_geom").xpos[2] + g.size[0])


def describe(params: RobotParams | None = None) -> str:
    """A text summary: mass, height, CoM, and the joint table."""
    params = params or RobotParams()
    m = build_model(params)
    d = mujoco.MjData(m)
    d.qpos[:] = key_qpos(m, "embrace")
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    com = d.subtree_com[m.body("torso").id]
    lim = "unlimited" if params.torque_limit_nm is None else f"+-{params.torque_limit_nm:g} N m"
    lines = [
        "model tdcflc_darwin24: "
        f"nq {m.nq}, nv {m.nv}, nu {m.nu}, bodies {m.nbody}, geoms {m.ngeom}, sensors {m.nsensor}",
        f"total mass {m.body_subtreemass[m.body('torso').id]:.4f} kg; "
        f"height {standing_height_m(m):.4f} m "
        f"(straight), {standing_height_m(m, 'embrace'):.4f} m (embrace)",
        f"CoM in embrace (world) [mm]: {com[0] * 1e3:.1f} {com[1] * 1e3:.1f} {com[2] * 1e3:.1f}; "
        f"timestep {m.opt.timestep * 1e3:g} ms; motors {lim}",
        "",
        f"{'#':>2} {'joint':<18} {'qpos':>4} {'dof':>4} {'axis':>5} {'lower':>7} {'upper':>7} "
        f"{'armature':>9} {'damping':>8} {'friction':>8} {'embrace':>8}",
    ]
    qe = embrace_joint_qpos()
    for i, j in enumerate(JOINT_NAMES):
        jid = m.joint(j).id
        ax = "xyz"[int(np.argmax(np.abs(m.jnt_axis[jid])))]
        lo, hi = m.jnt_range[jid]
        dof = m.jnt_dofadr[jid]
        lines.append(
            f"{i:>2} {j:<18} {m.jnt_qposadr[jid]:>4} {dof:>4} {'+' + ax:>5} "
            f"{lo:>7.3f} {hi:>7.3f} {m.dof_armature[dof]:>9.4g} "
            f"{m.dof_damping[dof]:>8.4g} {m.dof_frictionloss[dof]:>8.4g} {qe[i]:>8.3f}"
        )
    return "\n".join(lines)
