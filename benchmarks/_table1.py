"""Read the rule-base TOML with the standard library only.

Used by ``run.py`` (to build the PyIT2FLS anchor) and by
``fuzzylite_anchor.py`` (which runs in its own virtual environment, without
zfl_analysis): the anchors must not be built with the package's own loader.
Pure stdlib, Python >= 3.11 (tomllib).
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

DEFAULT_TOML = Path(__file__).resolve().parents[1] / "zfl_analysis" / "data" / "paper_table1.toml"
OMEGA_MAX = {"rad_s": 6.0, "rpm": 6.0 * 2.0 * math.pi / 60.0}


def gmir(tri):
    """Graded mean integration representation of a triangle, (a1 + 4 a2 + a3) / 6."""
    a1, a2, a3 = tri
    return (a1 + 4.0 * a2 + a3) / 6.0


def read_table(path=DEFAULT_TOML, omega_max=OMEGA_MAX["rad_s"]):
    """Return the rule base as plain data.

    Keys: ``D`` / ``phi`` (term -> triangle, phi in degrees, ascending cores),
    ``v`` / ``omega`` (term -> crisp GMIR consequent; omega in rad/s),
    ``rules`` (list of (D term, phi term, v term, omega term)), ``n_rules``.
    """
    with open(path, "rb") as fh:
        doc = tomllib.load(fh)
    if doc["inputs"]["phi_e"].get("unit") != "deg":
        raise ValueError("expected the phi_e universe in degrees")
    d_terms = {k: tuple(map(float, t)) for k, t in doc["inputs"]["D"]["terms"].items()}
    p_terms = {k: tuple(map(float, t)) for k, t in doc["inputs"]["phi_e"]["terms"].items()}
    scale = omega_max if doc["outputs"]["omega"].get("scale") == "omega_max" else 1.0
    v = {k: gmir(t) for k, t in doc["outputs"]["v"]["terms"].items()}
    w = {k: gmir(t) * scale for k, t in doc["outputs"]["omega"]["terms"].items()}
    spec = doc["rules"]
    if (spec["rows"], spec["columns"]) != ("phi_e", "D"):
        raise ValueError("expected rows = phi_e, columns = D")
    lines = [ln for ln in spec["table"].strip().splitlines() if ln.strip()]
    header = lines[0].split()
    rules = []
    for ln in lines[1:]:
        row, cells = ln.split("|")
        cells = cells.split()
        if len(cells) != len(header):
            raise ValueError(f"bad rule row: {ln!r}")
        for col, cell in zip(header, cells):
            tv, tw = (c.split(":")[0] for c in cell.split(","))
            rules.append((col, row.strip(), tv, tw))
    return {"D": d_terms, "phi": p_terms, "v": v, "omega": w, "rules": rules,
            "n_rules": len(rules)}


def universe(terms):
    """(lo, hi) of a term dictionary: feet of the first and last term."""
    tri = list(terms.values())
    return tri[0][0], tri[-1][2]
