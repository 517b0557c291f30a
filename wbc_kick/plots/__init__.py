"""Figures: reachable-space slices (paper Figs. 3/4) and kick traces."""
