"""Which side of a pair a prompt names, read from its words: the side the body lies on, and the way it travels.

A sentence embedding hears opposites as neighbours: MiniLM puts "lie face up and relax" nearest "lying face
down" (0.77), above every caption of lying on the back, and "shuffle in reverse" nearest "flipping forwards".
The embedding still decides what kind of behaviour a prompt asks for; where that is lying or travelling and
the prompt's words name one side of the pair (and not the other), the match keeps to the clips of that side
(:meth:`rlzero.language.library.CaptionLibrary.match`). "A forward lunge" or "legs in front" change nothing:
the behaviour they find neither lies nor travels. The lexicon is short and listed here.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

_FORWARD = ("slow_forward", "walk_forward", "run_forward", "crawl_forward", "flip_forward")
_BACKWARD = tuple(label.replace("forward", "backward") for label in _FORWARD)


@dataclass(frozen=True)
class Side:
    """One side of a pair: the labels of the pair's whole family, and those of this side."""

    family: frozenset[str]
    labels: frozenset[str]


#: pairs of sides, each with the words naming it: regular expressions matched as whole words of the lower-cased
#: prompt
PAIRS: tuple[tuple[tuple[str, Side], tuple[str, Side]], ...] = tuple(
    ((words_a, Side(frozenset(family), frozenset(a))), (words_b, Side(frozenset(family), frozenset(b))))
    for family, (words_a, a), (words_b, b) in (
        (("lying", "lying_back", "lying_front", "lying_side"),
         (r"belly|stomach|tummy|chest|prone|front|face[- ]?down|face first", ("lying_front",)),
         (r"on(?:to)? (?:your|its|the|his|her) back|spine|supine|face[- ]?up"
          r"|facing (?:up|upwards?|the sky|the ceiling)|belly[- ]up", ("lying_back",))),
        (_FORWARD + _BACKWARD,
         (r"forwards?|ahead|onwards?", _FORWARD),
         (r"backwards?|reverse|retreat\w*|rearwards?|back (?:up|off|away)|back ?flip", _BACKWARD)),
    )
)
_COMPILED = tuple(tuple((re.compile(rf"\b(?:{words})\b"), side) for words, side in pair) for pair in PAIRS)


def named(prompt: str) -> list[Side]:
    """The sides a prompt's words name: of each pair, the one side named where the other is not."""
    text = prompt.lower()
    out = []
    for (first, side_a), (second, side_b) in _COMPILED:
        a, b = first.search(text) is not None, second.search(text) is not None
        if a != b:
            out.append(side_a if a else side_b)
    return out
