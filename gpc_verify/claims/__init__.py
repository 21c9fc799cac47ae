"""The paper as data and the machinery that decides it: the claim registry (a paper's claims file), the
ledger of proof obligations and its parallel execution."""
