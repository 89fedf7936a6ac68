"""The reality replica in the node table: two more nodes under ``replica`` only when asked for."""

from __future__ import annotations

import pytest
from foresight_ros.channels import REAL, REPLICA, REPLICA_NAMESPACE, replica_name
from foresight_ros.system_nodes import LAUNCH_ARGUMENTS, SystemOptions, options_from_launch, ros_args, system_nodes


def test_a_normal_system_has_no_replica() -> None:
    nodes = system_nodes(SystemOptions())
    assert all(n.namespace == "" for n in nodes)
    assert all("replica" not in n.parameters for n in nodes)


@pytest.mark.parametrize("namespace", ["", "/robot1"])
def test_the_replica_is_a_pr2_motion_and_a_perception_stub_in_its_namespace(namespace: str) -> None:
    options = SystemOptions(reality_replica=True, namespace=namespace, seed=4, reality="noise", layout_seed=2)
    nodes = system_nodes(options)
    normal = {n.executable: n for n in system_nodes(SystemOptions(namespace=namespace, seed=4, reality="noise"))}
    replica = [n for n in nodes if n.namespace.endswith(f"/{REPLICA_NAMESPACE}")]
    assert [n.executable for n in replica] == ["pr2_motion", "perception_stub"]
    for node in replica:
        assert node.namespace == f"{namespace}/{REPLICA_NAMESPACE}"
        assert node.parameters["replica"] is True
        assert node.remappings == normal[node.executable].remappings  # /clock, /tf into its namespace
        for name in ("scenario", "seed", "reality"):
            assert node.parameters[name] == normal[node.executable].parameters[name]
    motion = replica[0]
    assert motion.parameters["state_file"] == "" and motion.parameters["layout_seed"] == 2
    assert "-p" in ros_args(motion) and "state_file:=''" in ros_args(motion)  # rcl refuses "state_file:="
    assert [n for n in nodes if n not in replica] == system_nodes(
        SystemOptions(namespace=namespace, seed=4, reality="noise", layout_seed=2)
    )


def test_the_launch_argument_and_the_channels() -> None:
    assert "reality_replica" in {a.name for a in LAUNCH_ARGUMENTS}
    assert options_from_launch({"reality_replica": "true"}).reality_replica
    assert not options_from_launch({}).reality_replica
    assert REPLICA.motion_service("navigate") == "replica/pr2/navigate"
    assert REPLICA.perception_service("detect") == "replica/perception/detect"
    assert REPLICA.motion == replica_name(REAL.motion)
    with pytest.raises(ValueError, match="absolute"):
        replica_name("/clock")
