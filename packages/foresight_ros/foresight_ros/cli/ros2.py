"""``ros2`` for the pip environment, which has no ros2cli: the subcommands the project needs, with
the arguments and output of the real ones.

    ros2 node list
    ros2 topic list [-t]
    ros2 topic echo <topic> [<type>] [--once] [--qos-durability ...] [--qos-reliability ...] [--field f]
    ros2 param list [<node>] | get <node> <name> | set <node> <name> <value>
    ros2 service list [-t] | call <service> <type> [<values>]

``scripts/setup`` writes ``.venv/bin/ros2`` to run this module, so it is on PATH in the pip
environment only; a ROS install keeps its own ``ros2``. Errors are one line on stderr: exit 2 for
a malformed command line (as argparse does), 1 for what ros2 also refuses (a node, parameter,
service or type that is not there, values that do not fit, a parameter the node refuses).
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from collections.abc import Sequence
from typing import Any

from .ros2_values import (
    CliError,
    absolute_name,
    checked,
    convert_value,
    describe_parameter,
    interface_class,
    parameter_type_name,
    parameter_value,
    parse_values,
    select_field,
    set_message_fields,
    to_yaml,
)

_TARGET_WAIT = 5.0
"""Default seconds a command waits for the node, topic or service it names to be discovered."""


def _hidden(name: str) -> bool:
    return any(part.startswith("_") for part in name.split("/"))


def _add_discovery(parser: argparse.ArgumentParser, target: bool) -> None:
    parser.add_argument(
        "--spin-time",
        type=float,
        default=0.5,
        help="seconds to wait for discovery before listing (default 0.5; longer while the graph still changes)",
    )
    if target:
        parser.add_argument(
            "--timeout",
            type=float,
            default=_TARGET_WAIT,
            help=f"seconds to wait for the named node or service and its answer (default {_TARGET_WAIT:g})",
        )


def build_parser() -> argparse.ArgumentParser:
    """The command line: ``ros2 <command> <verb> ...``."""
    parser = argparse.ArgumentParser(prog="ros2", description="ros2 subset for the Foresight pip environment")
    commands = parser.add_subparsers(dest="command", required=True, metavar="command")

    node = commands.add_parser("node", help="nodes on the graph").add_subparsers(dest="verb", required=True)
    listing = node.add_parser("list", help="the nodes' full names")
    listing.add_argument("-a", "--all", action="store_true", help="hidden nodes too")
    _add_discovery(listing, target=False)

    topic = commands.add_parser("topic", help="topics").add_subparsers(dest="verb", required=True)
    listing = topic.add_parser("list", help="the topics' names")
    listing.add_argument("-t", "--show-types", action="store_true", help="with their types")
    listing.add_argument("--include-hidden-topics", action="store_true")
    _add_discovery(listing, target=False)
    echo = topic.add_parser("echo", help="print a topic's messages as YAML")
    echo.add_argument("topic_name")
    echo.add_argument(
        "message_type", nargs="?", help="e.g. foresight_interfaces/msg/BeliefState (default: the topic's)"
    )
    echo.add_argument("--once", action="store_true", help="print the first message and exit")
    echo.add_argument("--qos-durability", choices=["system_default", "transient_local", "volatile"])
    echo.add_argument("--qos-reliability", choices=["system_default", "reliable", "best_effort"])
    echo.add_argument("--qos-depth", type=int, default=10)
    echo.add_argument("--field", help="print only this field, e.g. robot_pose.position")
    echo.add_argument("-f", "--full-length", action="store_true", help="do not cut long strings and arrays")
    echo.add_argument("-l", "--truncate-length", type=int, default=128)
    echo.add_argument("--no-arr", action="store_true", help="print arrays' sizes, not their content")
    echo.add_argument("--no-str", action="store_true", help="print strings' lengths, not their content")
    echo.add_argument("--flow-style", action="store_true")
    echo.add_argument("--timeout", type=float, help="stop after this many seconds (with --once: exit 1 if none came)")

    param = commands.add_parser("param", help="node parameters").add_subparsers(dest="verb", required=True)
    listing = param.add_parser("list", help="parameter names of one node or of every node")
    listing.add_argument("node_name", nargs="?")
    listing.add_argument("--filter", help="only names matching this regular expression")
    listing.add_argument("--param-type", action="store_true", help="with their types")
    listing.add_argument("-a", "--include-hidden-nodes", action="store_true")
    _add_discovery(listing, target=True)
    get = param.add_parser("get", help="one parameter's value")
    get.add_argument("node_name")
    get.add_argument("parameter_name")
    get.add_argument("--hide-type", action="store_true", help="print the value alone")
    _add_discovery(get, target=True)
    put = param.add_parser("set", help="set one parameter (the value read as YAML)")
    put.add_argument("node_name")
    put.add_argument("parameter_name")
    put.add_argument("value")
    _add_discovery(put, target=True)

    service = commands.add_parser("service", help="services").add_subparsers(dest="verb", required=True)
    listing = service.add_parser("list", help="the services' names")
    listing.add_argument("-t", "--show-types", action="store_true", help="with their types")
    listing.add_argument("--include-hidden-services", action="store_true")
    _add_discovery(listing, target=False)
    call = service.add_parser("call", help="call a service once")
    call.add_argument("service_name")
    call.add_argument("service_type", help="e.g. foresight_interfaces/srv/Reset")
    call.add_argument("values", nargs="?", default="{}", help='the request as YAML, e.g. "{seed: 3}"')
    _add_discovery(call, target=True)
    return parser


def _print_names(entries: list[tuple[str, list[str]]], show_types: bool, hidden: bool) -> None:
    for name, types in entries:
        if hidden or not _hidden(name):
            print(f"{name} [{', '.join(types)}]" if show_types else name)


def _node_list(graph: Any, args: argparse.Namespace) -> int:
    graph.settle(args.spin_time)
    for name in graph.node_names(include_hidden=args.all):
        print(name)
    return 0


def _topic_list(graph: Any, args: argparse.Namespace) -> int:
    graph.settle(args.spin_time)
    _print_names(graph.topics(), args.show_types, args.include_hidden_topics)
    return 0


def _service_list(graph: Any, args: argparse.Namespace) -> int:
    graph.settle(args.spin_time)
    _print_names(graph.services(), args.show_types, args.include_hidden_services)
    return 0


def _topic_echo(graph: Any, args: argparse.Namespace) -> int:
    topic = absolute_name(args.topic_name)
    wait = _TARGET_WAIT if args.timeout is None else min(args.timeout, _TARGET_WAIT)
    given = interface_class(args.message_type, "msg") if args.message_type is not None else None
    types = graph.topic_types(topic, wait)  # also lets the publishers' QoS be discovered
    if given is not None:
        msg_type = given
    elif not types:
        raise CliError(f"Could not determine the type for the passed topic '{topic}' (not on the graph)")
    elif len(types) > 1:
        raise CliError(f"Cannot echo topic '{topic}', as it contains more than one type: {', '.join(types)}")
    else:
        msg_type = interface_class(types[0], "msg")
    truncate = None if args.full_length else args.truncate_length
    durability = None if args.qos_durability in (None, "system_default") else args.qos_durability
    reliability = None if args.qos_reliability in (None, "system_default") else args.qos_reliability
    qos = graph.publisher_qos(topic, reliability, durability, args.qos_depth)

    def show(msg: Any) -> None:
        shown = convert_value(select_field(msg, args.field) if args.field else msg, truncate, args.no_arr, args.no_str)
        sys.stdout.write(to_yaml(shown, args.flow_style) + "---\n")
        sys.stdout.flush()

    try:
        count = graph.echo(msg_type, topic, qos, show, once=args.once, timeout=args.timeout)
    except KeyboardInterrupt:
        return 0
    if args.once and count == 0:
        raise CliError(f"No message on {topic} within {args.timeout:g} s")
    return 0


def _param_list(graph: Any, args: argparse.Namespace) -> int:
    pattern = re.compile(args.filter) if args.filter else None
    if args.node_name:
        nodes = [graph.require_node(args.node_name, args.timeout)]
    else:
        graph.settle(args.spin_time)
        nodes = graph.node_names(include_hidden=args.include_hidden_nodes)
    for node in nodes:
        try:
            names = graph.list_parameters(node, args.timeout)
        except CliError as e:
            if args.node_name:
                raise
            print(f"Exception while calling service of node '{node}': {e}", file=sys.stderr)
            continue
        names = [n for n in names if pattern is None or pattern.search(n)]
        types = graph.get_parameters(node, names, args.timeout) if args.param_type and names else []
        if not args.node_name:
            print(f"{node}:")
        for index, name in enumerate(names):
            print(f"  {name} (type: {parameter_type_name(types[index])})" if types else f"  {name}")
    return 0


def _param_get(graph: Any, args: argparse.Namespace) -> int:
    node = graph.require_node(args.node_name, args.timeout)
    values = graph.get_parameters(node, [args.parameter_name], args.timeout)
    if not values or values[0].type == 0:  # PARAMETER_NOT_SET
        raise CliError(f"Parameter not set: {node} has no parameter '{args.parameter_name}'")
    print(describe_parameter(values[0], args.hide_type))
    return 0


def _param_set(graph: Any, args: argparse.Namespace) -> int:
    node = graph.require_node(args.node_name, args.timeout)
    result = graph.set_parameter(node, args.parameter_name, parameter_value(args.value), args.timeout)
    if not result.successful:
        raise CliError("Setting parameter failed" + (f": {result.reason}" if result.reason else ""))
    print("Set parameter successful" + (f": {result.reason}" if result.reason else ""))
    return 0


def _service_call(graph: Any, args: argparse.Namespace) -> int:
    service = absolute_name(args.service_name)
    srv_type = interface_class(args.service_type, "srv")
    request = checked(srv_type.Request)
    set_message_fields(request, parse_values(args.values))
    wanted = f"{srv_type.__module__.split('.')[0]}/srv/{srv_type.__name__}"
    served = graph.service_types(service, min(args.timeout, _TARGET_WAIT))
    if served and wanted not in served:
        raise CliError(f"Service {service} is served with type {', '.join(served)}, not {wanted}")
    if not served:
        print("waiting for service to become available...", flush=True)
    print(f"requester: making request: {request!r}\n", flush=True)
    response = graph.call(srv_type, service, request, args.timeout)
    print(f"response:\n{response!r}\n")
    return 0


_VERBS = {
    ("node", "list"): _node_list,
    ("topic", "list"): _topic_list,
    ("topic", "echo"): _topic_echo,
    ("param", "list"): _param_list,
    ("param", "get"): _param_get,
    ("param", "set"): _param_set,
    ("service", "list"): _service_list,
    ("service", "call"): _service_call,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Run one ``ros2`` command: its exit status."""
    args = build_parser().parse_args(argv)
    verb = _VERBS[(args.command, args.verb)]
    from .ros2_graph import graph

    try:
        with graph() as g:
            return verb(g, args)
    except CliError as e:
        print(f"ros2 {args.command} {args.verb}: {e}", file=sys.stderr)
        return e.code
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # e.g. `ros2 topic echo /x | head`: the reader left, as ros2 ends quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    sys.exit(main())
