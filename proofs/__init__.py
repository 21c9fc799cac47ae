"""The suite's deciders, one folder per paper (installed as ``gpc_verify.proofs``): ``xi/`` holds the
claims file of Xi et al. (``claims.toml``), the paper's own words it quotes (``quotes.toml``) and the
modules that decide its claims."""
