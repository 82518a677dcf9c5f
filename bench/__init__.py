"""Benchmarks: each module's run() measures against a baseline run in the same process."""
