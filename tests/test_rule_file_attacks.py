"""A catalogue of malformed rule files, each refused with one clear error.

Every attack is a modified copy of a shipped file (or raw bytes) written
into ``tmp_path``.  Each must raise :class:`RuleBaseError` (never another
exception) whose message is one line containing the file name, the
``line N`` of the fault — found by this test with a regular expression in
the text it wrote — and the key or field at fault.  The only errors
without a line are those that have none: a missing top-level table, a file
over the size limit (refused before it is read), nesting too deep for the
parser, a missing file or a directory.

The first block is the adversarial review's findings (unknown keys, the
silently accepted values, the crashes with no file or line, the size
limit); the rest are further attacks on every key of both formats.  A few
valid edits close the file: what the checks must still accept.
"""
import math
import re

import numpy as np
import pytest

from zfl_analysis.cli import main
from zfl_analysis.fuzzy import RuleBaseError, load_mamdani, load_rule_base
from zfl_analysis.maps import fuzzy_map

from _rulefiles import shipped_mamdani_text as mamdani_text, shipped_text

W6 = {"omega_max": 6.0}


# ------------------------------------------------------------ text edits
def sub(old, new):
    """An edit replacing the first occurrence of `old` outside a comment."""
    def edit(text):
        start = 0
        while True:
            i = text.index(old, start)          # ValueError: not found
            if "#" not in text[text.rfind("\n", 0, i) + 1:i]:
                return text[:i] + new + text[i + len(old):]
            start = i + 1
    return edit


def chain(*edits):
    def edit(text):
        for e in edits:
            text = e(text)
        return text
    return edit


def cut(start, stop):
    """Remove the text from `start` (included) to `stop` (excluded)."""
    def edit(text):
        return text[:text.index(start)] + text[text.index(stop):]
    return edit


def ruspini_terms(prefix, n, lo, hi):
    c = np.linspace(lo, hi, n).tolist()
    return "".join(
        f"{prefix}{k} = [{c[max(k - 1, 0)]!r}, {c[k]!r}, {c[min(k + 1, n - 1)]!r}]\n"
        for k in range(n))


def replace_terms(section, body):
    """Replace the body of ``[<section>.terms]`` by `body`."""
    def edit(text):
        head = f"[{section}.terms]\n"
        start = text.index(head) + len(head)
        stop = text.index("\n[", start) + 1 if "\n[" in text[start:] else len(text)
        return text[:start] + body + "\n" + text[stop:]
    return edit


def line_of(data, pattern):
    """1-based line of the first line of `data` matching `pattern`."""
    text = data.decode("utf-8", "replace") if isinstance(data, bytes) else data
    for i, line in enumerate(text.split("\n")):
        if re.search(pattern, line):
            return i + 1
    raise AssertionError(f"no line matches {pattern!r}")


