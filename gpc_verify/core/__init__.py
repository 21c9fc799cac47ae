"""The ground floor: verdicts and evidence, errors, input validation, tolerances, the solver log, output
destinations, work budgets and safe reading of files. It imports nothing else of the package."""
