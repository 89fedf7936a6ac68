"""The PR2 model: joint names, limits, kinematic constants and the URDF (primitive shapes).

Kinematics follow pr2_description (DESIGN §6): frame and joint names, chain, axes, offsets,
limits and the tool frames match; collision shapes are boxes and cylinders. The URDF shipped
in ``data/pr2.urdf`` is :func:`generate_urdf`'s output (a test keeps them equal).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "ARM_JOINTS",
    "ARM_LINK_OFFSETS",
    "BASE_FOOTPRINT_HALF",
    "BASE_LINK_Z",
    "CAMERA_FOV",
    "CAMERA_LINK",
    "CAMERA_OFFSET",
    "FINGER_DEPTH",
    "FINGER_HEIGHT",
    "GRIPPER_MAX_OPENING",
    "HEAD_PAN_OFFSET",
    "HEAD_TILT_OFFSET",
    "JOINT_LIMITS",
    "PARK_CONFIGURATIONS",
    "SHOULDER_OFFSET",
    "TOOL_OFFSET",
    "TORSO_LIMITS",
    "TORSO_OFFSET",
    "URDF_PATH",
    "JointLimit",
    "arm_joint_names",
    "arm_prefix",
    "finger_joints",
    "generate_urdf",
    "gripper_joint",
    "model_joint_positions",
    "tool_link",
    "urdf_joint_positions",
]

URDF_PATH = Path(__file__).parent / "data" / "pr2.urdf"

BASE_LINK_Z = 0.051
BASE_FOOTPRINT_HALF = 0.334
TORSO_OFFSET = (-0.05, 0.0, 0.7397)
"""torso_lift_joint origin in base_link."""
TORSO_LIMITS = (0.0115, 0.325)
SHOULDER_OFFSET = 0.188
"""|y| of the shoulder_pan joints in torso_lift_link."""
ARM_LINK_OFFSETS = (0.0, 0.1, 0.0, 0.4, 0.0, 0.321, 0.0)
"""x offset of each arm joint from the previous one (the first is the shoulder, see SHOULDER_OFFSET)."""
ARM_AXES = ("z", "y", "x", "y", "x", "y", "x")
TOOL_OFFSET = 0.18
HEAD_PAN_OFFSET = (-0.017, 0.0, 0.381)
HEAD_TILT_OFFSET = (0.068, 0.0, 0.0)
CAMERA_OFFSET = (0.1, 0.0, 0.1)
"""Kinect-like RGB frame (x forward) in head_tilt_link."""
CAMERA_LINK = "head_mount_kinect_rgb_link"
CAMERA_FOV = (math.radians(57.0), math.radians(43.0))
"""Horizontal, vertical field of view."""
GRIPPER_MAX_OPENING = 0.09
FINGER_DEPTH = 0.06
"""Finger length along the tool x axis; the tips end 5 mm past the tool frame."""
FINGER_HEIGHT = 0.02
ARM_SUFFIXES = (
    "shoulder_pan",
    "shoulder_lift",
    "upper_arm_roll",
    "elbow_flex",
    "forearm_roll",
    "wrist_flex",
    "wrist_roll",
)


@dataclass(frozen=True)
class JointLimit:
    """Position limits; ``continuous`` joints wrap and ignore them."""

    lower: float
    upper: float
    continuous: bool = False


def arm_prefix(arm: str) -> str:
    """``r`` or ``l`` for ``right``/``left``."""
    if arm not in ("left", "right"):
        raise ValueError(f"unknown arm {arm!r} (expected 'left' or 'right')")
    return arm[0]


def arm_joint_names(arm: str) -> tuple[str, ...]:
    """The 7 arm joints, shoulder to wrist."""
    p = arm_prefix(arm)
    return tuple(f"{p}_{s}_joint" for s in ARM_SUFFIXES)


def tool_link(arm: str) -> str:
    """``r_gripper_tool_frame`` or ``l_gripper_tool_frame``."""
    return f"{arm_prefix(arm)}_gripper_tool_frame"


def gripper_joint(arm: str) -> str:
    """pr2_description's gripper gap joint name, used in the model's joint-state dicts (metres).

    Not a joint of the shipped URDF (its fingers are): see :func:`urdf_joint_positions`.
    """
    return f"{arm_prefix(arm)}_gripper_joint"


def finger_joints(arm: str) -> tuple[str, str]:
    """The URDF's two prismatic finger joints of ``arm`` (each moves half the gap)."""
    p = arm_prefix(arm)
    return (f"{p}_gripper_l_finger_joint", f"{p}_gripper_r_finger_joint")


def urdf_joint_positions(joints: Mapping[str, float]) -> dict[str, float]:
    """A joint-state dict in the URDF's names: each gripper gap becomes its two finger joints.

    What ``/pr2/joint_states`` carries, so that a robot_state_publisher, RViz or Foxglove given
    the URDF moves every joint; :func:`model_joint_positions` is the inverse.
    """
    out: dict[str, float] = {}
    for name, value in joints.items():
        arm = _gap_arm(name)
        if arm is None:
            out[name] = float(value)
        else:
            for finger in finger_joints(arm):
                out[finger] = float(value) / 2.0
    return out


