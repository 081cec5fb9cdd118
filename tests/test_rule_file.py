"""The shipped rule file against the method spec, and the loader's refusals.

The expected Table 1 and membership functions are written here and in
``tests/_rulefiles.py`` from the method spec (sections 1.2, 2.1-2.3, 2.5),
not read from the file. Malformed
files are modified copies of the shipped one written into ``tmp_path``;
each must raise :class:`RuleBaseError` whose message names the file, the
line (where a line exists) and the rule / field / term at fault. The line
numbers expected here are found by this test in the text it wrote.
"""
import math
import re

import numpy as np
import pytest

from zfl_analysis.fuzzy import (RuleBaseError, default_rule_base_path,
                                load_rule_base)
from zfl_analysis.maps import fuzzy_map

from _rulefiles import (D_CORES, D_TERMS, PHI_CORES, PHI_TERMS, ruspini,
                        shipped_text, spec_cell, write)

W6 = {"omega_max": 6.0}

# ------------------------------------------------------------ file editing
def line_no(text, pattern, occurrence=0):
    """1-based number of the `occurrence`-th line matching regex `pattern`."""
    hits = [i + 1 for i, ln in enumerate(text.splitlines())
            if re.search(pattern, ln)]
    assert len(hits) > occurrence, f"no line matching {pattern!r}"
    return hits[occurrence]


def at(text, pattern, occurrence=0):
    """The "line N" a message must contain for the matching line."""
    return f"line {line_no(text, pattern, occurrence)}"


def edit_line(text, pattern, func, occurrence=0):
    """Replace the matching line by func(line); return the new text."""
    lines = text.splitlines(keepends=True)
    n = line_no(text, pattern, occurrence) - 1
    new = func(lines[n].rstrip("\n"))
    lines[n] = new + "\n" if new is not None else ""
    return "".join(lines)


def expect_error(path, *substrings, scales=W6):
    with pytest.raises(RuleBaseError) as info:
        load_rule_base(path, scales=scales)
    msg = str(info.value)
    assert str(path) in msg, msg
    for s in substrings:
        assert s in msg, f"{s!r} not in {msg!r}"
    return msg


ROW = r"^LN\s+\|"          # the phi_e = LN row of the table


def set_cell(line, col, value):
    label, cells = line.split("|", 1)
    parts = cells.split()
    parts[col] = value
    return label + "|  " + "   ".join(parts)


# ================================================================ shipped
@pytest.fixture(scope="module")
def rb():
    return load_rule_base(scales=W6)


def test_shipped_file_has_153_rules_in_two_inputs_two_outputs(rb):
    assert rb.n_rules == 153 == 17 * 9
    assert rb.input_names == ("D", "phi_e")
    assert rb.output_names == ("v", "omega")
    assert [v.unit for v in rb.inputs] == ["m", "deg"]


def test_shipped_table_is_table1_of_the_spec(rb):
    D, PHI = rb.inputs
    v_out, w_out = rb.outputs
    assert list(D.term_names) == D_TERMS
    assert list(PHI.term_names) == PHI_TERMS
    seen = set()
    for i in range(rb.n_rules):
        d_term = D.term_names[rb.antecedents[i, 0]]
        phi_term = PHI.term_names[rb.antecedents[i, 1]]
        got = (v_out.term_names[rb.consequents[i, 0]],
               w_out.term_names[rb.consequents[i, 1]])
        assert got == spec_cell(phi_term, d_term), (phi_term, d_term)
        seen.add((phi_term, d_term))
    assert len(seen) == 153          # every grid cell exactly once


def test_every_reliability_is_usually(rb):
    assert set(rb.antecedent_reliability.ravel()) == {"U"}
    assert set(rb.consequent_reliability.ravel()) == {"U"}


def test_shipped_membership_functions_are_the_spec_partitions(rb):
    D, PHI = rb.inputs
    np.testing.assert_allclose(D.triangles, ruspini(D_CORES), atol=1e-15)
    np.testing.assert_allclose(PHI.triangles, ruspini(PHI_CORES), atol=1e-15)
    assert D.universe == (0.0, 2.5) and PHI.universe == (-180.0, 180.0)


