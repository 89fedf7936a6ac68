"""Where DDS may talk: loopback only by default, named interfaces for workers on other hosts.

``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` limits discovery but not binding: Fast DDS then still
opens sockets on 0.0.0.0 and on the external address. The shipped profile
``config/fastdds_loopback.xml`` (shared memory plus UDPv4 bound to 127.0.0.1) binds every socket
to loopback, and works only with the discovery range unset. ``FORESIGHT_DDS=network`` is the
switch for projection workers on other hosts: discovery over the subnet, with Fast DDS's own
transports (every interface) or, with ``FORESIGHT_DDS_PROFILE``, the profile that file names,
e.g. one from :func:`network_profile` that binds every socket to the addresses of the link to the
other hosts (``python -m foresight_ros.dds --interface 10.0.0.5 > foresight_network.xml``).
"""

from __future__ import annotations

import argparse
import ipaddress
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

__all__ = [
    "LOOPBACK_PROFILE",
    "NETWORK_PROFILE_VARIABLE",
    "PROFILE_VARIABLE",
    "dds_environment",
    "loopback_profile",
    "main",
    "network_profile",
]

PROFILE_VARIABLE = "FASTRTPS_DEFAULT_PROFILES_FILE"
"""The variable Fast DDS 2.x reads (``FASTDDS_DEFAULT_PROFILES_FILE`` is ignored by 2.14)."""
NETWORK_PROFILE_VARIABLE = "FORESIGHT_DDS_PROFILE"
"""A Fast DDS profile file for ``FORESIGHT_DDS=network``; unset: Fast DDS's defaults."""

LOOPBACK_PROFILE = "fastdds_loopback.xml"

PEER_PARTICIPANTS = 32
"""Participants per peer address (``ROS_STATIC_PEERS``) that discovery tries (Fast DDS's
``maxInitialPeersRange``, 4 by default): a host runs one per node process, the robot's more than 4."""


def loopback_profile() -> Path:
    """The installed loopback profile (``share/foresight_ros/config``), else the source tree's."""
    try:
        installed: Path | None = Path(get_package_share_directory("foresight_ros")) / "config" / LOOPBACK_PROFILE
    except PackageNotFoundError:
        installed = None
    if installed is not None and installed.is_file():
        return installed
    return Path(__file__).resolve().parents[1] / "config" / LOOPBACK_PROFILE


def dds_environment(env: Mapping[str, str]) -> dict[str, str]:
    """``env`` with Foresight's DDS settings: loopback-only unless ``FORESIGHT_DDS=network``.

    On the network, :data:`NETWORK_PROFILE_VARIABLE` names the profile, if any, and
    ``ROS_AUTOMATIC_DISCOVERY_RANGE`` is ``SUBNET`` unless set (``ROS_STATIC_PEERS`` then adds peers).
    """
    out = dict(env)
    if out.get("FORESIGHT_DDS", "loopback") == "network":
        profile = out.get(NETWORK_PROFILE_VARIABLE, "")
        if profile:
            out[PROFILE_VARIABLE] = profile
        else:
            out.pop(PROFILE_VARIABLE, None)
        out.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET")
        return out
    out.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)
    out[PROFILE_VARIABLE] = str(loopback_profile())
    return out


def network_profile(interfaces: Sequence[str]) -> str:
    """A Fast DDS profile: UDPv4 bound to ``interfaces`` (IPv4 addresses of this host) only, no
    shared memory; discovery by multicast on them, or by unicast to ``ROS_STATIC_PEERS``.

    The lease is the loopback profile's (``foresight_ros.cli.action_client.LOST_BOUND`` rests on it).
    Raises ValueError for an address that is not IPv4, or for none.
    """
    if not interfaces:
        raise ValueError("a network profile needs at least one interface address")
    own = [str(ipaddress.IPv4Address(a)) for a in interfaces]
    whitelist = "".join(f"\n        <address>{a}</address>" for a in own)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<!-- Foresight on the network: UDPv4 on {", ".join(own)} only (foresight_ros.dds.network_profile). -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>foresight_udp_network</transport_id>
      <type>UDPv4</type>
      <maxInitialPeersRange>{PEER_PARTICIPANTS}</maxInitialPeersRange>
      <interfaceWhiteList>{whitelist}
      </interfaceWhiteList>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="foresight_network" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseDuration><sec>20</sec></leaseDuration>
          <leaseAnnouncement><sec>3</sec></leaseAnnouncement>
        </discovery_config>
      </builtin>
      <userTransports>
        <transport_id>foresight_udp_network</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
"""


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m foresight_ros.dds --interface ADDR [--interface ADDR ...]``: print a network profile."""
    parser = argparse.ArgumentParser(
        prog="python -m foresight_ros.dds",
        description="Print a Fast DDS profile for FORESIGHT_DDS=network that binds to the given addresses only.",
    )
    parser.add_argument("--interface", action="append", required=True, help="an IPv4 address of this host")
    args = parser.parse_args(argv)
    try:
        print(network_profile(args.interface), end="")
    except ValueError as error:
        parser.error(str(error))
    return 0


if __name__ == "__main__":
    sys.exit(main())
