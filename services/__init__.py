"""dompi services: each its own process, with a thin Zenoh shell around plain algorithms."""