# --------------------------------------------------------------- attacks
# (id, edit of the shipped text -> str or bytes, line regex or None,
#  substrings the message must contain)
RULE_ATTACKS = [
    # ---- the review: unknown keys and tables are errors, with a suggestion
    ("typo_scale", sub('scale = "omega_max"', 'scael = "omega_max"'),
     r"^scael", ["unknown key 'scael'", "did you mean 'scale'?"]),
    ("typo_table", sub("[meta]", "[metta]"), r"^\[metta\]",
     ["unknown table [metta]", "did you mean 'meta'?"]),
    ("typo_rules_key", sub('columns = "D"', 'colums = "D"'), r"^colums",
     ["[rules]", "unknown key 'colums'", "did you mean 'columns'?"]),
    ("typo_input_key", sub('description = "distance', 'descripton = "distance'),
     r"^descripton", ["[inputs.D]", "did you mean 'description'?"]),
    ("typo_output_key", sub("bound = [0.0, 0.5]", "bond = [0.0, 0.5]"),
     r"^bond", ["[outputs.v]", "did you mean 'bound'?"]),
    ("typo_meta_key", sub('name = "paper_table1"', 'nmae = "paper_table1"'),
     r"^nmae", ["[meta]", "unknown key 'nmae'", "did you mean 'name'?"]),
    ("typo_terms_table", sub("[inputs.D.terms]", "[inputs.D.term]"),
     r"^\[inputs.D.term\]", ["unknown table [inputs.D.term]",
                             "did you mean 'terms'?"]),
    ("unknown_top_key", lambda t: 'version = "2"\n' + t, r"^version",
     ["unknown key 'version'", "allowed: meta"]),
    # ---- the review: values accepted without a word
    ("bound_booleans", sub("bound = [0.0, 0.5]", "bound = [false, true]"),
     r"^bound = \[false", ["output 'v'", "bound", "numbers"]),
    ("consequent_outside_bound",
     sub("F  = [ 0.375, 0.500, 0.625]", "F  = [ 0.375, 0.600, 0.825]"),
     r"^F  = \[ 0.375, 0.600", ["output 'v' term 'F'", "GMIR", "0.6",
                                "outside the bound", "clip = true"]),
    ("consequent_outside_scaled_bound",
     sub("P  = [ 0.75,  1.00,  1.25]", "P  = [ 0.75,  1.10,  1.25]"),
     r"^P  = ", ["output 'omega' term 'P'", "outside the bound"]),
    ("reliability_all_zero", sub("U = [0.7, 0.85, 1.0]", "U = [0, 0, 0]"),
     r"^U = \[0, 0, 0\]", ["reliability 'U'", "[0, 0, 0]"]),
    ("singleton_input_term",
     sub("VN   = [0.10, 0.20, 0.40]", "VN   = [0.20, 0.20, 0.20]"),
     r"^VN   = \[0.20, 0.20", ["input 'D' term 'VN'", "singleton",
                               "singletons = [...]"]),
    # ---- the review: crashes with no file or line
    ("rows_is_a_list", sub('rows = "phi_e"', 'rows = ["phi_e"]'), r"^rows",
     ["[rules] rows", "['phi_e']", "is not an input"]),
    ("input_is_a_number",
     chain(cut("[inputs.D]\n", "[inputs.phi_e]"),
           sub("[inputs.phi_e]\n", "[inputs]\nD = 5\n\n[inputs.phi_e]\n")),
     r"^D = 5", ["input 'D' must be a table", "an integer 5"]),
    ("binary_garbage", lambda t: bytes(range(256)) * 4, r"\x0b",
     ["not UTF-8 text", "byte 0x80"]),
    ("latin1_comment",
     lambda t: t.replace("# too very far", "# trop loin \xe9").encode("latin-1"),
     r"trop loin", ["not UTF-8 text", "byte 0xe9"]),
    ("not_toml", lambda t: "this is not a rule file\n", r"^this is",
     ["not valid TOML"]),
    ("nul_byte", sub("# zero\n", "# ze\x00ro\n"), r"# ze\x00ro",
     ["not valid TOML"]),
    ("truncated_in_table", lambda t: t[:t.index("LN    |") + 20], r"^LN    \|",
     ["not valid TOML"]),
    ("gap_between_input_terms",
     chain(sub("N    = [0.20, 0.40, 0.80]", "N    = [0.20, 0.40, 0.50]"),
           sub("F    = [0.40, 0.80, 1.20]", "F    = [0.60, 0.80, 1.20]")),
     r"^N    = \[0.20, 0.40, 0.50\]", ["input 'D'", "no term covers 0.5",
                                       "'N' and 'F'"]),
    ("unknown_input_unit", sub('unit = "m"\n', 'unit = "cm"\n'), r'^unit = "cm"',
     ["input 'D'", "unit 'cm'"]),
    # ---- types everywhere
    ("vertex_is_a_date", sub("VN   = [0.10, 0.20, 0.40]", "VN   = [0.10, 1979-05-27, 0.40]"),
     r"^VN", ["input 'D' term 'VN'", "three numbers"]),
    ("vertex_is_nan", sub("VN   = [0.10, 0.20, 0.40]", "VN   = [0.10, nan, 0.40]"),
     r"^VN", ["'VN'", "finite"]),
    ("vertex_huge_int", sub("VN   = [0.10, 0.20, 0.40]", "VN   = [0.10, 0.20, " + "9" * 400 + "]"),
     r"^VN", ["'VN'", "magnitude at most 1e+12"]),
    ("vertex_1e300", sub("TVF  = [1.80, 2.50, 2.50]", "TVF  = [1.80, 2.50, 1e300]"),
     r"^TVF", ["'TVF'", "magnitude"]),
    ("term_is_a_table", sub("VN   = [0.10, 0.20, 0.40]", "VN   = { a = 1 }"),
     r"^VN", ["'VN'", "three numbers"]),
    ("terms_is_a_number", chain(cut("[inputs.D.terms]", "[inputs.phi_e]"),
                                sub('reliability = "U"       # antecedent',
                                    'terms = 5\nreliability = "U"  # antecedent')),
     r"^terms = 5", ["input 'D'", "needs a non-empty table [inputs.D.terms]"]),
    ("terms_empty", replace_terms("inputs.D", ""), r"^\[inputs.D.terms\]",
     ["input 'D'", "non-empty table"]),
    ("unit_is_a_number", sub('unit = "m"\n', "unit = 5\n"), r"^unit = 5",
     ["input 'D': unit", "must be a string", "an integer"]),
    ("description_is_an_array", sub('description = "forward speed command"',
                                    'description = ["forward"]'),
     r'^description = \["forward', ["output 'v': description", "a string"]),
    ("input_reliability_number", sub('reliability = "U"       # antecedent',
                                     "reliability = 0.85  # antecedent"),
     r"^reliability = 0.85", ["input 'D'", "unknown reliability 0.85"]),
    ("reliability_is_a_string", sub("S = [0.2, 0.5, 0.8]", 'S = "sometimes"'),
     r"^S = ", ["reliability 'S'", "three numbers"]),
    ("reliability_table_is_an_array", chain(
        cut("[reliability]\n", "[inputs.D]"),
        lambda t: "reliability = [[0.7, 0.85, 1.0]]\n" + t),
     r"^reliability = \[\[", ["[reliability] must be a table", "an array"]),
    ("rules_as_array_of_tables", sub("[rules]\n", "[[rules]]\n"), r"^\[\[rules\]\]",
     ["[rules] must be a table", "an array"]),
    ("bound_equal_ends", sub("bound = [0.0, 0.5]", "bound = [0.5, 0.5]"),
     r"^bound = \[0.5, 0.5\]", ["output 'v': bound", "low < high"]),
    ("bound_three_numbers", sub("bound = [0.0, 0.5]", "bound = [0.0, 0.25, 0.5]"),
     r"^bound = \[0.0, 0.25", ["output 'v': bound", "[low, high]"]),
    ("bound_is_a_number", sub("bound = [0.0, 0.5]", "bound = 0.5"),
     r"^bound = 0.5", ["output 'v': bound"]),
    ("bound_infinite", sub("bound = [0.0, 0.5]", "bound = [0.0, inf]"),
     r"^bound = \[0.0, inf\]", ["output 'v': bound", "finite"]),
    ("bound_missing", sub("bound = [0.0, 0.5]\n", ""), r"^\[outputs.v\]$",
     ["output 'v'", "missing key 'bound'"]),
    ("scale_is_a_number", sub('scale = "omega_max"', "scale = 6.0"),
     r"^scale = 6", ["output 'omega': scale", "a string"]),
    ("scale_unknown_name", sub('scale = "omega_max"', 'scale = "omega_maxx"'),
     r"^scale = ", ["output 'omega'", "'omega_maxx' has no value"]),
    ("clip_is_a_string", sub("bound = [0.0, 0.5]", 'bound = [0.0, 0.5]\nclip = "yes"'),
     r"^clip", ["output 'v': clip", "true or false"]),
    ("singleton_output_undeclared",
     sub("O  = [-0.125, 0.000, 0.125]", "O  = [0.0, 0.0, 0.0]"),
     r"^O  = \[0.0, 0.0, 0.0\]", ["output 'v' term 'O'", "singleton"]),
    ("singletons_not_a_singleton", sub('unit = "m"\n', 'unit = "m"\nsingletons = ["VN"]\n'),
     r"^VN   = ", ["input 'D' term 'VN'", "listed in singletons but is not one"]),
    ("singletons_unknown_term", sub('unit = "m"\n', 'unit = "m"\nsingletons = ["XX"]\n'),
     r"^singletons", ["input 'D': singletons lists 'XX'"]),
    ("singletons_is_a_string", sub('unit = "m"\n', 'unit = "m"\nsingletons = "VN"\n'),
     r"^singletons", ["input 'D': singletons", "an array of strings"]),
    ("meta_name_number", sub('name = "paper_table1"', "name = 1"), r"^name = 1",
     ["[meta] name", "a string"]),
    ("rules_table_number", lambda t: t[:t.index('table = """')] + "table = 5\n",
     r"^table = 5", ["[rules] table", "a string"]),
    ("rules_table_blank", lambda t: t[:t.index('table = """')] + 'table = "  "\n',
     r'^table = "  "', ["[rules] table is empty"]),
    ("rules_outputs_string", sub('outputs = ["v", "omega"]', 'outputs = "v"'),
     r"^outputs = ", ["[rules] outputs", "an array of strings"]),
    ("rules_outputs_order", sub('outputs = ["v", "omega"]', 'outputs = ["omega", "v"]'),
     r"^outputs = ", ["[rules] outputs", "in order"]),
    ("rules_missing_rows", sub('rows = "phi_e"\n', ""), r"^\[rules\]",
     ["[rules]: missing key 'rows'"]),
    ("consequent_reliability_number", sub('consequent_reliability = "U"', "consequent_reliability = 1"),
     r"^consequent_reliability", ["consequent_reliability", "unknown reliability 1"]),
    # ---- names the rule table could not refer to
    ("input_name_with_space", chain(sub("[inputs.D]", '[inputs."D x"]'),
                                    sub("[inputs.D.terms]", '[inputs."D x".terms]')),
     r'^\[inputs."D x"\]$', ["input name 'D x' is not a valid name"]),
    ("term_name_with_comma", sub("SL = [ 0.125", '"S,L" = [ 0.125'), r'^"S,L"',
     ["output 'v' term 'S,L' is not a valid name"]),
    ("reliability_name_with_colon", sub("A = [0.9, 1.0, 1.0]", '"A:B" = [0.9, 1.0, 1.0]'),
     r'^"A:B"', ["reliability term 'A:B' is not a valid name"]),
    # ---- the rule table
    ("cell_empty_reliability", lambda t: re.sub(r"(?m)^(LN\s+\|\s+)O,N", r"\1O,N:", t),
     r"^LN\s+\|", ["rule (phi_e=LN, D=OFF)", "field 'omega'", "unknown reliability ''"]),
    ("cell_three_consequents", lambda t: re.sub(r"(?m)^(LN\s+\|\s+)O,N", r"\1O,N,O", t),
     r"^LN\s+\|", ["rule (phi_e=LN, D=OFF)", "2 consequents"]),
    ("row_without_bar", lambda t: re.sub(r"(?m)^LN\s+\|", "LN   ", t),
     r"^LN\s+O,N", ["table row", "expected 'TERM | cells'"]),
    ("header_missing", lambda t: re.sub(r"(?m)^\s+OFF\s+TVVN.*\n", "", t),
     r"^TVLN\s+\|", ["table header", "unknown D term 'TVLN'",
                     "must list the D terms"]),
    # ---- shape limits
    ("three_inputs", sub("[outputs.v]\n", '[inputs.X]\nunit = "m"\n[inputs.X.terms]\n'
                                          "A = [0, 0, 1]\nB = [0, 1, 1]\n\n[outputs.v]\n"),
     r"^\[inputs.X\]", ["[inputs] must define exactly two inputs", "got 3"]),
    ("one_input", cut("[inputs.phi_e]", "[outputs.v]"), r"^\[inputs.D\]$",
     ["[inputs] must define exactly two inputs", "got 1"]),
    ("too_many_terms", replace_terms("inputs.D", ruspini_terms("T", 65, 0.0, 2.5)),
     r"^\[inputs.D.terms\]", ["input 'D'", "65 terms", "2 to 64"]),
    ("too_many_rules", replace_terms("inputs.D", ruspini_terms("T", 61, 0.0, 2.5)),
     r"^\[inputs.phi_e.terms\]", ["61 x 17", "1037 rules", "at most 1024"]),
    ("too_many_outputs", sub("[rules]\n", "".join(
        f"[outputs.x{k}]\nbound = [0, 1]\n[outputs.x{k}.terms]\nA = [0, 0.5, 1]\n"
        for k in range(7)) + "[rules]\n"), r"^\[outputs.v\]",
     ["[outputs]", "9 outputs", "1 to 8"]),
    ("too_many_reliabilities", sub("A = [0.9, 1.0, 1.0]", "A = [0.9, 1.0, 1.0]\n" + "".join(
        f"R{k} = [0.5, 0.6, 0.7]\n" for k in range(30))), r"^\[reliability\]",
     ["[reliability]", "33 terms", "1 to 32"]),
    ("cores_closer_than_resolution",
     sub("TVSP = [   0.0,    5.0,   10.0]", "TVSP = [   0.0,    1e-9,   10.0]"),
     r"^TVSP", ["input 'phi_e' term 'TVSP'", "closer than 1e-09"]),
    ("duplicate_key", sub("S = [0.2, 0.5, 0.8]", "S = [0.2, 0.5, 0.8]\nS = [0.2, 0.5, 0.9]"),
     r"^S = \[0.2, 0.5, 0.9\]", ["not valid TOML", "Cannot overwrite a value"]),
    ("int_of_5000_digits", sub("VN   = [0.10, 0.20, 0.40]", "VN   = [0.10, 0.20, " + "9" * 5000 + "]"),
     r"^VN", ["not valid TOML", "more than 4300 digits"]),
    # ---- encodings and whole files
    ("utf16", lambda t: t.encode("utf-16"), r"^.", ["not UTF-8 text", "byte 0xff"]),
    ("empty_file", lambda t: "", None, ["missing table [reliability]"]),
    ("missing_rules_table", lambda t: t[:t.index("[rules]")], None,
     ["missing table [rules]"]),
    ("too_large", lambda t: t + "#" * (256 * 1024), None,
     ["bytes", "at most 262144 bytes (256 KiB)"]),
    ("nested_too_deeply", lambda t: "a = " + "[" * 5000 + "]" * 5000 + "\n" + t,
     None, ["nested too deeply"]),
    # the TOML parser's time is quadratic in a key's dotted parts (this one
    # would take minutes and gigabytes): refused before parsing
    ("dotted_key_chain", lambda t: t + "\n[rules.x" + ".b" * 100000 + "]\n",
     r"^\[rules\.x\.b", ["more than 8 dotted parts"]),
]

