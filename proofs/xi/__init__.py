"""Xi et al., "Completely Distributed Guaranteed-performance Consensualization for High-order Multiagent
Systems with Switching Topologies": its claims file (``claims.toml``), its quotes (``quotes.toml``) and the
deciders of its theorems and corollaries, with the suite's repairs of them."""
