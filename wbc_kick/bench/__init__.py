"""The formulation benchmark.

Recorded ticks replayed on every formulation, closed-loop kicks, scaling studies and the report.
"""
