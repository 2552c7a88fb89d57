"""The tracker service: scans to Kalman-filtered obstacle tracks with ids, velocities, covariances."""
