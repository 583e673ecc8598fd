"""rlzero: zero-shot policies from language or video (imagine -> project -> imitate on an FB model)."""

__version__ = "0.1.0"
