"""Foresight ROS 2 layer: nodes, conversions and command-line tools."""
