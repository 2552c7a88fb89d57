"""The lockstep benchmark harness: episodes, metrics, batches over scenarios and planners."""
