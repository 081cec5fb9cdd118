"""zfl_analysis: Z-number fuzzy trajectory-tracking controllers as python-control systems."""
__version__ = "0.1.0"