MAMDANI_ATTACKS = [
    ("typo_tables", sub("[tables]", "[tablez]"), r"^\[tablez\]",
     ["unknown table [tablez]", "did you mean 'tables'?"]),
    ("typo_grid_points", sub("grid_points = 201", "grid_point = 201"),
     r"^grid_point = ", ["[outputs.Kp_prime]", "did you mean 'grid_points'?"]),
    ("grid_points_float", sub("grid_points = 201", "grid_points = 201.5"),
     r"^grid_points = 201.5", ["outputs.Kp_prime.grid_points", "integer in [2, 2001]"]),
    ("grid_points_bool", sub("grid_points = 201", "grid_points = true"),
     r"^grid_points = true", ["outputs.Kp_prime.grid_points", "integer"]),
    ("grid_points_huge", sub("grid_points = 201", "grid_points = 1000000000"),
     r"^grid_points = 1000000000", ["grid_points", "[2, 2001]"]),
    ("universe_booleans", sub("universe = [0.0, 1.0]", "universe = [false, true]"),
     r"^universe = \[false", ["outputs.Kp_prime.universe", "numbers"]),
    ("output_singleton", sub("S = [0.0, 0.0, 1.0]         # Small",
                             "S = [0.5, 0.5, 0.5]"), r"^S = \[0.5",
     ["outputs.Kp_prime term 'S'", "singleton"]),
    ("output_term_outside_universe", sub("S = [0.0, 0.0, 1.0]         # Small",
                                         "S = [-2.0, -1.5, -1.0]"), r"^S = \[-2.0",
     ["outputs.Kp_prime term 'S'", "no area inside the universe"]),
    ("output_term_between_grid_points", sub("S = [0.0, 0.0, 1.0]         # Small",
                                            "S = [0.5010, 0.5015, 0.5020]"),
     r"^S = \[0.5010", ["outputs.Kp_prime term 'S'", "201-point grid"]),
    ("input_gap", sub("ZO = [-0.3333333333333333, 0.0, 0.3333333333333333]\n"
                      "PS = [0.0, 0.3333333333333333, 0.6666666666666666]\n"
                      "PM = [0.3333333333333333, 0.6666666666666666, 1.0]\n"
                      "PB = [0.6666666666666666, 1.0, 1.0]\n\n[inputs.de.terms]",
                      "ZO = [-0.3333333333333333, 0.0, 0.1]\n"
                      "PS = [0.2, 0.3333333333333333, 0.6666666666666666]\n"
                      "PM = [0.3333333333333333, 0.6666666666666666, 1.0]\n"
                      "PB = [0.6666666666666666, 1.0, 1.0]\n\n[inputs.de.terms]"),
     r"^ZO = \[-0.3333333333333333, 0.0, 0.1\]", ["inputs.e", "no term covers"]),
    ("input_singleton", sub("ZO = [-0.3333333333333333, 0.0, 0.3333333333333333]",
                            "ZO = [0.0, 0.0, 0.0]"), r"^ZO = \[0.0, 0.0, 0.0\]",
     ["inputs.e term 'ZO'", "singleton"]),
    ("input_is_a_number", chain(cut("[inputs.e.terms]", "[inputs.de.terms]"),
                                sub("[inputs.de.terms]", "[inputs]\ne = 5\n[inputs.de.terms]")),
     r"^e = 5", ["inputs.e must be a table", "an integer"]),
    ("table_is_a_number", lambda t: t[:t.index('alpha = """')] + "alpha = 5\n",
     r"^alpha = 5", ["tables.alpha must be a string", "an integer"]),
    ("meta_number", sub('name = "zhao_fgs_pid"', "name = 3"), r"^name = 3",
     ["[meta] name", "a string"]),
    ("binary", lambda t: b"\x00\xff" * 100, r".", ["not UTF-8 text"]),
    ("row_unknown_term", sub("ZO: S S S B S S S", "ZO: S S S X S S S"),
     r"^ZO: S S S X", ["tables.Kp_prime", "row ZO, column ZO", "unknown term 'X'"]),
    ("three_inputs", sub("# --------------------------------------------------------------- outputs",
                         "[inputs.x.terms]\nA = [0, 0, 1]\nB = [0, 1, 1]\n"),
     r"^\[inputs.x.terms\]", ["[inputs] must define exactly two inputs", "got 3"]),
    ("too_large", lambda t: t + "#" * (256 * 1024), None, ["at most 262144 bytes"]),
]