@pytest.mark.parametrize("w_max", [6.0, 6 * 2 * math.pi / 60])
def test_shipped_consequents_and_bounds(w_max):
    rb = load_rule_base(scales={"omega_max": w_max})
    v_out, w_out = rb.outputs
    want_v = {"O": (-0.125, 0, 0.125), "SL": (0.125, 0.25, 0.375),
              "F": (0.375, 0.5, 0.625)}
    want_w = {"N": (-1.25, -1, -0.75), "SN": (-0.75, -0.5, -0.25),
              "O": (-0.25, 0, 0.25), "SP": (0.25, 0.5, 0.75),
              "P": (0.75, 1, 1.25)}
    for name, tri in want_v.items():
        np.testing.assert_allclose(v_out.triangles[v_out.term_index(name)],
                                   tri, atol=1e-15)
    for name, tri in want_w.items():
        np.testing.assert_allclose(w_out.triangles[w_out.term_index(name)],
                                   np.array(tri) * w_max, atol=1e-15)
    assert v_out.bound == (0.0, 0.5)
    assert w_out.bound == pytest.approx((-w_max, w_max), abs=1e-15)


def test_shipped_reliability_terms(rb):
    assert set(rb.reliability) == {"S", "U", "A"}
    np.testing.assert_allclose(rb.reliability["S"], [0.2, 0.5, 0.8])
    np.testing.assert_allclose(rb.reliability["U"], [0.7, 0.85, 1.0])
    np.testing.assert_allclose(rb.reliability["A"], [0.9, 1.0, 1.0])


def test_default_path_equals_explicit_path():
    a = load_rule_base(scales=W6)
    b = load_rule_base(default_rule_base_path(), scales=W6)
    np.testing.assert_array_equal(a.antecedents, b.antecedents)
    np.testing.assert_array_equal(a.consequents, b.consequents)


def test_missing_file_raises_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_rule_base(tmp_path / "nope.toml", scales=W6)


# ============================================================== malformed
@pytest.mark.parametrize("col, cell, substrings", [
    (1, "O,X", ("phi_e=LN", "D=TVVN", "'omega'", "'X'")),      # unknown term
    (4, "Q,N", ("phi_e=LN", "D=N", "'v'", "'Q'")),             # unknown v term
    (2, "O", ("phi_e=LN", "D=VVN", "2 consequents")),          # one consequent
    (3, "O:X,N", ("phi_e=LN", "D=VN", "field 'v'",
                  "unknown reliability 'X'")),                 # unknown reliability
], ids=["unknown_term", "unknown_v_term", "one_consequent",
        "unknown_reliability"])
def test_bad_cell(tmp_path, col, cell, substrings):
    text = edit_line(shipped_text(), ROW, lambda ln: set_cell(ln, col, cell))
    path = write(tmp_path, text)
    expect_error(path, at(text, ROW), *substrings)


def test_missing_cell(tmp_path):
    text = edit_line(shipped_text(), ROW, lambda ln: ln.rsplit(None, 1)[0])
    path = write(tmp_path, text)
    expect_error(path, at(text, ROW), "'LN'", "8 cells",
                 "9 columns")


def test_extra_cell(tmp_path):
    text = edit_line(shipped_text(), ROW, lambda ln: ln + "   O,N")
    path = write(tmp_path, text)
    expect_error(path, at(text, ROW), "'LN'", "10 cells",
                 "9 columns")


def test_missing_row(tmp_path):
    text = edit_line(shipped_text(), ROW, lambda ln: None)
    path = write(tmp_path, text)
    expect_error(path, at(text, r'^table\s*='),
                 "no row for phi_e term(s) LN", "missing rules")


def test_duplicate_row(tmp_path):
    text = edit_line(shipped_text(), ROW, lambda ln: ln + "\n" + ln)
    path = write(tmp_path, text)
    expect_error(path, at(text, ROW, occurrence=1), "'LN'",
                 "duplicate row")


