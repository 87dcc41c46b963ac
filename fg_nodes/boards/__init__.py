"""One node per VME board, plus the simulated plant and the recorder."""
