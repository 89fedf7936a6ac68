# An object as believed or perceived: unique name ("milk-1"), type ("milk") and pose in map.
string name
string type
geometry_msgs/Pose pose
# Uncertainty of the pose: row-major 6x6 covariance of (x, y, z, roll, pitch, yaw) about `pose`,
# as in geometry_msgs/PoseWithCovariance (all zero = unknown / certain).
float64[36] covariance
# Alternative axis hypotheses of a box-shaped object: the true yaw may be `pose`'s yaw plus
# flip_yaws[i] (rad) with probability flip_probabilities[i]; `pose` itself has the rest.
float64[] flip_yaws
float64[] flip_probabilities
