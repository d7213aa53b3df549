"""Physics shared by both solvers: gas properties, correlations, loads, Schmidt analysis."""
