"""``python -m gpc_verify`` is ``gpc-verify``."""

import sys

from gpc_verify.cli.main import main

sys.exit(main())
