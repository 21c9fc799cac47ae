"""Where the suite writes files that the user did not name."""

from __future__ import annotations

import os
from pathlib import Path


def default_output_dir() -> Path:
    """Where commands write files when no path is given: ``$GPC_VERIFY_OUT`` if set, else
    ``$XDG_CACHE_HOME/gpc-verify`` (``~/.cache/gpc-verify``) -- never the current directory,
    which may be a checkout that must stay clean."""
    env = os.environ.get("GPC_VERIFY_OUT")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "gpc-verify"
