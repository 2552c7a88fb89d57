"""The planner service: reference path, DO-MPPI and the baselines."""
