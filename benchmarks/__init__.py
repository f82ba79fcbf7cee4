"""Benchmarks: median and p95 after warm-up, as ratios against a baseline run in the same process."""
