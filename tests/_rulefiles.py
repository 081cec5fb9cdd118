"""Shared by the fuzzy tests: the spec's Table 1 and edited rule-file copies.

Table 1 (terms, cores, consequents, GMIR values) is written here from the
method spec (sections 1.2 and 2), not read from the shipped file or the
package, so the tests that import it keep oracles independent of
``zfl_analysis.fuzzy``.  The file helpers write modified copies of the
shipped rule file (``zfl_analysis/data/paper_table1.toml``) into a
``tmp_path``; :func:`shipped_mamdani_text` is the FL-PID's rule-table file
(``zfl_analysis/data/zhao_fgs_pid.toml``).
"""
import numpy as np

from zfl_analysis.fuzzy import default_rule_base_path

# ------------------------------------------------------- the spec's Table 1
D_TERMS = ["OFF", "TVVN", "VVN", "VN", "N", "F", "VF", "VVF", "TVF"]
D_CORES = [0.0, 0.05, 0.10, 0.20, 0.40, 0.80, 1.20, 1.80, 2.50]
PHI_TERMS = ["TVLN", "VVLN", "VLN", "LN", "SN", "VSN", "VVSN", "TVSN", "OFF",
             "TVSP", "VVSP", "VSP", "SP", "LP", "VLP", "VVLP", "TVLP"]
PHI_CORES = [-180, -135, -90, -60, -35, -20, -10, -5, 0,
             5, 10, 20, 35, 60, 90, 135, 180]
V_VALUE = {"O": 0.0, "SL": 0.25, "F": 0.5}                    # GMIR, m/s
W_VALUE = {"N": -1.0, "SN": -0.5, "O": 0.0, "SP": 0.5, "P": 1.0}  # x omega_max


def spec_cell(phi_term, d_term):
    """(v term, omega term) of Table 1 from the compact statement of §1.2."""
    if phi_term == "OFF":
        v = {"OFF": "O", "TVVN": "SL"}.get(d_term, "F")
    else:
        v = "O"
    if phi_term in ("TVLN", "VVLN", "VLN", "LN", "SN", "VSN"):
        w = "N"
    elif phi_term in ("VVSN", "TVSN"):
        w = "SN"
    elif phi_term == "OFF":
        w = "O"
    elif phi_term in ("TVSP", "VVSP"):
        w = "SP"
    else:
        w = "P"
    return v, w


def table_values(w_max=6.0):
    """(17, 9, 2) grid of GMIR consequent values (v, omega), rows phi_e."""
    G = np.empty((17, 9, 2))
    for a, pt in enumerate(PHI_TERMS):
        for b, dt in enumerate(D_TERMS):
            v, w = spec_cell(pt, dt)
            G[a, b] = V_VALUE[v], W_VALUE[w] * w_max
    return G


def ruspini(cores):
    """Ruspini triangles on `cores`, shoulders at both ends."""
    n = len(cores)
    return [[cores[max(k - 1, 0)], cores[k], cores[min(k + 1, n - 1)]]
            for k in range(n)]


# ------------------------------------------------------------ file editing
def shipped_text():
    """Text of the shipped rule file."""
    return default_rule_base_path().read_text(encoding="utf-8")


def shipped_mamdani_text():
    """Text of the shipped Mamdani rule-table file of the FL-PID."""
    path = default_rule_base_path().with_name("zhao_fgs_pid.toml")
    return path.read_text(encoding="utf-8")


def write(tmp_path, text, name="edited.toml"):
    """Write `text` to ``tmp_path / name``; return the path."""
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def edited(tmp_path, replacements, name="edited.toml"):
    """A copy of the shipped file with each ``(old, new)`` applied in turn.

    Every `old` must occur exactly once in the text it is applied to.
    """
    text = shipped_text()
    for old, new in replacements:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    return write(tmp_path, text, name)
