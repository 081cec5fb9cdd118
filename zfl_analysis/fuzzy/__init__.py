"""Fuzzy mathematics: triangular numbers, Z-numbers, rule bases, inference.

Nothing in this subpackage knows about robots or python-control.
"""
from .sets import membership, alpha_cuts, gmir, check_triangles, ALPHA_LEVELS
from .znumber import ZNumber
from .variables import LinguisticVariable, OutputVariable
from .rules import RuleBase, RuleBaseError
from .rulefile import load_rule_base, default_rule_base_path
from .zfl import ZFLInference
from .sugeno import SugenoInference
from .type2 import IntervalType2Inference
from .mamdani import MamdaniInference
from .mamdani_file import load_mamdani
from .sparse import sparsify, fill_gaps, is_complete, missing_cells
from .firing import RuleFiring, rule_firing
from .fis_model import FIS, FisError, FisMF, FisRule, FisVariable
from .fis_file import parse_fis, read_fis
from .fis_engine import FisInference
from .fis_convert import to_fis, write_fis

__all__ = [
    "membership", "alpha_cuts", "gmir", "check_triangles", "ALPHA_LEVELS",
    "ZNumber", "LinguisticVariable", "OutputVariable",
    "RuleBase", "RuleBaseError", "load_rule_base", "default_rule_base_path",
    "ZFLInference", "SugenoInference", "IntervalType2Inference",
    "MamdaniInference", "load_mamdani", "RuleFiring", "rule_firing",
    "sparsify", "fill_gaps", "is_complete", "missing_cells",
    "MamdaniInference", "load_mamdani",
    "FIS", "FisError", "FisMF", "FisRule", "FisVariable", "FisInference",
    "parse_fis", "read_fis", "to_fis", "write_fis",
]
