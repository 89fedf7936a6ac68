"""Where DDS may talk: loopback only by default (DESIGN §4).

``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` limits discovery but not binding: Fast DDS then still
opens sockets on 0.0.0.0 and on the external address. The shipped profile
``config/fastdds_loopback.xml`` (shared memory plus UDPv4 bound to 127.0.0.1) binds every socket
to loopback, and works only with the discovery range unset. ``FORESIGHT_DDS=network`` is the
switch for projection workers on other hosts: no profile, discovery over the subnet.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

__all__ = ["LOOPBACK_PROFILE", "PROFILE_VARIABLE", "dds_environment", "loopback_profile"]

PROFILE_VARIABLE = "FASTRTPS_DEFAULT_PROFILES_FILE"
"""The variable Fast DDS 2.x reads (``FASTDDS_DEFAULT_PROFILES_FILE`` is ignored by 2.14)."""

LOOPBACK_PROFILE = "fastdds_loopback.xml"


def loopback_profile() -> Path:
    """The installed loopback profile (``share/foresight_ros/config``), else the source tree's."""
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

        try:
            installed = Path(get_package_share_directory("foresight_ros")) / "config" / LOOPBACK_PROFILE
        except PackageNotFoundError:
            installed = None
    except ImportError:
        installed = None
    if installed is not None and installed.is_file():
        return installed
    return Path(__file__).resolve().parents[1] / "config" / LOOPBACK_PROFILE


def dds_environment(env: Mapping[str, str]) -> dict[str, str]:
    """``env`` with Foresight's DDS settings: loopback-only unless ``FORESIGHT_DDS=network``."""
    out = dict(env)
    if out.get("FORESIGHT_DDS", "loopback") == "network":
        out.pop(PROFILE_VARIABLE, None)
        out.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")
        return out
    out.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
    out[PROFILE_VARIABLE] = str(loopback_profile())
    return out
