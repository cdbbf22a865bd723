"""Benchmarks: run time against error for every stage (``make bench``)."""
