# One state change of one task in a task tree; carries the task's full state after the change.
# Mirrors foresight.task_tree's plain-data event 1:1 (see packages/foresight/README.md).

uint8 STATUS_CREATED=0
uint8 STATUS_RUNNING=1
uint8 STATUS_SUCCEEDED=2
uint8 STATUS_FAILED=3
uint8 STATUS_EVAPORATED=4

# When the change happened.
builtin_interfaces/Time stamp
# Which tree: "real/<goal>" for the robot, "projection/<worker>/<run>" for projected runs.
string tree_id
# Per tree, from 0, without gaps: a consumer can tell when it missed an event.
uint64 sequence
# Unique path of the task, e.g. "transporting/fetching/picking-up"; "" parent for the root.
string path
string parent_path
uint32 child_index
# Task name, usually the action type.
string name
uint8 status
# Designators as JSON plain data (before and after grounding; "" when absent).
string description_json
string grounded_description_json
# The task's parameters as a JSON object.
string parameters_json
# Kebab-case PlanFailure name (Table I or high level), "" if none.
string failure_type
string failure_message
# Seconds since the epoch of the tree's clock; NaN while not yet set.
float64 created_at
float64 started_at
float64 ended_at
