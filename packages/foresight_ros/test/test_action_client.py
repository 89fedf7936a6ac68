"""The goal client keeps every answer, even one taken by the executor before the request is recorded.

rclpy 7.1.6's ``ActionClient`` records a request's sequence number only after sending it, so an
answer the executor thread takes in between is dropped (ros2/rclpy#1123). The tests make that
window certain: the client's handle holds ``send_goal_request`` back until the answer has been
taken, then lets the client record the request.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from typing import Any

import pytest
from foresight_interfaces.action import Transport
from foresight_ros.cli.action_client import LockedActionClient
from rclpy.action import ActionClient, ActionServer
from spun import SpunContext

ACTION = "/action_client_test/transport"


class _AnswerFirst:
    """The client's rcl handle, whose goal requests return only once their answer has been taken."""

    def __init__(self, handle: Any) -> None:
        self._handle = handle
        self._taken = threading.Event()

    def send_goal_request(self, request: Any) -> Any:
        self._taken.clear()
        sequence = self._handle.send_goal_request(request)
        assert self._taken.wait(20.0), "the server never answered"
        time.sleep(0.5)  # rclpy's client has dropped the taken answer by now; ours waits for its lock
        return sequence

    def take_goal_response(self, *args: Any) -> Any:
        taken = self._handle.take_goal_response(*args)
        if taken is not None:
            self._taken.set()
        return taken

    def __getattr__(self, name: str) -> Any:
        return getattr(self._handle, name)


@pytest.fixture(scope="module")
def server() -> Iterator[None]:
    spun = SpunContext("action_client_test_server")

    def execute(handle: Any) -> Transport.Result:
        handle.succeed()
        return Transport.Result(success=True, message="done")

    ActionServer(spun.node, Transport, ACTION, execute)
    try:
        yield
    finally:
        spun.close()


def _goal_answered(client_type: type[ActionClient]) -> bool:
    """Send one goal through ``client_type`` with the race window forced open; True if it is answered."""
    spun = SpunContext("action_client_test_client")
    try:
        client = client_type(spun.node, Transport, ACTION)
        assert client.wait_for_server(timeout_sec=60.0), "no test action server"
        time.sleep(0.5)  # as send_goal does: seeing the server is only our side of discovery
        client._client_handle = _AnswerFirst(client._client_handle)
        answered = threading.Event()
        future = client.send_goal_async(Transport.Goal(object_type="cup", target_location="table"))
        future.add_done_callback(lambda _f: answered.set())
        if not answered.wait(5.0):
            return False
        handle = future.result()
        assert handle.accepted
        result = handle.get_result_async()
        done = threading.Event()
        result.add_done_callback(lambda _f: done.set())
        assert done.wait(20.0), "no result"
        assert result.result().result.message == "done"
        return True
    finally:
        spun.close()


def test_the_locked_client_keeps_an_answer_taken_before_the_request_was_recorded(server: None) -> None:
    assert _goal_answered(LockedActionClient)


def test_rclpy_s_own_client_still_loses_it(server: None) -> None:
    """The reason for the workaround; when this fails, rclpy has the fix and the lock can go."""
    assert not _goal_answered(ActionClient)
