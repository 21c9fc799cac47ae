"""Write the exact certificate of every stored counterexample: ``<name>.cert.json`` next to
``gpc_verify/counterexamples/<name>.toml``.

Each certificate proves, in exact rational arithmetic, the hypotheses of the theorem (or
corollary) for the design that the counterexample simulates (``gpc_verify.exact.design_certificate``:
the design's own variables for the corollaries, the strict variant for the Riccati designs of
Theorems 1-2, gains within 1e-8). ``gpc-verify check-certificate FILE`` re-checks a file;
``tests/test_counterexamples_exact.py`` re-derives them.

Usage: ``python tools/certify_counterexamples.py [--check]`` (``--check``: exit 1 if a stored file
differs from the one the current code writes).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from gpc_verify.design.methods import design_for_spec
from gpc_verify.exact.design_certificate import certify_spec_design
from gpc_verify.inputs.spec import load_spec

ROOT = Path(__file__).resolve().parents[1] / "gpc_verify" / "counterexamples"


def main(argv: list[str]) -> int:
    check = "--check" in argv
    bad = 0
    for spec_path in sorted(ROOT.glob("*.toml")):
        spec = load_spec(spec_path)
        cert, summary = certify_spec_design(spec, design_for_spec(spec))
        out = spec_path.with_suffix(".cert.json")
        text = json.dumps(cert.to_json(), indent=1) + "\n"
        if summary["status"] != "proved":
            print(f"{spec_path.name}: NOT proved: {summary.get('reason')}")
            bad += 1
            continue
        if check:
            same = out.exists() and out.read_text() == text
            print(f"{out.name}: {'up to date' if same else 'DIFFERS'}")
            bad += not same
        else:
            out.write_text(text, encoding="utf-8")
            print(f"{out.name}: written ({summary['kind']}, gain distance "
                  f"{summary['variant'].get('gain_distance_relative', 0):.1e})")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
