"""Reward-free offline data: the crash-safe store, explorers, collection, rendering, ExoRL import/export."""

from .store import Dataset, DatasetError

__all__ = ["Dataset", "DatasetError"]