def test_unknown_row_term(tmp_path):
    text = edit_line(shipped_text(), ROW,
                     lambda ln: ln.replace("LN ", "XN ", 1))
    path = write(tmp_path, text)
    expect_error(path, at(text, r'^XN\s+\|'), "'XN'",
                 "unknown phi_e term")


def test_duplicate_column(tmp_path):
    header = r"^\s+OFF\s+TVVN\s+VVN"
    text = edit_line(shipped_text(), header,
                     lambda ln: ln.replace("TVVN", "OFF ", 1))
    path = write(tmp_path, text)
    expect_error(path, at(text, r'^\s+OFF\s+OFF\s+VVN'),
                 "table header", "'OFF'", "twice")


def test_unknown_column_term(tmp_path):
    header = r"^\s+OFF\s+TVVN\s+VVN"
    text = edit_line(shipped_text(), header,
                     lambda ln: ln.replace("TVVN", "ZZZZ", 1))
    path = write(tmp_path, text)
    expect_error(path, at(text, r'^\s+OFF\s+ZZZZ'),
                 "table header", "'ZZZZ'", "unknown D term")


@pytest.mark.parametrize("pattern, new, term, what", [
    (r"^VN\s*=", "VN   = [0.25, 0.20, 0.40]", "'VN'", "a1 = 0.25 > a2 = 0.2"),
    (r"^VN\s*=", "VN   = [0.10, 0.45, 0.40]", "'VN'", "a2 = 0.45 > a3 = 0.4"),
    (r"^LP\s*=", "LP   = [ 35.0, 60.0, 59.0]", "'LP'", "a2 = 60.0 > a3 = 59.0"),
])
def test_unordered_input_triangle(tmp_path, pattern, new, term, what):
    text = edit_line(shipped_text(), pattern, lambda ln: new)
    path = write(tmp_path, text)
    expect_error(path, at(text, pattern), term, what,
                 "a1 <= a2 <= a3")


def test_unordered_output_and_reliability_triangles(tmp_path):
    text = edit_line(shipped_text(), r"^SL\s*=",
                     lambda ln: "SL = [0.30, 0.25, 0.375]")
    path = write(tmp_path, text)
    expect_error(path, at(text, r'^SL\s*='), "output 'v'",
                 "'SL'", "a1 = 0.3 > a2 = 0.25")
    text = edit_line(shipped_text(), r"^S\s*=",
                     lambda ln: "S = [0.6, 0.5, 0.8]")
    path = write(tmp_path, text, "rel.toml")
    expect_error(path, at(text, r'^S\s*='), "reliability 'S'",
                 "a1 = 0.6 > a2 = 0.5")


def test_reliability_outside_unit_interval(tmp_path):
    text = edit_line(shipped_text(), r"^A\s*=",
                     lambda ln: "A = [0.9, 1.0, 1.1]")
    path = write(tmp_path, text)
    expect_error(path, at(text, r'^A\s*='), "reliability 'A'",
                 "[0, 1]")


def test_unknown_reliability_of_an_input(tmp_path):
    pat = r'^reliability\s*=\s*"U"\s*# antecedent reliability of every D'
    text = edit_line(shipped_text(), pat,
                     lambda ln: ln.replace('"U"', '"X"', 1))
    path = write(tmp_path, text)
    expect_error(path, at(text, r'^reliability\s*=\s*.X.'),
                 "input 'D'", "unknown reliability 'X'")


def test_unknown_default_consequent_reliability(tmp_path):
    pat = r'^consequent_reliability\s*='
    text = edit_line(shipped_text(), pat,
                     lambda ln: 'consequent_reliability = "Often"')
    path = write(tmp_path, text)
    expect_error(path, at(text, pat),
                 "consequent_reliability", "'Often'")


@pytest.mark.parametrize("new", [
    'VN   = ["abc", 0.20, 0.40]',
    'VN   = [0.10, "abc", 0.40]',
    'VN   = [0.10, true, 0.40]',
])
def test_non_numeric_vertex(tmp_path, new):
    text = edit_line(shipped_text(), r"^VN\s*=", lambda ln: new)
    path = write(tmp_path, text)
    expect_error(path, at(text, r'^VN\s*='), "input 'D'",
                 "'VN'", "three numbers")