def _run(loader, tmp_path, text, edit, pattern, substrings, name):
    data = edit(text)
    path = tmp_path / f"{name}.toml"
    if isinstance(data, bytes):
        path.write_bytes(data)
    else:
        path.write_text(data, encoding="utf-8")
    with pytest.raises(RuleBaseError) as info:
        loader(path)
    msg = str(info.value)
    assert "\n" not in msg, msg
    assert str(path) in msg, msg
    if pattern is not None:
        assert f"line {line_of(data, pattern)}:" in msg, msg
    for s in substrings:
        assert s in msg, f"{s!r} not in {msg!r}"
    return msg


@pytest.mark.parametrize("name, edit, pattern, substrings", RULE_ATTACKS,
                         ids=[a[0] for a in RULE_ATTACKS])
def test_rule_file_attack_is_one_clear_error(tmp_path, name, edit, pattern,
                                             substrings):
    _run(lambda p: load_rule_base(p, scales=W6), tmp_path, shipped_text(),
         edit, pattern, substrings, name)


@pytest.mark.parametrize("name, edit, pattern, substrings", MAMDANI_ATTACKS,
                         ids=[a[0] for a in MAMDANI_ATTACKS])
def test_mamdani_file_attack_is_one_clear_error(tmp_path, name, edit, pattern,
                                                substrings):
    _run(load_mamdani, tmp_path, mamdani_text(), edit, pattern, substrings,
         name)


