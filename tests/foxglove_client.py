"""A minimal Foxglove WebSocket client for tests (websocket-client): advertise, subscribe, message data, time."""

from __future__ import annotations

import json
import struct
import time
from typing import Any

import websocket

SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]
_MESSAGE_DATA = 1
_TIME = 2


class FoxgloveClient:
    """Connects to ``ws://host:port``; collects advertised channels; receives subscribed messages."""

    def __init__(self, url: str, timeout: float = 10.0) -> None:
        """Connect, retrying while the server is not listening yet (for up to ``timeout`` s)."""
        deadline = time.monotonic() + timeout
        while True:
            try:
                self.ws = websocket.create_connection(url, subprotocols=SUBPROTOCOLS, timeout=timeout)
                break
            except ConnectionRefusedError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
        self.server_info: dict[str, Any] | None = None
        self.channels: dict[str, dict[str, Any]] = {}
        self._subscriptions: dict[int, str] = {}
        self.messages: list[tuple[str, int, bytes]] = []
        self.times: list[int] = []
        """The server's time broadcasts (ns), in order (with the ``time`` capability)."""

    def _receive(self, deadline: float) -> None:
        self.ws.settimeout(max(0.05, deadline - time.monotonic()))
        try:
            frame = self.ws.recv()
        except websocket.WebSocketTimeoutException:
            return
        if isinstance(frame, bytes):
            if frame and frame[0] == _MESSAGE_DATA:
                subscription, log_time = struct.unpack_from("<IQ", frame, 1)
                self.messages.append((self._subscriptions[subscription], log_time, frame[13:]))
            elif frame and frame[0] == _TIME:
                self.times.append(struct.unpack_from("<Q", frame, 1)[0])
            return
        message = json.loads(frame)
        if message.get("op") == "serverInfo":
            self.server_info = message
        elif message.get("op") == "advertise":
            for channel in message["channels"]:
                self.channels[channel["topic"]] = channel
        elif message.get("op") == "unadvertise":
            gone = set(message["channelIds"])
            self.channels = {t: c for t, c in self.channels.items() if c["id"] not in gone}

    def wait_for_channel(self, topic: str, timeout: float = 20.0) -> dict[str, Any]:
        """The advertisement of ``topic``, once it came."""
        deadline = time.monotonic() + timeout
        while topic not in self.channels and time.monotonic() < deadline:
            self._receive(deadline)
        assert topic in self.channels, f"{topic} was not advertised; channels: {sorted(self.channels)}"
        return self.channels[topic]

    def subscribe(self, topic: str) -> None:
        """Subscribe to the channel of ``topic``."""
        subscription = len(self._subscriptions) + 1
        self._subscriptions[subscription] = topic
        channel = self.channels[topic]["id"]
        self.ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": subscription, "channelId": channel}]}))

    def wait_for_message(self, topic: str, timeout: float = 20.0, after: int = 0) -> bytes:
        """The payload of the ``after``-th (from 0) message received on ``topic``."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            received = [data for t, _, data in self.messages if t == topic]
            if len(received) > after:
                return received[after]
            self._receive(deadline)
        raise AssertionError(f"no message {after} on {topic} within {timeout} s")

    def receive_for(self, seconds: float) -> None:
        """Take in whatever arrives for ``seconds``."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self._receive(deadline)

    def close(self) -> None:
        self.ws.close()
