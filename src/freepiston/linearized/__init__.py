"""Equivalent-linearization solver (seed 000): steady state, powers, design, stability."""
