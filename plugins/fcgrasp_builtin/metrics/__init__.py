"""Grasp quality metrics and the wrench-space geometry they are computed from."""
