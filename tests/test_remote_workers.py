"""A projection worker on another host: in a network namespace of its own, reached over veth links.

The test makes network namespaces joined by veth pairs (private addresses that exist only in them):
"robot" runs the executive, pr2_motion, perception and the goal's client, "far" the only projection
worker, either on one link with the robot (discovery by multicast) or on another subnet behind a
namespace that routes unicast only (discovery through ``ROS_STATIC_PEERS``). Those processes run
with ``FORESIGHT_DDS=network`` and a profile that binds DDS to their own address
(:func:`foresight_ros.dds.network_profile`, no shared memory), so the worker is reachable only over
the links; every other process keeps the loopback profile. The namespaces, the links and the
processes are removed whatever happens. Without network namespaces (not root, no ``ip``) these
tests are skipped and say why; the profile's own tests need none.
"""

from __future__ import annotations

import ipaddress
import json
import os
import re
import shutil
import subprocess
import time
from collections.abc import Iterator
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

import pytest
from foresight_ros.dds import (
    NETWORK_PROFILE_VARIABLE,
    PROFILE_VARIABLE,
    dds_environment,
    loopback_profile,
    network_profile,
)
from foresight_ros.dds import main as dds_main
from foresight_ros.launcher import NodeSet, die_with_parent, executable
from foresight_ros.system_nodes import SystemOptions, system_nodes

IP = shutil.which("ip")
NAME = re.compile(r"fs[rfx]-(\d+)$")
"""The namespaces this test makes: ``fsr-<pid>`` (robot), ``fsf-<pid>`` (far), ``fsx-<pid>`` (a router),
with the pid of the pytest run."""
WORKER = "far"
GOAL_TIMEOUT = 150.0
"""s the goal may take (the cup with 4 projection runs: 5 s on an idle machine)."""
READY_TIMEOUT = 60.0
"""s the worker and the executive may each take to come up on a loaded machine (both within
pytest's 300 s per test, with the goal)."""


@dataclass(frozen=True)
class Link:
    """The robot's and the far worker's namespaces, each with its address, and the peers they are
    told (``ROS_STATIC_PEERS``; ``""``: discovery by multicast)."""

    robot: str
    far: str
    robot_address: str
    far_address: str
    peers: str = ""

    def runner(self, namespace: str) -> list[str]:
        """The command prefix that runs a process in ``namespace``."""
        assert IP is not None
        return [IP, "netns", "exec", namespace]


