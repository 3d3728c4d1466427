"""Benchmarks: throughput (particle-steps per second) and run time against error."""
