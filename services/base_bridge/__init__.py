"""Base bridge: cmd_vel to the chassis over CAN, chassis feedback to odom and base/state."""