def model_joint_positions(joints: Mapping[str, float]) -> dict[str, float]:
    """A joint-state dict in the URDF's names back in the model's: finger joints become the gap."""
    out: dict[str, float] = {}
    for name, value in joints.items():
        if "_gripper_" in name and name.endswith("_finger_joint"):
            arm = "right" if name[0] == "r" else "left"
            out[gripper_joint(arm)] = out.get(gripper_joint(arm), 0.0) + float(value)
        else:
            out[name] = float(value)
    return out


def _gap_arm(name: str) -> str | None:
    for arm in ("left", "right"):
        if name == gripper_joint(arm):
            return arm
    return None


def _arm_limits(p: str) -> dict[str, JointLimit]:
    pan = (-2.285, 0.714) if p == "r" else (-0.714, 2.285)
    return {
        f"{p}_shoulder_pan_joint": JointLimit(*pan),
        f"{p}_shoulder_lift_joint": JointLimit(-0.524, 1.396),
        f"{p}_upper_arm_roll_joint": JointLimit(-3.75, 0.65) if p == "r" else JointLimit(-0.65, 3.75),
        f"{p}_elbow_flex_joint": JointLimit(-2.321, 0.0),
        f"{p}_forearm_roll_joint": JointLimit(-math.pi, math.pi, continuous=True),
        f"{p}_wrist_flex_joint": JointLimit(-2.094, 0.0),
        f"{p}_wrist_roll_joint": JointLimit(-math.pi, math.pi, continuous=True),
    }


JOINT_LIMITS: dict[str, JointLimit] = {
    "torso_lift_joint": JointLimit(*TORSO_LIMITS),
    **_arm_limits("r"),
    **_arm_limits("l"),
    "head_pan_joint": JointLimit(-3.007, 3.007),
    "head_tilt_joint": JointLimit(-0.471, 1.396),
}

ARM_JOINTS: dict[str, tuple[str, ...]] = {arm: arm_joint_names(arm) for arm in ("left", "right")}

PARK_CONFIGURATIONS: dict[str, tuple[float, ...]] = {
    "right": (0.23, 1.39, -2.87, -2.13, 2.44, -0.38, 0.0),
    "left": (-0.23, 1.39, 2.87, -2.13, -2.44, -0.38, 0.0),
}
"""Tucked arms: folded down beside the torso, inside the base footprint (x < 0.18 m) and above the base."""

# --- URDF generation ---------------------------------------------------------------------------

_GREY = "0.55 0.55 0.6 1"
_DARK = "0.25 0.25 0.3 1"
_RED = "0.7 0.2 0.2 1"


def _box(size: tuple[float, float, float], xyz: tuple[float, float, float], rgba: str) -> str:
    s = " ".join(f"{v:g}" for v in size)
    o = " ".join(f"{v:g}" for v in xyz)
    geom = f'<geometry><box size="{s}"/></geometry>'
    mat = "m" + rgba.replace(" ", "_").replace(".", "")
    return (
        f'<visual><origin xyz="{o}"/>{geom}<material name="{mat}"><color rgba="{rgba}"/>'
        f'</material></visual>\n    <collision><origin xyz="{o}"/>{geom}</collision>'
    )


def _link(name: str, shapes: str = "", mass: float = 0.1) -> str:
    inertial = (
        f'<inertial><mass value="{mass:g}"/><origin xyz="0 0 0"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>'
    )
    return f'  <link name="{name}">\n    {inertial}\n    {shapes}\n  </link>\n'


_AXES = {"x": "1 0 0", "y": "0 1 0", "z": "0 0 1", "-y": "0 -1 0"}


def _joint(  # noqa: PLR0917 - one URDF joint element
    name: str,
    kind: str,
    parent: str,
    child: str,
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0),
    axis: str = "z",
    limit: tuple[float, float] | None = None,
) -> str:
    o = " ".join(f"{v:g}" for v in xyz)
    out = f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/><child link="{child}"/>\n'
    out += f'    <origin xyz="{o}" rpy="0 0 0"/>\n'
    if kind != "fixed":
        out += f'    <axis xyz="{_AXES[axis]}"/>\n'
    if limit is not None:
        out += f'    <limit lower="{limit[0]:g}" upper="{limit[1]:g}" effort="100" velocity="1"/>\n'
    elif kind in ("revolute", "prismatic"):
        raise ValueError(name)
    return out + "  </joint>\n"


