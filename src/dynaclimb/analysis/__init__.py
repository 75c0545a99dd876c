"""What is computed from runs: metrics, limit cycles, Floquet multipliers, bifurcations."""
