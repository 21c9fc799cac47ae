"""Looking for counterexamples: hypothesis strategies, reproducible runs, the falsifier, the boundary search,
attacks, campaigns and the refutations they produce."""
