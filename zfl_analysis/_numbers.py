"""How numbers are written: the one formatter of every table and report.

Two precisions, both from :func:`format_number`:

- **tables** (the CSV files of ``zfl-analysis reproduce`` and ``reproduce
  --plant p3dx``, the text table of ``zfl-analysis run``):
  :data:`TABLE_DIGITS` = 6 significant digits, ``format_value``; a
  controller whose results are known to fewer digits declares its own
  precision (``ControllerSpec.table_digits``: NMPC solved by FATROP to
  tol 1e-6, 4 digits) and its rows are written with ``format_value(x,
  digits)``. A metric
  that another machine computes a few ulps apart (BLAS and libm differ in
  the last bits; a well-conditioned closed loop keeps it far below the
  6th digit) then prints the same text, so a user's run can be compared with the
  committed files byte for byte; a difference in the 6th digit is a real
  one. Values are read back with ``float()``.
- **reports** (Markdown tables): 3 significant digits, fixed-point between
  1e-3 and 1000 (``0.0123``, ``12.3``), exponent notation outside.

>>> format_value(6.37533686758341)
'6.37534'
>>> format_number(0.012345)
'0.0123'
"""
import math

__all__ = ["TABLE_DIGITS", "check_digits", "format_number", "format_value"]

#: Significant digits of every number written to a CSV table.
TABLE_DIGITS = 6


def format_number(value, digits=3):
    """`value` with `digits` significant digits, for people.

    Parameters
    ----------
    value : float, int or None
    digits : int, default 3

    Returns
    -------
    str
        ``"–"`` for None or nan, ``"∞"``/``"−∞"``, ``"0"``; fixed-point
        between 1e-3 and 1000, ``"%.{digits}g"`` outside.

    Examples
    --------
    >>> format_number(12.345), format_number(1.5e-6), format_number(None)
    ('12.3', '1.5e-06', '–')
    """
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, float) and math.isinf(value):
        return "∞" if value > 0 else "−∞"
    if value == 0:
        return "0"
    mag = abs(value)
    if mag >= 1000 or mag < 1e-3:
        return f"{value:.{digits}g}"
    decimals = max(0, digits - 1 - int(math.floor(math.log10(mag))))
    return f"{value:.{decimals}f}"


def check_digits(digits, where="digits"):
    """`digits` as an int in [1, 17] (a double has at most 17 significant
    digits), or an error naming `where` and the value."""
    if isinstance(digits, bool) or not isinstance(digits, int) \
            or not 1 <= digits <= 17:
        raise ValueError(f"{where} must be an integer in [1, 17] "
                         f"(significant digits), got {digits!r}")
    return digits


def format_value(value, digits=TABLE_DIGITS):
    """`value` as written to a CSV table: `digits` significant digits
    (default :data:`TABLE_DIGITS`, ``%.6g``); ``nan``, ``inf``, ``-inf`` as
    Python spells them.

    Parameters
    ----------
    value : float or int
    digits : int, default :data:`TABLE_DIGITS`
        Significant digits, 1-17 (a controller's declared precision,
        ``ControllerSpec.table_digits``).

    Examples
    --------
    >>> format_value(0.1 + 0.2), format_value(float("nan")), format_value(2)
    ('0.3', 'nan', '2')
    >>> format_value(0.713802039, digits=4)
    '0.7138'
    """
    if digits != TABLE_DIGITS:
        check_digits(digits)
    return f"{float(value):.{digits}g}"
