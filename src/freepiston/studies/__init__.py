"""Studies built on the solvers: sizing, sweeps, validation."""
