"""An executive with a recording waits for its recorder before a goal's first event (volatile events).

Seen in the fresh-clone loop (2 of 7 runs): the demo session's recording began at event 15 of the
first tree, because the recorder had not been matched yet, and the reader then refused the tree
("comes before its parent").
"""

from __future__ import annotations

import threading
import time

from foresight_interfaces.msg import TaskTreeEvent
from foresight_ros.task_tree_publisher import TASK_TREE_QOS, TaskTreePublisher
from spun import SpunContext
from system import wait_until

TOPIC = "/task_tree_publisher_test/events"


def test_the_first_event_after_the_wait_reaches_a_recorder_that_came_late() -> None:
    with SpunContext("tree_source") as source, SpunContext() as late:
        publisher = TaskTreePublisher(source.node, TOPIC)
        assert not publisher.wait_for_subscriber("late_recorder", 0.3), "nobody subscribes yet"
        received: list[TaskTreeEvent] = []

        def subscribe() -> None:
            time.sleep(0.5)
            late.add_node("late_recorder").create_subscription(TaskTreeEvent, TOPIC, received.append, TASK_TREE_QOS)

        threading.Thread(target=subscribe).start()
        assert publisher.wait_for_subscriber("late_recorder", 30.0)
        publisher.publish(TaskTreeEvent(tree_id="real/1", path="transporting", sequence=0))
        wait_until(lambda: bool(received), 10.0)
        assert [e.path for e in received] == ["transporting"], "the first event was lost"


def test_it_knows_whether_any_subscriber_is_matched() -> None:
    """A projection worker publishes its runs' events only then (volatile: without one they reach no one)."""
    topic = "/task_tree_publisher_test/matched"
    with SpunContext("tree_source_matched") as source, SpunContext() as other:
        publisher = TaskTreePublisher(source.node, topic)
        assert not publisher.has_subscribers()
        other.add_node("matched_recorder").create_subscription(TaskTreeEvent, topic, lambda _: None, TASK_TREE_QOS)
        assert wait_until(publisher.has_subscribers, 30.0), "the subscriber was never matched"