@pytest.mark.parametrize("new", ["VN   = [0.10, 0.20]",
                                 "VN   = [0.10, 0.20, 0.30, 0.40]",
                                 "VN   = 0.2"])
def test_wrong_vertex_count(tmp_path, new):
    text = edit_line(shipped_text(), r"^VN\s*=", lambda ln: new)
    path = write(tmp_path, text)
    expect_error(path, at(text, r'^VN\s*='), "'VN'",
                 "three numbers")


def test_cores_not_ascending_swapped_terms(tmp_path):
    text = shipped_text()
    vn = text.splitlines()[line_no(text, r"^VN\s*=") - 1]
    n_ = text.splitlines()[line_no(text, r"^N\s*=") - 1]
    text = edit_line(text, r"^VN\s*=", lambda ln: "@@N@@")
    text = edit_line(text, r"^N\s*=", lambda ln: vn)
    text = edit_line(text, r"^@@N@@$", lambda ln: n_)
    path = write(tmp_path, text)
    # file order now ... VVN (0.10), N (0.40), VN (0.20): VN is out of order
    expect_error(path, at(text, r'^VN\s*='), "input 'D'",
                 "'VN'", "ascending", "0.2 after 0.4")


def test_cores_not_ascending_equal_cores(tmp_path):
    text = edit_line(shipped_text(), r"^TVSP\s*=",
                     lambda ln: "TVSP = [0.0, 0.0, 10.0]")
    path = write(tmp_path, text)
    expect_error(path, at(text, r'^TVSP\s*='), "input 'phi_e'",
                 "'TVSP'", "ascending")


@pytest.mark.parametrize("key, value", [("rows", "heading"),
                                        ("columns", "dist")])
def test_unknown_rows_or_columns_input(tmp_path, key, value):
    pat = rf"^{key}\s*="
    text = edit_line(shipped_text(), pat, lambda ln: f'{key} = "{value}"')
    path = write(tmp_path, text)
    expect_error(path, at(text, pat), f"[rules] {key}",
                 f"'{value}'", "not an input")


def test_rows_equal_columns(tmp_path):
    text = edit_line(shipped_text(), r"^rows\s*=", lambda ln: 'rows = "D"')
    path = write(tmp_path, text)
    expect_error(path, at(text, r'^\[rules\]'), "two distinct")


def test_invalid_toml(tmp_path):
    text = edit_line(shipped_text(), r"^\[meta\]", lambda ln: "[meta")
    path = write(tmp_path, text)
    msg = expect_error(path, "not valid TOML")
    assert at(text, r'^\[meta$') in msg


@pytest.mark.parametrize("table, start, stop", [
    ("rules", "[rules]", None),                 # cut to the end of the file
    ("inputs", "[inputs.D]", "[outputs.v]"),
    ("reliability", "[reliability]", "[inputs.D]"),
])
def test_missing_table(tmp_path, table, start, stop):
    text = shipped_text()
    tail = "" if stop is None else text[text.index(stop):]
    text = text[:text.index(start)] + tail
    path = write(tmp_path, text)
    expect_error(path, f"missing table [{table}]")


def test_output_with_scale_but_no_value(tmp_path):
    text = shipped_text()
    path = write(tmp_path, text)
    expect_error(path, at(text, r'^scale\s*='), "'omega'",
                 "scale 'omega_max' has no value", scales=None)
    expect_error(path, "'omega_max'", scales={"other": 1.0})


@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf")])
def test_output_scale_must_be_positive_and_finite(tmp_path, value):
    path = write(tmp_path, shipped_text())
    expect_error(path, "'omega'", "omega_max", "positive",
                 scales={"omega_max": value})


def test_bad_output_bound(tmp_path):
    pat = r"^bound\s*=\s*\[0\.0, 0\.5\]"
    text = edit_line(shipped_text(), pat, lambda ln: "bound = [0.5, 0.0]")
    path = write(tmp_path, text)
    expect_error(path, at(text, r'^bound = \[0\.5'),
                 "output 'v'", "bound")


