"""Evaluation: rollouts with ground-truth returns, zero-shot reward inference, benchmarks' building blocks."""
