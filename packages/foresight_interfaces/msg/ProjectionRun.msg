# One projected run of a with_projected_task_tree segment and what the cost function made of it.
uint32 run
string worker
string tree_id
bool success
# Kebab-case names of every failure recorded in the run's tree.
string[] failures
# Cost of the run (NaN when the run has no cost, e.g. it failed).
float64 cost
bool chosen
diagnostic_msgs/KeyValue[] parameters
# Seconds of the run as the executive saw it (one round trip), and inside the worker.
float64 wall_time
float64 worker_time
# Robust projection (K candidates x M belief samples): which projection of the segment made the run
# (0 the first, 1.. re-projections), which candidate it projected (-1: a nominal run, which
# proposes a candidate) and on which belief sample (-1: the nominal belief).
uint32 projection
int32 candidate
int32 sample
# Clairvoyant bound (evaluation only): failures of this run's parameters replayed on an exact
# copy of reality; -1 = not replayed.
int32 replay_failures -1
