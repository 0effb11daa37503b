"""The robots screwbench knows, and what the cell builder needs beyond their URDF.

The URDF holds kinematics, limits and link inertias; a `RobotProfile` holds what a URDF does not
carry: reflected rotor inertia (armature), the joint servo bandwidth, primitive link radii, the
work point where the cell puts the hole and an IK seed for a tool-down pose there.
"""

from __future__ import annotations

import importlib.metadata
import math
from dataclasses import dataclass, field
from pathlib import Path

from screwbench.errors import RobotModelError


def assets_dir() -> Path:
    """The `assets/` folder: inside the installed wheel, or at the top of a source checkout."""
    here = Path(__file__).resolve().parent
    for candidate in (here / "assets", here.parents[1] / "assets"):
        if (candidate / "irb1200").is_dir():
            return candidate
    raise RobotModelError("assets: folder with irb1200/ not found beside the package")


def example_robot_data_dir() -> Path:
    """The robots/ folder of the example-robot-data wheel (a cmeel package, no Python module)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as exc:
        raise RobotModelError("robot: example-robot-data is not installed") from exc
    path = Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))
    if not path.is_dir():
        raise RobotModelError(f"robot: example-robot-data robots folder missing: {path}")
    return path


@dataclass(frozen=True)
class RobotProfile:
    """What the cell needs to know about an arm besides its URDF.

    Attributes:
        name: registry key (as in a scenario's `robot:` field).
        urdf_path: the URDF (kinematic source of truth).
        tool_link: URDF link of the flange frame (tool0: z out of the flange).
        armature_kgm2: reflected rotor inertia per joint (rotor inertia x gear ratio^2).
        servo_hz: natural frequency of each joint position servo, from which the gains are
            derived as kp = I w^2, kv = 2 zeta sqrt(kp I) with I the joint's inertia at home.
        servo_damping_ratio: zeta of the joint servos.
        link_radius_m: capsule radius of the primitive link geometry (visual and collision).
        work_point_m: where the hole mouth is put, in the robot base frame (m).
        ik_seed_rad: joint seed from which IK finds the tool-down home pose at the work point.
    """

    name: str
    urdf_path: Path
    tool_link: str
    armature_kgm2: tuple[float, ...]
    servo_hz: float
    servo_damping_ratio: float
    link_radius_m: float
    work_point_m: tuple[float, float, float]
    ik_seed_rad: tuple[float, ...] = field(default=(0.0,) * 6)


def _irb1200(variant: str) -> RobotProfile:
    # Armature: rotor inertia of the ~0.4-1.5 kW servo motors of this class (0.3e-4 .. 1e-4
    # kg m^2) times a gear ratio squared of ~80-120: an estimate (assets/irb1200/README.md).
    return RobotProfile(
        name=f"irb1200_{variant}",
        urdf_path=assets_dir() / "irb1200" / f"irb1200_{variant}.urdf",
        tool_link="tool0",
        armature_kgm2=(0.8, 0.8, 0.4, 0.06, 0.06, 0.03),
        servo_hz=20.0,
        servo_damping_ratio=1.0,
        link_radius_m=0.05,
        work_point_m=(0.45, 0.0, 0.25) if variant == "5_09" else (0.40, 0.0, 0.30),
        ik_seed_rad=(0.0, 0.3, 0.3, 0.0, math.pi / 2 - 0.6, 0.0),
    )


def _ur5() -> RobotProfile:
    # UR5: harmonic drives (ratio ~100), rotor inertia ~0.5e-4 .. 1e-4 kg m^2 (estimate).
    return RobotProfile(
        name="ur5",
        urdf_path=example_robot_data_dir() / "ur_description" / "urdf" / "ur5_robot.urdf",
        tool_link="tool0",
        armature_kgm2=(0.6, 0.6, 0.3, 0.05, 0.05, 0.05),
        servo_hz=20.0,
        servo_damping_ratio=1.0,
        link_radius_m=0.045,
        work_point_m=(0.45, 0.15, 0.15),
        ik_seed_rad=(0.0, -1.2, 1.6, -1.9, -1.57, 0.0),
    )


_REGISTRY = {
    "irb1200_5_09": lambda: _irb1200("5_09"),
    "irb1200_7_07": lambda: _irb1200("7_07"),
    "ur5": _ur5,
}

ROBOT_NAMES = tuple(_REGISTRY)


def get_robot(name: str) -> RobotProfile:
    """The profile of a registered robot.

    Raises:
        RobotModelError: unknown name.
    """
    try:
        return _REGISTRY[name]()
    except KeyError:
        raise RobotModelError(
            f"robot: unknown robot {name!r}; expected one of {', '.join(ROBOT_NAMES)}"
        ) from None
