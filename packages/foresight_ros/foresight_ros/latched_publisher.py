"""A latched (transient-local, depth 1) topic whose message is built only when someone will get it.

While the topic has no subscriber, :meth:`LatchedPublisher.publish` keeps the function that builds
the message (it must build from a snapshot: it may run later, on another thread); the first
subscriber to match gets the latest one, built then. A subscriber that joins late so gets what the
latched history would have given it, and a state published after every motion (the stand-in's
ground truth) costs nothing while nobody listens.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any, Generic, TypeVar

from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node

from .channels import LATCHED

__all__ = ["LatchedPublisher"]

_Msg = TypeVar("_Msg")


class LatchedPublisher(Generic[_Msg]):
    """One latched topic of ``msg_type``; its messages built for subscribers only."""

    def __init__(self, node: Node, msg_type: type[_Msg], topic: str) -> None:
        events = PublisherEventCallbacks(matched=self._matched)
        self._publisher = node.create_publisher(msg_type, topic, LATCHED, event_callbacks=events)
        self._lock = threading.Lock()
        self._pending: Callable[[], _Msg] | None = None

    def publish(self, build: Callable[[], _Msg]) -> bool:
        """Publish ``build()`` now if anyone subscribes, else keep ``build`` for the first who does; whether it sent."""
        with self._lock:
            if self._publisher.get_subscription_count() == 0:
                self._pending = build
                return False
            self._pending = None
            self._publisher.publish(build())
            return True

    def _matched(self, status: Any) -> None:
        """A subscriber matched (rmw's matched status): the kept message goes out."""
        if status.current_count_change <= 0:
            return
        with self._lock:
            build, self._pending = self._pending, None
            if build is not None:
                self._publisher.publish(build())
