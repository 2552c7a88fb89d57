"""dompi: a Zenoh-based distributed robot runtime with a DO-MPPI local planner."""

__version__ = "0.1.0"
