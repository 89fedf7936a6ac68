"""Foresight: the plan language of online projection (pure Python, no middleware)."""
