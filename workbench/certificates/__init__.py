"""Proofs over speed and parameter ranges: vertex and piecewise Lyapunov certificates,
certified bounds, robustness Monte Carlo."""
