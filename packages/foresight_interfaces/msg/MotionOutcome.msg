# The outcome of one motion or perception request, the same on the real and projection sides.
bool success
# Kebab-case Table I failure name when success is false (e.g. "manipulation-pose-unreachable").
string failure_type
string message
# Duration of the motion on the robot's clock (simulated seconds for the reality stand-in).
float64 duration
# The stamp of the robot state (/pr2/joint_states, /pr2/base_pose) published after this motion;
# zero when the backend publishes no state. A client that waits for a state at least this new
# sees the motion's effect.
builtin_interfaces/Time state_stamp
# The backend's run: an identity that changes when its world is reset or starts afresh (kept
# across a restart that restores its state). An answer from another run than the goal began with
# means the world changed under the goal. "" when the backend has none.
string run_id
