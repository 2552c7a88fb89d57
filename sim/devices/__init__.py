"""Device stand-ins for the sim: the chassis on CAN (the firmware's own core, software in the
loop) and the RPLIDAR on its serial protocol, so the lidar and base_bridge services run unchanged."""