# ============================================================ valid edits
def test_edited_cell_changes_the_output(tmp_path):
    """OFF row, D = N: F,O -> SL,O. At that rule's core the type-1 map gives
    v = 0.25 (was 0.5) and Z-FL gives P(U) * 0.25; halfway to VN (D = 0.3)
    the type-1 map gives the bilinear (0.5 + 0.25) / 2."""
    off = r"^OFF\s+\|"
    text = edit_line(shipped_text(), off, lambda ln: set_cell(ln, 4, "SL,O"))
    path = write(tmp_path, text)
    rb = load_rule_base(path, scales=W6)
    assert rb.n_rules == 153
    fl1 = fuzzy_map("fl1", rule_base=path)
    zfl = fuzzy_map("zfl", rule_base=path)
    ref = fuzzy_map("fl1")
    assert fl1.evaluate(0.4, 0.0) == pytest.approx((0.25, 0.0), abs=1e-12)
    assert ref.evaluate(0.4, 0.0) == pytest.approx((0.5, 0.0), abs=1e-12)
    assert fl1.evaluate(0.3, 0.0) == pytest.approx((0.375, 0.0), abs=1e-12)
    assert zfl.evaluate(0.4, 0.0) == pytest.approx((0.85 * 0.25, 0.0),
                                                   abs=1e-12)
    # the neighbouring rule is untouched
    assert zfl.evaluate(0.8, 0.0) == pytest.approx((0.85 * 0.5, 0.0),
                                                   abs=1e-12)


def test_edited_consequent_reliability_scales_zfl_only(tmp_path):
    """OFF row, D = N: F,O -> F:A,O. Z-FL at the core gives P(F) * P(A) =
    0.5 * 5.9/6; the type-1 map neglects reliabilities (still 0.5)."""
    off = r"^OFF\s+\|"
    text = edit_line(shipped_text(), off, lambda ln: set_cell(ln, 4, "F:A,O"))
    path = write(tmp_path, text)
    rb = load_rule_base(path, scales=W6)
    i = [k for k in range(rb.n_rules)
         if rb.inputs[0].term_names[rb.antecedents[k, 0]] == "N"
         and rb.inputs[1].term_names[rb.antecedents[k, 1]] == "OFF"]
    assert len(i) == 1
    assert list(rb.consequent_reliability[i[0]]) == ["A", "U"]
    assert (rb.consequent_reliability == "A").sum() == 1
    zfl = fuzzy_map("zfl", rule_base=path)
    fl1 = fuzzy_map("fl1", rule_base=path)
    assert zfl.evaluate(0.4, 0.0) == pytest.approx((0.5 * 5.9 / 6, 0.0),
                                                   abs=1e-12)
    assert fl1.evaluate(0.4, 0.0) == pytest.approx((0.5, 0.0), abs=1e-12)
    # omega keeps reliability U: at (D = N, phi_e = SP = 35 deg) P(U) * 6
    assert zfl.evaluate(0.4, math.radians(35))[1] == pytest.approx(
        0.85 * 6.0, abs=1e-12)


def test_edited_default_consequent_reliability(tmp_path):
    pat = r'^consequent_reliability\s*='
    text = edit_line(shipped_text(), pat,
                     lambda ln: 'consequent_reliability = "S"')
    path = write(tmp_path, text)
    zfl = fuzzy_map("zfl", rule_base=path)
    # P(S) = 0.5 at every core
    assert zfl.evaluate(0.8, 0.0) == pytest.approx((0.25, 0.0), abs=1e-12)
    assert zfl.evaluate(0.8, math.radians(-90)) == pytest.approx(
        (0.0, -3.0), abs=1e-12)


def test_rule_base_object_accepted_by_fuzzy_map(tmp_path):
    rb = load_rule_base(scales=W6)
    m = fuzzy_map("zfl", rule_base=rb)
    assert m.evaluate(2.5, 0.0) == pytest.approx((0.425, 0.0), abs=1e-12)
