"""The simulator: world, robot, pedestrians, lidar model, scenarios, devices and the bench."""
