# The outcome of one motion or perception request, the same on the real and projection sides.
bool success
# Kebab-case Table I failure name when success is false (e.g. "manipulation-pose-unreachable").
string failure_type
string message
# Duration of the motion on the robot's clock (simulated seconds for the reality stand-in).
float64 duration
