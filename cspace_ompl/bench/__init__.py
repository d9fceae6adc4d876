"""Benchmarks and comparisons: the naive baseline, wrapped-vs-naive sweeps, OMPL logs."""
