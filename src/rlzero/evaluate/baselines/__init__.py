"""Offline baselines on RLZero's dataset: TD3+BC and IQL on embedding-similarity rewards, SMODICE on states."""

from .common import MLPPolicy, OfflineData
from .iql import IQLConfig, iql_config, train_iql
from .rewards import embedded_transitions, similarity_rewards, standardise, text_query, video_query
from .smodice import SMODICEConfig, SMODICEPolicy, smodice_config, train_smodice
from .td3 import TD3Config, td3_config, train_td3

__all__ = [
    "IQLConfig", "MLPPolicy", "OfflineData", "SMODICEConfig", "SMODICEPolicy", "TD3Config", "embedded_transitions",
    "iql_config", "similarity_rewards", "smodice_config", "standardise", "td3_config", "text_query", "train_iql",
    "train_smodice", "train_td3", "video_query",
]
