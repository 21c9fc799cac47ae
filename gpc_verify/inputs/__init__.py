"""What a user hands in: the multi-agent model (agents, graphs, switching), TOML spec files, bundled
example and counterexample files, input limits and Lipschitz bounds of the nonlinearity."""
