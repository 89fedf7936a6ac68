"""The one place where ROS messages meet Foresight's domain types, one module per kind of message.

- :mod:`~foresight_ros.conversions.geometry`: poses, stamps, covariances;
- :mod:`~foresight_ros.conversions.belief`: beliefs, detections, furniture;
- :mod:`~foresight_ros.conversions.task_tree`: task-tree events and snapshots;
- :mod:`~foresight_ros.conversions.projection`: projection jobs (a worker's ``Project`` request);
- :mod:`~foresight_ros.conversions.action_results`: parameters, object rows, Transport and SetTable results.
"""

from __future__ import annotations

from .action_results import (
    key_values,
    object_row_from_msg,
    object_row_to_msg,
    projection_runs_to_msgs,
    set_table_result_to_msg,
    transport_result_to_msg,
)
from .belief import (
    belief_from_msg,
    belief_to_msg,
    detection_from_msg,
    detection_to_msg,
    furniture_from_msgs,
    furniture_to_msgs,
)
from .geometry import (
    covariance_from_msg,
    covariance_to_msg,
    pose_from_msg,
    pose_from_stamped,
    pose_to_msg,
    pose_to_point_stamped,
    pose_to_stamped,
    seconds_to_stamp,
    stamp_to_seconds,
)
from .projection import job_from_request, job_to_request
from .task_tree import STATUS_CODES, event_from_msg, event_to_msg, tree_from_snapshot, tree_to_snapshot

__all__ = [
    "STATUS_CODES",
    "belief_from_msg",
    "belief_to_msg",
    "covariance_from_msg",
    "covariance_to_msg",
    "detection_from_msg",
    "detection_to_msg",
    "event_from_msg",
    "event_to_msg",
    "furniture_from_msgs",
    "furniture_to_msgs",
    "job_from_request",
    "job_to_request",
    "key_values",
    "object_row_from_msg",
    "object_row_to_msg",
    "pose_from_msg",
    "pose_from_stamped",
    "pose_to_msg",
    "pose_to_point_stamped",
    "pose_to_stamped",
    "projection_runs_to_msgs",
    "seconds_to_stamp",
    "set_table_result_to_msg",
    "stamp_to_seconds",
    "transport_result_to_msg",
    "tree_from_snapshot",
    "tree_to_snapshot",
]
