"""Lidar service: the SLAMTEC RPLIDAR A2 on its serial byte protocol, one Scan per revolution."""
