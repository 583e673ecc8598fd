"""Text prompts without a video-language model: the agent's own clips captioned from their states
(:mod:`.features`, :mod:`.describe`), searchable by an offline sentence encoder (:mod:`.library`), built
by `rlzero caption` (:mod:`.build`) from the grounding set and from z rollouts (:mod:`.behaviours`)."""
