"""The paper's experiments (VI.A/B/C), the accuracy map, robustness, the stabiliser experiment, the
physical (stage-2) grid, sweeps and tuning.
"""