def test_catalogue_size():
    """The counts quoted in the hardening report."""
    assert len(RULE_ATTACKS) == len({a[0] for a in RULE_ATTACKS}) >= 70
    assert len(MAMDANI_ATTACKS) >= 18


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(FileNotFoundError) as info:
        load_rule_base(tmp_path / "nope.toml", scales=W6)
    assert isinstance(info.value, RuleBaseError)
    assert "nope.toml" in str(info.value)
    with pytest.raises(RuleBaseError, match="not a regular file"):
        load_rule_base(tmp_path, scales=W6)
    with pytest.raises(RuleBaseError, match="cannot read"):
        load_mamdani(tmp_path / "nope.toml")


@pytest.mark.parametrize("value", ["6", True, None, float("nan"), -6.0])
def test_bad_scale_values_name_the_file_and_line(tmp_path, value):
    path = tmp_path / "rules.toml"
    path.write_text(shipped_text(), encoding="utf-8")
    with pytest.raises(RuleBaseError) as info:
        load_rule_base(path, scales={"omega_max": value})
    msg = str(info.value)
    assert str(path) in msg and "'omega_max'" in msg
    assert f"line {line_of(shipped_text(), r'^scale')}:" in msg


def test_fl_pid_refuses_tables_not_covering_its_inputs(tmp_path):
    """Cores on [-0.5, 0.5] load, but the loops feed e_hat in [-1, 1]."""
    from zfl_analysis.systems.controllers.fuzzy_pid import fuzzy_pid_controller
    text = mamdani_text()
    head = "[inputs.e.terms]"
    body = text[text.index(head):text.index("[inputs.de.terms]")]
    narrow = re.sub(r"-?\d+\.\d+", lambda m: repr(float(m.group()) / 2), body)
    path = tmp_path / "narrow.toml"
    path.write_text(text.replace(body, narrow), encoding="utf-8")
    load_mamdani(path)
    with pytest.raises(RuleBaseError, match=r"narrow.toml.*input 'e'.*\[-1, 1\]"):
        fuzzy_pid_controller(tables=str(path))


