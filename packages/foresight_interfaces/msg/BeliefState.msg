# What the executive knows besides the semantic map; synced into projection worlds.
# (The reality stand-in also publishes its ground truth in this form for the perception stub.)
builtin_interfaces/Time stamp
# base_footprint in map
geometry_msgs/Pose robot_pose
string[] joint_names
float64[] joint_positions
ObjectState[] objects
# held_objects[i] is in the gripper of held_arms[i] ("left"/"right")
string[] held_arms
string[] held_objects
# Covariance of robot_pose (the localization estimate), row-major 6x6 over (x, y, z, roll, pitch, yaw).
float64[36] robot_covariance
# Furniture poses where they differ from the semantic map (type "furniture"). Set only by the
# perfect-model bound (evaluation); a robot's belief leaves it empty and projects on the map.
ObjectState[] furniture