def _ip(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    assert IP is not None
    return subprocess.run([IP, *args], capture_output=True, text=True, timeout=30, check=check)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _remove_stale_namespaces() -> None:
    """Delete namespaces left by an earlier run of this test whose process is gone (killed before its cleanup)."""
    for line in _ip("netns", "list", check=False).stdout.splitlines():
        name = line.split()[0] if line.split() else ""
        match = NAME.match(name)
        if match and not _alive(int(match.group(1))):
            _ip("netns", "delete", name, check=False)


def _join(a: str, a_device: str, a_address: str, b: str, b_device: str, b_address: str) -> None:
    """A veth pair from namespace ``a`` to ``b``, both ends up with their /24 addresses, and loopback up.

    Both ends are made inside the namespaces: the default namespace never has them."""
    _ip("link", "add", a_device, "netns", a, "type", "veth", "peer", b_device, "netns", b)
    for namespace, device, address in ((a, a_device, a_address), (b, b_device, b_address)):
        _ip("-n", namespace, "address", "add", f"{address}/24", "dev", device)
        _ip("-n", namespace, "link", "set", "lo", "up")
        _ip("-n", namespace, "link", "set", device, "up")


def _build(topology: str, pid: int, created: list[str]) -> Link:
    """The namespaces of ``topology`` (each name appended to ``created`` once made) and their links.

    ``one-link``: robot and far on one veth link, discovery by multicast. ``routed``: each on its own
    subnet, joined by a third namespace that forwards unicast only, so discovery needs the static peers.
    """
    names = [f"fsr-{pid}", f"fsf-{pid}"] + ([f"fsx-{pid}"] if topology == "routed" else [])
    for namespace in names:
        added = _ip("netns", "add", namespace, check=False)
        if added.returncode != 0:
            pytest.skip(f"this machine does not allow network namespaces: {added.stderr.strip()}")
        created.append(namespace)
    entered = _ip("netns", "exec", names[0], "true", check=False)
    if entered.returncode != 0:
        pytest.skip(f"this machine does not let processes enter a network namespace: {entered.stderr.strip()}")
    robot, far = names[:2]
    subnet = pid % 120 * 2 + 1  # 10.213.<subnet>.0/24 and, routed, the next one
    if topology == "one-link":
        link = Link(robot, far, f"10.213.{subnet}.1", f"10.213.{subnet}.2")
        _join(robot, "veth-robot", link.robot_address, far, "veth-far", link.far_address)
        return link
    router = names[2]
    near, away = f"10.213.{subnet}", f"10.213.{subnet + 1}"
    link = Link(robot, far, f"{near}.1", f"{away}.2", peers=f"{near}.1;{away}.2")
    _join(robot, "veth-robot", link.robot_address, router, "veth-to-robot", f"{near}.254")
    _join(far, "veth-far", link.far_address, router, "veth-to-far", f"{away}.254")
    _ip("netns", "exec", router, "sh", "-c", "echo 1 > /proc/sys/net/ipv4/ip_forward")
    _ip("-n", robot, "route", "add", f"{away}.0/24", "via", f"{near}.254")
    _ip("-n", far, "route", "add", f"{near}.0/24", "via", f"{away}.254")
    return link


@pytest.fixture(scope="module", params=["one-link", "routed"])
def link(request: pytest.FixtureRequest) -> Iterator[Link]:
    """The namespaces and links of one topology (:func:`_build`); deleted on exit, whatever happens."""
    if IP is None:
        pytest.skip("no `ip` command (iproute2): cannot make network namespaces")
    _remove_stale_namespaces()
    created: list[str] = []
    try:
        yield _build(request.param, os.getpid(), created)
    finally:
        for namespace in created:
            # a link goes with its namespace only once no process is left in it: delete it now
            for device in ("veth-robot", "veth-far"):
                _ip("-n", namespace, "link", "delete", device, check=False)
            _ip("netns", "delete", namespace, check=False)


def _network_env(profile_dir: Path, name: str, address: str, peers: str) -> dict[str, str]:
    """This process's environment with DDS on the network, bound to ``address`` only, told ``peers``."""
    profile = profile_dir / f"fastdds_{name}.xml"
    profile.write_text(network_profile([address]))
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_STATIC_PEERS", "ROS_AUTOMATIC_DISCOVERY_RANGE")}
    env.update({"FORESIGHT_DDS": "network", NETWORK_PROFILE_VARIABLE: str(profile)})
    if peers:
        env["ROS_STATIC_PEERS"] = peers
    return env


def _wait_for_line(path: Path, text: str, timeout: float, nodes: list[NodeSet]) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if path.is_file() and text in path.read_text(errors="replace"):
            return
        dead = [n.name for s in nodes for n in s.dead()]
        assert not dead, f"{', '.join(dead)} exited; logs in {path.parent.parent}"
        time.sleep(0.2)
    raise AssertionError(f"no {text!r} in {path} after {timeout:.0f} s")


def _udp_addresses(pid: int) -> set[str]:
    """The local addresses of every UDP socket in ``pid``'s network namespace."""
    addresses: set[str] = set()
    for line in Path(f"/proc/{pid}/net/udp").read_text().splitlines()[1:]:
        host = line.split()[1].split(":")[0]
        addresses.add(str(ipaddress.IPv4Address(bytes.fromhex(host)[::-1])))
    return addresses


def _json_result(output: str) -> dict[str, Any]:
    """The transport CLI's ``--json`` result: the lines from the one that is ``{`` (after its progress lines)."""
    lines = output.splitlines()
    assert "{" in lines, f"no JSON result in the client's output: {output[-2000:]}"
    result: dict[str, Any] = json.loads("\n".join(lines[lines.index("{") :]))
    return result


@dataclass(frozen=True)
class Served:
    """What the system with the far worker did: the goal's result (the transport CLI's JSON), where
    the worker and the executive ran, and the addresses of the UDP sockets in the worker's namespace."""

    result: dict[str, Any]
    worker_namespace: str
    executive_namespace: str
    worker_addresses: set[str]


def _pid(nodes: NodeSet, name: str) -> int:
    return next(n.popen.pid for n in nodes.nodes if n.name == name)


@pytest.fixture(scope="module")
def served(link: Link, tmp_path_factory: pytest.TempPathFactory) -> Served:
    """The cup transported with 4 projection runs, all on the far worker; the processes stop before the tests look."""
    logs = tmp_path_factory.mktemp("remote_workers")
    robot_env = _network_env(logs, "robot", link.robot_address, link.peers)
    robot = NodeSet(logs / "robot", robot_env, runner=link.runner(link.robot))
    far = NodeSet(logs / "far", _network_env(logs, "far", link.far_address, link.peers), runner=link.runner(link.far))
    worker = f"projection_world_{WORKER}"
    # Reality equal to the model and knowledge-order candidates (as in test_projection): the cup's
    # first groundings fail, so only a projection that worked gets it there at the first try.
    options = SystemOptions(workers=1, seed=0, projection_runs=4, reality="ideal", candidate_order="fixed")
    with robot.running(), far.running():
        for node in system_nodes(options):
            if node.executable == "projection_world":
                far.launch(replace(node, name=worker, parameters={**node.parameters, "worker": WORKER}))
            elif node.executable == "executive":
                robot.launch(replace(node, parameters={**node.parameters, "projection_workers": [WORKER]}))
            else:
                robot.launch(node)
        _wait_for_line(far.log_dir / f"{worker}.log", f"projection world {WORKER} ready", READY_TIMEOUT, [robot, far])
        _wait_for_line(robot.log_dir / "executive.log", "executive ready", READY_TIMEOUT, [robot, far])
        client = [*link.runner(link.robot), str(executable("transport")), "cup", "--to", "table", "--runs", "4"]
        client += ["--json", "--timeout", str(GOAL_TIMEOUT)]
        # subprocess.run kills the client if it outlives its deadline
        done = subprocess.run(
            die_with_parent(client),
            env=dds_environment(robot_env),
            check=False,
            capture_output=True,
            text=True,
            timeout=GOAL_TIMEOUT + 20,
        )
        (logs / "transport.log").write_text(done.stdout + done.stderr)
        assert done.returncode in (0, 1), f"transport exited {done.returncode}: {done.stderr.strip()}; logs in {logs}"
        worker_pid, executive_pid = _pid(far, worker), _pid(robot, "executive")
        served = Served(
            _json_result(done.stdout),
            _ip("netns", "identify", str(worker_pid)).stdout.strip(),
            _ip("netns", "identify", str(executive_pid)).stdout.strip(),
            _udp_addresses(worker_pid),
        )
    return served


@pytest.mark.system
def test_the_far_worker_serves_every_projected_run(served: Served) -> None:
    result = served.result
    assert len(result["projection"]) == 4, result
    assert {r["worker"] for r in result["projection"]} == {WORKER}
    assert "without projection" not in result["message"]


@pytest.mark.system
def test_the_goal_succeeds_with_the_far_workers_choice(served: Served) -> None:
    """Reality being the model, the projected choice succeeds at the first try (the default groundings fail)."""
    result = served.result
    assert result["success"], result["message"]
    chosen = [r for r in result["projection"] if r["chosen"]]
    assert len(chosen) == 1 and chosen[0]["success"]
    assert result["failures"] == 0, result["failure_types"]


@pytest.mark.system
def test_the_worker_is_in_its_namespace_and_bound_to_its_end_of_the_link(served: Served, link: Link) -> None:
    assert served.worker_namespace == link.far
    assert served.executive_namespace == link.robot
    unicast = {a for a in served.worker_addresses if not ipaddress.IPv4Address(a).is_multicast}
    assert unicast == {link.far_address}, served.worker_addresses


def test_a_network_profile_binds_udp_to_the_given_addresses_only() -> None:
    profile = ElementTree.fromstring(network_profile(["10.0.0.5", "192.168.1.7"]))
    ns = {"f": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}
    transports = profile.findall("f:transport_descriptors/f:transport_descriptor", ns)
    assert [t.findtext("f:type", namespaces=ns) for t in transports] == ["UDPv4"]  # no shared memory
    assert [a.text for a in transports[0].findall("f:interfaceWhiteList/f:address", ns)] == ["10.0.0.5", "192.168.1.7"]
    rtps = profile.find("f:participant/f:rtps", ns)
    assert rtps is not None and rtps.findtext("f:useBuiltinTransports", namespaces=ns) == "false"
    assert rtps.findtext("f:builtin/f:discovery_config/f:leaseDuration/f:sec", namespaces=ns) == "20"
    for wrong in ([], ["eth0"], ["::1"]):
        with pytest.raises(ValueError):
            network_profile(wrong)


def test_the_network_profile_is_used_on_the_network_only(tmp_path: Path) -> None:
    profile = str(tmp_path / "network.xml")
    network = dds_environment({"FORESIGHT_DDS": "network", NETWORK_PROFILE_VARIABLE: profile})
    assert network[PROFILE_VARIABLE] == profile and network["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    assert PROFILE_VARIABLE not in dds_environment({"FORESIGHT_DDS": "network", PROFILE_VARIABLE: "/x.xml"})
    loopback = dds_environment({NETWORK_PROFILE_VARIABLE: profile, "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET"})
    assert loopback[PROFILE_VARIABLE] == str(loopback_profile()) and "ROS_AUTOMATIC_DISCOVERY_RANGE" not in loopback


def test_the_profile_command_prints_the_profile(capsys: pytest.CaptureFixture[str]) -> None:
    assert dds_main(["--interface", "10.0.0.5"]) == 0
    assert capsys.readouterr().out == network_profile(["10.0.0.5"])
    with pytest.raises(SystemExit):
        dds_main(["--interface", "eth0"])