# ============================================================= CLI
@pytest.mark.parametrize("name", ["typo_scale", "binary_garbage",
                                  "input_is_a_number", "too_large",
                                  "consequent_outside_bound",
                                  "nested_too_deeply"])
def test_cli_prints_one_line_and_exits_2(tmp_path, capsys, name):
    _, edit, _, substrings = RULE_ATTACKS[[a[0] for a in RULE_ATTACKS].index(name)]
    data = edit(shipped_text())
    path = tmp_path / f"{name}.toml"
    (path.write_bytes if isinstance(data, bytes) else path.write_text)(data)
    status = main(["run", "--controller", "fl1", "--rule-base", str(path)])
    out, err = capsys.readouterr()
    assert status == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("zfl-analysis: error: bad rule-base file")
    assert f"{name}.toml" in lines[0]
    assert all(s in lines[0] for s in substrings)


# ====================================================== valid edits
def test_declared_singleton_and_clip_load_and_evaluate(tmp_path):
    """A declared singleton input term and ``clip = true`` with a
    consequent above the bound both load; commands stay finite and inside
    the bound (the singleton's core is a rule point: at D = 0.2, phi_e = 0
    the type-1 map gives that rule's consequent, F's GMIR clipped to 0.5)."""
    text = shipped_text()
    text = text.replace("VN   = [0.10, 0.20, 0.40]", "VN   = [0.20, 0.20, 0.20]")
    text = text.replace('unit = "m"\n', 'unit = "m"\nsingletons = ["VN"]\n', 1)
    text = text.replace("F  = [ 0.375, 0.500, 0.625]", "F  = [ 0.375, 0.600, 0.825]")
    text = text.replace("bound = [0.0, 0.5]", "bound = [0.0, 0.5]\nclip = true")
    path = tmp_path / "ok.toml"
    path.write_text(text, encoding="utf-8")
    for name in ("zfl", "fl1", "fl2"):
        m = fuzzy_map(name, rule_base=path)
        for x in [(0.0, 0.0), (0.2, 0.0), (0.15, 0.1), (3.0, -math.pi)]:
            y = m.evaluate(*x)
            assert all(math.isfinite(v) for v in y)
            assert 0.0 <= y[0] <= 0.5 and -6.0 <= y[1] <= 6.0
    assert fuzzy_map("fl1", rule_base=path).evaluate(0.2, 0.0)[0] == 0.5


