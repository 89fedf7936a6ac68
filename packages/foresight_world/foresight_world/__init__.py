"""Foresight world model: PR2 and kitchen in pybullet, geometric reasoning, projection and reality engines."""
