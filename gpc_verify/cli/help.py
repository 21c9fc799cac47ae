"""Help texts of the command line: per subcommand a description, and an epilog with the exit codes
and an example that works from any directory on an installed package."""

from __future__ import annotations

EXIT_CODES = """exit codes:
  0  done (whatever the verdicts: a refutation is a result, not an error)
  1  no design exists, a check of the design failed, or the output could not be produced
  2  bad input: the message names the field (e.g. agent.A: must be square, got 2 x 3)"""

PROGRAM = """Verification suite for Xi et al., "Completely Distributed Guaranteed-performance
Consensualization for High-order Multiagent Systems with Switching Topologies".

Every step of the paper's proofs is an obligation with a verdict: proved (symbolic or exact),
holds (numerically, on a stated number of cases and tolerance), refuted (a reproducible
counterexample) or inconclusive. Spec files (TOML) describe a multiagent system; the bundled ones
are named by locators that work from any directory: example:example1, counterexample:consensus_resets.
Run `gpc-verify COMMAND --help` for each command."""

PROGRAM_EPILOG = EXIT_CODES + """

examples:
  gpc-verify report --out reports            the HTML report (reports/index.html) and report.json
  gpc-verify referee --out referee.md        the referee report (Markdown; --format tex for LaTeX)
  gpc-verify simulate counterexample:consensus_resets
  gpc-verify explain T1.consensus"""

SPEC_ARG = ("spec file (TOML), or a bundled one by locator: example:NAME (example1, example1_published, "
            "example2_eps5, ...) or counterexample:NAME (consensus_resets, corollary1_jstar, ...)")