@pytest.mark.parametrize("variant", ["crlf", "bom", "inline_tables"])
def test_equivalent_spellings_load_the_same_rules(tmp_path, variant):
    text = shipped_text()
    if variant == "crlf":
        data = text.replace("\n", "\r\n").encode("utf-8")
    elif variant == "bom":
        data = b"\xef\xbb\xbf" + text.encode("utf-8")
    else:
        data = text.replace(
            '[outputs.v.terms]\nO  = [-0.125, 0.000, 0.125]   # zero\n'
            'SL = [ 0.125, 0.250, 0.375]   # slow\n'
            'F  = [ 0.375, 0.500, 0.625]   # fast\n',
            'terms = { O = [-0.125, 0.0, 0.125], SL = [0.125, 0.25, 0.375], '
            'F = [0.375, 0.5, 0.625] }\n').encode("utf-8")
        assert data != text.encode("utf-8")
    path = tmp_path / "same.toml"
    path.write_bytes(data)
    a, b = load_rule_base(scales=W6), load_rule_base(path, scales=W6)
    np.testing.assert_array_equal(a.antecedents, b.antecedents)
    np.testing.assert_array_equal(a.consequents, b.consequents)
    for va, vb in zip(a.inputs + a.outputs, b.inputs + b.outputs):
        np.testing.assert_array_equal(va.triangles, vb.triangles)
