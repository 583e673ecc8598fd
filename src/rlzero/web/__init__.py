"""The local web page: choose a domain, type a prompt or upload a video, see the imagined / query,
projected and behaviour videos side by side with the stage timings and the return.

A thin shell over :mod:`rlzero.pipeline` (FastAPI + a small static page): everything it shows, a script
can do with ``RLZero.load(...).from_video(...)``.
"""

from .app import WebConfig, create_app

__all__ = ["WebConfig", "create_app"]
