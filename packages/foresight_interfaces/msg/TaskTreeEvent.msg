# One state change of one task in a task tree; carries the task's full state after the change.
# Mirrors foresight.task_tree's plain-data event 1:1 (see packages/foresight/README.md).

uint8 STATUS_CREATED=0
uint8 STATUS_RUNNING=1
uint8 STATUS_SUCCEEDED=2
uint8 STATUS_FAILED=3
uint8 STATUS_EVAPORATED=4

# When the change happened, on the tree's clock (the same time as created_at/started_at/ended_at).
builtin_interfaces/Time stamp
# Which tree: "real/<n>" for the executive's n-th goal (from 1); "projection/<n>-<k>/<run>" for a
# projected run made for the goal's k-th top-level task (from 0), <run> numbering every run projected
# for that task from 0 (re-projections and belief samples go on counting), e.g. "projection/1-0/3":
# goal 1, first object, fourth run. Which worker ran it is not part of the id.
string tree_id
# Per tree, from 0, without gaps: a consumer can tell when it missed an event.
uint64 sequence
# Unique path of the task, e.g. "transporting/fetching/picking-up"; a repeated name gets "-<k>"
# ("transporting-2" is the second top-level transport); "" parent for a top-level task.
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
# Kebab-case PlanFailure name (Table I or high level), an exception's class name for a fault, "" if none.
string failure_type
string failure_message
# Seconds on the tree's clock, NaN while not yet set: the robot's time (/clock) for a real tree whose
# executive follows it (use_sim_time, the default), else wall-clock seconds since the epoch (projected runs).
float64 created_at
float64 started_at
float64 ended_at
