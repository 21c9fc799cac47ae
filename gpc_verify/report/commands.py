"""Reproduction commands of a report: shell commands that work from any directory on an installed
package and whose output states the verdict the report gives.

* A counterexample stored in the package (``counterexample:NAME``) is re-simulated with
  ``gpc-verify simulate counterexample:NAME``, which decides on its own run the claims the file
  says it refutes and prints ``this run: REFUTED``.
* A counterexample that exists only as TOML text in the evidence (found by a random search) is
  written next to the report (``OUT/counterexamples/<obligation>.toml``, with the falsifier claim
  it refutes) and named there by its absolute path.
* Every refuted or inconclusive obligation can be re-decided alone with
  ``gpc-verify ledger --id ID`` (same seed and profile), which prints ``ID: VERDICT``.
"""

from __future__ import annotations

import re
import shlex
import tomllib
from pathlib import Path
from typing import Any

DEFAULT_SEED = 20261214
SPEC_DIR = "counterexamples"
"""Folder, inside the report's output directory, of the counterexample specs written there."""

FLAGGED = ("refuted", "inconclusive")


def spec_file_name(obligation_id: str) -> str:
    """File name of an obligation's counterexample spec (letters, digits, ``.``, ``-``, ``_``)."""
    return re.sub(r"[^A-Za-z0-9._-]", "_", obligation_id) + ".toml"


def ledger_command(obligation_id: str, seed: int, profile: str) -> str:
    """``gpc-verify ledger --id ID`` with the run's seed and profile when they are not the defaults."""
    cmd = f"gpc-verify ledger --id {shlex.quote(obligation_id)}"
    if seed != DEFAULT_SEED:
        cmd += f" --seed {int(seed)}"
    if profile != "ci":
        cmd += f" --profile {profile}"
    return cmd


def _with_refutes(toml_text: str, claim: str | None) -> str | None:
    """The spec text with ``refutes = [claim]`` (kept when it already names claims); ``None`` when
    the text is not a spec document."""
    from gpc_verify.report.evidence_view import compact_toml

    try:
        doc = tomllib.loads(toml_text)
    except tomllib.TOMLDecodeError:
        return None
    if not doc.get("refutes"):
        if claim is None:
            return None
        doc = {"title": doc.get("title", ""), "refutes": [claim], **{k: v for k, v in doc.items() if k != "title"}}
    return compact_toml(doc)


def reproduction_commands(entries: list[dict[str, Any]], out_dir: Path | None, seed: int, profile: str
                          ) -> tuple[dict[str, list[dict[str, str]]], list[dict[str, str]]]:
    """The commands of every flagged obligation, and the spec files to write next to the report.

    Parameters
    ----------
    entries : list of dict
        Ledger entries (with the registry's ``property`` of each claim when it has one).
    out_dir : Path or None
        The report's output directory; without one, no spec file is written and only the stored
        counterexamples and the ledger commands are given.
    seed, profile
        Of the ledger run (repeated in the ledger commands).

    Returns
    -------
    (dict, list)
        ``obligation id -> [{"command", "expect", "obligation"}]`` (best first: a simulation of the
        counterexample, then the ledger re-run), and ``[{"path", "toml", "obligation"}]`` with paths
        relative to ``out_dir``.
    """
    from gpc_verify.inputs.resources import is_locator
    from gpc_verify.inputs.spec import load_spec

    commands: dict[str, list[dict[str, str]]] = {}
    files: list[dict[str, str]] = []
    refutes_cache: dict[str, bool] = {}
    for e in entries:
        if e["verdict"] not in FLAGGED:
            continue
        cmds: list[dict[str, str]] = []
        ce = (e.get("evidence") or {}).get("counterexample") or {}
        where = ce.get("spec_path")
        if e["verdict"] == "refuted" and isinstance(where, str) and is_locator(where):
            if where not in refutes_cache:
                refutes_cache[where] = bool(load_spec(where).refutes)
            if refutes_cache[where]:
                cmds.append({"command": f"gpc-verify simulate {where}", "expect": "this run: REFUTED",
                             "obligation": e["id"]})
        elif e["verdict"] == "refuted" and ce.get("spec_toml") and out_dir is not None:
            text = _with_refutes(ce["spec_toml"], e.get("property"))
            if text is not None:
                rel = f"{SPEC_DIR}/{spec_file_name(e['id'])}"
                files.append({"path": rel, "toml": text, "obligation": e["id"]})
                target = (Path(out_dir).resolve() / rel)
                cmds.append({"command": f"gpc-verify simulate {shlex.quote(str(target))}",
                             "expect": "this run: REFUTED", "obligation": e["id"]})
        cmds.append({"command": ledger_command(e["id"], seed, profile),
                     "expect": f"{e['id']}: {e['verdict'].upper()}", "obligation": e["id"]})
        commands[e["id"]] = cmds
    return commands, files