COMMANDS: dict[str, dict[str, str]] = {
    "design": {
        "help": "design the gains of protocol (2) for a spec (Theorem 1/2, Corollary 1/2) or audit given gains",
        "description": """Designs K_u = B^T R and K_w = R B B^T R by the method the spec's [design] names:
theorem1 (Riccati equation of Theorem 1), theorem2 (Theorem 2, Lipschitz agents (22)), corollary1 /
corollary2 (the LMIs of Corollaries 1-2, solved with cvxpy + Clarabel), or given (audit of printed
gains: is there an R certifying them?). Every design is re-checked a posteriori with numpy; the
table shows each check with its tolerance.""",
        "epilog": EXIT_CODES + """

example:
  gpc-verify design example:example1           Theorem 1 design of the paper's Example 1
  gpc-verify design example:example1_published --json""",
    },
    "simulate": {
        "help": "simulate protocol (2) on the spec's switching topology (J_x, J*, V, disagreement)",
        "description": """Designs the gains, then simulates protocol (2) with the reset rule of Section II
(a newly added edge's weight restarts at 1) over the spec's horizon. Prints J_x(h) against J*(h)
(Theorem form and Corollary form), the disagreement ratio, the largest weight and the jumps of V
(eq. (10)) at switching instants. A stored counterexample names the claims it refutes
(refutes = [...]); each is decided on this run and printed as REFUTED / NOT REFUTED / UNDECIDED.""",
        "epilog": EXIT_CODES + """

examples:
  gpc-verify simulate counterexample:consensus_resets   refutes consensus (Theorem 1) on this run
  gpc-verify simulate example:example1 --csv out/       trajectories as CSV files
  gpc-verify simulate my_system.toml --json""",
    },
    "ledger": {
        "help": "run the proof ledger: every step of every proof, with its verdict and evidence",
        "description": """Runs every obligation of the proof ledger (model identities, Theorem 1, Corollary 1,
Theorem 2, Corollary 2) and prints one row per obligation: verdict, where it sits in the paper,
number of cases, tolerance and a one-line summary. Random checks draw from generators seeded by
--seed; the same seed gives the same verdicts.""",
        "epilog": EXIT_CODES + """

examples:
  gpc-verify ledger                          the whole ledger, profile ci (about a minute)
  gpc-verify ledger --id T1.consensus        one obligation, by its exact id
  gpc-verify ledger --only T1. --json        every obligation whose id starts with T1.""",
    },
    "falsify": {
        "help": "search for counterexamples to a claim (hypothesis + scipy optimizers)",
        "description": """Searches for a system, topology and initial state that violate one claim of the paper
(see --list), with hypothesis-targeted search and scipy's differential evolution. A confirmed
counterexample is written as a spec file that `gpc-verify simulate` re-reads exactly and decides
again. With --spec SPEC the attack is on your own system: its agent, design and graphs stay fixed,
the switching signal (any order, dwell time >= the spec's) and the initial state are searched.""",
        "epilog": EXIT_CODES + """

examples:
  gpc-verify falsify --list
  gpc-verify falsify consensus --budget 200 --seed 1 --out cex.toml
  gpc-verify simulate cex.toml               re-decide the counterexample found
  gpc-verify falsify --spec my_system.toml --claim consensus --out my_cex.toml
  gpc-verify check my_cex.toml               re-decide it against what the suite guarantees""",
    },
    "boundary": {
        "help": "where consensus holds under the reset rule: threshold of gamma, dwell or epsilon",
        "description": """Finds the value of one parameter (gamma, dwell or epsilon) at which the spectral radius of the
period map of the spec's switching signal, linearized along the synchronous trajectory the simulated
run follows, is 1: on one side consensus holds under the paper's reset rule, on the other it fails.
The output names the linearization (constant: linear agents; limit: Df has a limit along the
trajectory; along-trajectory: it has none). With --check, the adaptive system is simulated at 2 %
inside and outside the threshold, each side decided by the trend of its disagreement.""",
        "epilog": EXIT_CODES + """

example:
  gpc-verify boundary counterexample:consensus_resets --parameter gamma""",
    },
    "campaign": {
        "help": "evaluate many random cases of a claim on Dask distributed",
        "description": """Evaluates N random cases of one falsifier property on Dask distributed (an embedded
LocalCluster of --workers processes, or the cluster at --scheduler). Case i is drawn from the seed
(S, i), so counts, worst margin and counterexamples do not depend on the number of workers; the worst
counterexamples are shrunk and written as spec files that `gpc-verify simulate` re-decides. With
--spec SPEC the cases are your system's: its agent, design and graphs, a drawn switching signal
(dwell >= the spec's) and x0.""",
        "epilog": EXIT_CODES + """

example:
  gpc-verify campaign consensus --cases 50 --workers 2 --out /tmp/campaign""",
    },
    "reproduce": {
        "help": "reproduce and audit the paper's Section V examples (gains, gamma, J*, Figs. 2-7)",
        "description": """Recomputes every number of Section V (Examples 1 and 2) and compares it with the printed
value: reproduced, consistent, not reproducible or contradicted. Fig. 1 (the switching set) is
not in the paper's source: the bundled topologies are a documented reconstruction, and the
examples are also run over random reconstructions.""",
        "epilog": EXIT_CODES + """

example:
  gpc-verify reproduce --figures /tmp/figs   the table, and the redrawn Figs. 2-7 as SVG/PNG""",
    },
    "report": {
        "help": "write the HTML verification report and report.json (the main job)",
        "description": """Runs the ledger, the Section V reproduction, the exact certificates and your own spec
files, and writes OUT/index.html (self-contained: no network) and OUT/report.json. The report
opens with one verdict line per theorem and corollary, then the findings by severity, each with a
reproduction command that works from any directory.""",
        "epilog": EXIT_CODES + """

examples:
  gpc-verify report --out reports
  gpc-verify report my_system.toml --out reports""",
    },
    "referee": {
        "help": "write the referee report (Markdown or LaTeX): summary, major and minor issues, Section V",
        "description": """Writes the report a referee sends to the editor: a summary in five sentences (what the paper
claims, what holds, what does not), the major issues (a conclusion is false, or a step of a proof
fails) and the minor ones (a wrong remark, a slip), each with the claim in the paper's words and its
equation or remark number, why it fails, the counterexample in numbers, what is true instead (the
suite's proved or checked repairs, as the referee's suggestion) and the command that reproduces it;
then Section V (published against recomputed numbers) and an appendix mapping the suite's
identifiers to the paper's equations and to the commands.

The results come from --from REPORT_JSON, else from reports/report.json when it was made by this
version (and commit) with the same --profile and --seed; only when neither exists does the ledger
run again (several minutes; stderr says so and shows the progress). --format tex writes a complete
LaTeX document (article class, amsmath) that compiles on its own. Without --out the report goes to
stdout.""",
        "epilog": EXIT_CODES + """

examples:
  gpc-verify referee --out referee.md                reuses reports/report.json when it matches
  gpc-verify referee --from reports/report.json --format tex --out referee.tex""",
    },
    "explain": {
        "help": "explain one obligation (e.g. T1.consensus) or finding (e.g. F-T1.V-continuity)",
        "description": """Prints one obligation of the ledger with its statement, verdict and evidence, or one
finding with the claim it refutes, the counterexample and the reproduction command. An obligation
is re-run on its own; a finding needs the whole ledger (about a minute) unless --from names a
report.json.""",
        "epilog": EXIT_CODES.replace("no design exists, a check of the design failed, or the output could not "
                                     "be produced", "the report.json given cannot be read") + """
  (an unknown id is bad input: exit 2, with the known ids)

examples:
  gpc-verify explain T1.V-continuity
  gpc-verify explain F-T1.V-continuity --from reports/report.json""",
    },
    "check": {
        "help": "what the suite guarantees for your system: hypotheses, consensus under the reset rule, J_x <= J*",
        "description": """One verdict per guarantee for the spec's own design, graphs, reset rule and x0:
  hypotheses  the theorem's matrix condition for the designed gains, by an exact certificate (for
              Riccati-equation designs, of the strict variant 2Q -> 2(1 + delta) Q)
  consensus   under the spec's [protocol] reset: guaranteed only when a statement the suite proves
              covers it (R.consensus-hold for reset 'hold'; R1.small-gamma when gamma <= 2 min
              lambda_2 of the spec's graphs); not-guaranteed when only the paper's refuted
              conclusion would cover it (with the boundary and the margin); violated when the
              linearized period map or the simulation shows failure
  cost_bound  J_x(h) <= J*(h) by the suite's proved argument (T1.repair / T2.repair), with J*_x(0)
              for the spec's x0; for the corollaries the paper's J*_cor and the corrected bound
Each not-guaranteed or violated verdict carries the smallest spec change (a diff) that makes it
guaranteed. Usable as a CI gate: exit 0 only when every guarantee holds.""",
        "epilog": """exit codes:
  0  every guarantee is guaranteed
  1  a guarantee is violated or not-guaranteed, or no design exists
  2  bad input: the message names the field

examples:
  gpc-verify check counterexample:consensus_resets      consensus violated, with the fix
  gpc-verify check my_system.toml --json""",
    },
    "check-certificate": {
        "help": "re-check an exact rational certificate (exact arithmetic only)",
        "description": """Re-checks a certificate file written by the suite (JSON with rational entries) in exact
arithmetic: every claimed matrix inequality is decided by an exact LDL^T factorization.""",
        "epilog": EXIT_CODES + """

example:
  gpc-verify check-certificate certificate.json""",
    },
}
