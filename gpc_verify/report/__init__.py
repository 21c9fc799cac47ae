"""The reviewer's output: findings, proof graphs, the referee report, the HTML/JSON report, provenance,
the Section V reproduction, figures and the system check of a spec."""
