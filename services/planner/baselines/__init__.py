"""Baseline local planners the paper compares DO-MPPI with (DWA, MPC), and a reference controller (pure pursuit)."""
