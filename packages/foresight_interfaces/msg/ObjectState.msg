# An object as believed or perceived: unique name ("milk-1"), type ("milk") and pose in map.
string name
string type
geometry_msgs/Pose pose
