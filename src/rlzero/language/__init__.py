"""Text prompts without a video-language model: the agent's own clips captioned from their states
(:mod:`.features`, :mod:`.describe`), searchable by an offline sentence encoder (:mod:`.library`), built
by `rlzero caption` (:mod:`.build`) from the grounding set and from z rollouts (:mod:`.behaviours`)."""

#: How a text prompt becomes a z. ``behaviours``: the z whose own rollout from a fresh reset is captioned
#: nearest the prompt (of rollouts captioned about as near, the most typical), replayed; ``captions``: the
#: grounding clips whose captions are nearest, imitated; ``mapper``: the prompt's embedding straight to z by
#: an MLP trained on the behaviours' (caption, closed-form z) pairs, imagination-free; ``imagine``: the
#: paper's chain, a video model conditioned on a video-language encoder's text embedding (needs that
#: encoder's weights).
ROUTES = ("behaviours", "captions", "mapper", "imagine")
#: The default by a rule fixed before the numbers: the most successes on the dev prompts among the routes
#: that answer within a second (behaviours 12 of 29, captions 9, mapper 9; docs/results.md)
DEFAULT_ROUTE = "behaviours"
