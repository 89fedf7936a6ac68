# Per-object result of SetTable (one row of the paper's Table VI).
string object_type
bool success
string failure_type
string message
diagnostic_msgs/KeyValue[] parameters
# Failures that happened in the real tree while transporting this object.
uint32 failures
string[] failure_types
string arm
string grasp
uint32 projection_successes
uint32 projection_runs
float64 projection_time
float64 inference_time
float64 execution_time
# Re-projections after a chosen parameterization failed in reality.
uint32 reprojections
# For each entry of failure_types: the action it happened in ("reaching", "grasping", "lifting",
# "placing", "navigating", "detecting", ...) and the phase of the transport ("searching",
# "fetching", "delivering").
string[] failure_actions
string[] failure_phases
