"""Baseline local planners the paper compares DO-MPPI with, and a reference controller."""
