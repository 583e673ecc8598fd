"""The local web page: choose a domain, type a prompt or upload a video, see the imagined / query,
projected and behaviour videos side by side with the stage timings and the return.

A thin shell over :mod:`rlzero.pipeline` (FastAPI + a small static page): everything it shows, a script
can do with ``RLZero.load(...).from_video(...)``.
"""

from ..lazy import lazy_attributes

__all__ = ["WebConfig", "create_app"]
# FastAPI and the pipeline load when the app is asked for, not when ``rlzero`` builds its command list.
__getattr__ = lazy_attributes(__name__, dict.fromkeys(__all__, "app"))