def _arm(p: str) -> str:
    side = -1.0 if p == "r" else 1.0
    lim = _arm_limits(p)
    links = [
        f"{p}_shoulder_pan_link",
        f"{p}_shoulder_lift_link",
        f"{p}_upper_arm_roll_link",
        f"{p}_elbow_flex_link",
        f"{p}_forearm_roll_link",
        f"{p}_wrist_flex_link",
        f"{p}_wrist_roll_link",
    ]
    shapes = {
        f"{p}_shoulder_pan_link": _box((0.2, 0.2, 0.3), (0.0, 0.0, 0.0), _GREY),
        f"{p}_upper_arm_roll_link": _box((0.34, 0.11, 0.11), (0.2, 0.0, 0.0), _GREY),
        f"{p}_forearm_roll_link": _box((0.25, 0.09, 0.09), (0.17, 0.0, 0.0), _GREY),
    }
    out = ""
    parent = "torso_lift_link"
    for i, (link, suffix) in enumerate(zip(links, ARM_SUFFIXES, strict=True)):
        xyz = (0.0, side * SHOULDER_OFFSET, 0.0) if i == 0 else (ARM_LINK_OFFSETS[i], 0.0, 0.0)
        jl = lim[f"{p}_{suffix}_joint"]
        kind = "continuous" if jl.continuous else "revolute"
        out += _link(link, shapes.get(link, ""), mass=1.0)
        out += _joint(
            f"{p}_{suffix}_joint",
            kind,
            parent,
            link,
            xyz,
            ARM_AXES[i],
            None if jl.continuous else (jl.lower, jl.upper),
        )
        parent = link
    wrist = f"{p}_wrist_roll_link"
    palm_len = TOOL_OFFSET - FINGER_DEPTH + 0.005
    out += _link(f"{p}_gripper_palm_link", _box((palm_len, 0.1, 0.05), (palm_len / 2.0, 0.0, 0.0), _DARK))
    out += _joint(f"{p}_gripper_palm_joint", "fixed", wrist, f"{p}_gripper_palm_link")
    out += _link(f"{p}_gripper_tool_frame")
    out += _joint(
        f"{p}_gripper_tool_joint", "fixed", f"{p}_gripper_palm_link", f"{p}_gripper_tool_frame", (TOOL_OFFSET, 0.0, 0.0)
    )
    finger_x = TOOL_OFFSET + 0.005 - FINGER_DEPTH / 2.0
    for f, ax, sign in (("l", "y", 1.0), ("r", "-y", -1.0)):
        box = _box((FINGER_DEPTH, 0.01, FINGER_HEIGHT), (finger_x, sign * 0.005, 0.0), _DARK)
        out += _link(f"{p}_gripper_{f}_finger_link", box)
        out += _joint(
            f"{p}_gripper_{f}_finger_joint",
            "prismatic",
            f"{p}_gripper_palm_link",
            f"{p}_gripper_{f}_finger_link",
            (0.0, 0.0, 0.0),
            ax,
            (0.0, GRIPPER_MAX_OPENING / 2.0),
        )
    return out


def generate_urdf() -> str:
    """The PR2 URDF text."""
    h = 0.35 - 0.02
    out = '<?xml version="1.0"?>\n<robot name="pr2">\n'
    out += _link("base_footprint")
    base = _box((0.668, 0.668, h), (0.0, 0.0, 0.02 + h / 2.0 - BASE_LINK_Z), _DARK)
    column = _box((0.3, 0.3, 0.5), (-0.12, 0.0, 0.55), _GREY)
    out += _link("base_link", base + "\n    " + column, mass=50.0)
    out += _joint("base_footprint_joint", "fixed", "base_footprint", "base_link", (0.0, 0.0, BASE_LINK_Z))
    torso = _box((0.3, 0.3, 0.3), (-0.07, 0.0, 0.05), _GREY)
    out += _link("torso_lift_link", torso, mass=10.0)
    out += _joint("torso_lift_joint", "prismatic", "base_link", "torso_lift_link", TORSO_OFFSET, "z", TORSO_LIMITS)
    out += _link("head_pan_link", _box((0.1, 0.1, 0.1), (0.0, 0.0, 0.0), _GREY))
    pan = JOINT_LIMITS["head_pan_joint"]
    out += _joint(
        "head_pan_joint", "revolute", "torso_lift_link", "head_pan_link", HEAD_PAN_OFFSET, "z", (pan.lower, pan.upper)
    )
    out += _link("head_tilt_link", _box((0.12, 0.3, 0.1), (0.02, 0.0, 0.05), _RED))
    tilt = JOINT_LIMITS["head_tilt_joint"]
    out += _joint(
        "head_tilt_joint",
        "revolute",
        "head_pan_link",
        "head_tilt_link",
        HEAD_TILT_OFFSET,
        "y",
        (tilt.lower, tilt.upper),
    )
    out += _link(CAMERA_LINK)
    out += _joint("head_mount_kinect_rgb_joint", "fixed", "head_tilt_link", CAMERA_LINK, CAMERA_OFFSET)
    out += _arm("r") + _arm("l")
    return out + "</robot>\n"
