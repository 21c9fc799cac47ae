"""The design methods a spec file names in ``design.method``: Theorems 1-2, Corollaries 1-2 of the
paper and ``given`` gains.

The one source of the method names in the package: code that selects behaviour by method compares
with these members (a member equals its value, so records keep the plain string of the spec file
and JSON output is unchanged). The method table of the designs,
:data:`gpc_verify.design.methods.DESIGN_METHODS`, is keyed by the same names (a test asserts it).
"""

from __future__ import annotations

from enum import StrEnum

__all__ = ["COROLLARY_METHODS", "LIPSCHITZ_METHODS", "METHOD_NAMES", "RICCATI_METHODS", "Method"]


class Method(StrEnum):
    """The design methods of a spec's ``design.method``, in the paper's order: Theorem 1 (linear
    agents (1)), Theorem 2 (Lipschitz agents (22)), Corollaries 1 and 2 (their LMI forms with a gain
    bound ``epsilon``) and ``given`` gains (audited). The one source of these names in the package;
    records (specs, designs, cases) hold the plain value, which compares equal to the member."""

    THEOREM1 = "theorem1"
    THEOREM2 = "theorem2"
    COROLLARY1 = "corollary1"
    COROLLARY2 = "corollary2"
    GIVEN = "given"


RICCATI_METHODS = (Method.THEOREM1, Method.THEOREM2)
"""Theorems 1 and 2: the designs parametrized by ``gamma``."""
COROLLARY_METHODS = (Method.COROLLARY1, Method.COROLLARY2)
"""Corollaries 1 and 2: the designs parametrized by ``epsilon``."""
LIPSCHITZ_METHODS = (Method.THEOREM2, Method.COROLLARY2)
"""The Lipschitz case (22): Theorem 2 and Corollary 2."""

METHOD_NAMES = tuple(m.value for m in Method)
"""The accepted ``design.method`` names, in the paper's order: the keys of the method table
:data:`gpc_verify.design.methods.DESIGN_METHODS` (a layer above the spec files; a test asserts
that the two agree)."""
