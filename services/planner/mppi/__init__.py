"""MPPI: noise, motion model, critics and the optimizer that ties them together (as Nav2 splits them)."""
