"""Forward-Backward behavior foundation model.

Importing this package (or :mod:`rlzero.bfm.model`) loads only inference code; the training side lives
in :mod:`rlzero.bfm.agent` and :mod:`rlzero.bfm.trainer` and is imported only when asked for.
"""

from rlzero.bfm.config import FBConfig, preset
from rlzero.bfm.model import CheckpointError, FBModel

__all__ = ["CheckpointError", "FBConfig", "FBModel", "preset"]
