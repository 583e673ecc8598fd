"""Which side of a group a prompt names, read from its words: the side the body lies on, the way it travels,
how many feet a quadruped stands on, how many arms are raised, whether it is upside down, and which posture it
holds (standing, lying, sitting, kneeling, crouching).

A sentence embedding hears opposites and counts as neighbours: MiniLM puts "lie face up and relax" nearest "lying
face down" (0.77), above every caption of lying on the back, "shuffle in reverse" nearest "flipping forwards",
"stand upright on four legs" nearest "standing on three legs", "raise both hands high" nearest "raise a hand", and
"be on your feet and upright" nearest "lie down on your back, hands on the ground". The embedding still decides
what kind of behaviour a prompt asks for; where that is lying, travelling, standing, raising an arm or a posture
and the prompt's words name one side of the group (and no other), the match keeps to the clips of that side
(:meth:`rlzero.language.library.CaptionLibrary.match`). "A forward lunge" or "legs in front" change nothing: the
behaviour they find neither lies nor travels; nor do the hands of "balance on your hands", which hold the body up,
nor the "upright" of "kneel upright", which describes a kneel. The lexicon is short and listed here.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

_FORWARD = ("slow_forward", "walk_forward", "run_forward", "crawl_forward", "flip_forward")
_BACKWARD = tuple(label.replace("forward", "backward") for label in _FORWARD)
_LYING = ("lying", "lying_back", "lying_front", "lying_side")
_POSTURES = ("standing", "one_leg", "crouching", "bent_over", "kneeling", "sitting") + _LYING
_INVERTED = ("upside_down", "on_back_upside_down")
_LOOKING = r"(?:face|faces|facing|looking|look|looks|gaze|gazing|staring|eyes)"
_TOWARDS = r"(?:to|at|toward|towards)"


@dataclass(frozen=True)
class Side:
    """One side of a group: the labels of the group's whole family, and those of this side."""

    family: frozenset[str]
    labels: frozenset[str]


@dataclass(frozen=True)
class Group:
    """Sides (one or more), each with the words naming it; ``unless``: words after which the group names none."""

    sides: tuple[tuple[str, Side], ...]
    unless: str = ""


def _group(family: tuple[str, ...], *sides: tuple[str, tuple[str, ...]], unless: str = "") -> Group:
    return Group(tuple((words, Side(frozenset(family), frozenset(labels))) for words, labels in sides), unless)


#: the groups; their words are regular expressions matched as whole words of the lower-cased prompt
GROUPS: tuple[Group, ...] = (
    _group(_LYING,
           (r"belly|stomach|tummy|chest|prone|front|face[- ]?down|face first"
            rf"|{_LOOKING} (?:down|downwards?|{_TOWARDS} the (?:floor|ground))", ("lying_front",)),
           (r"on(?:to)? (?:your|its|the|his|her) back|spine|supine|face[- ]?up"
            r"|facing (?:up|upwards?|the sky|the ceiling)|belly[- ]up"
            rf"|{_LOOKING} (?:up|upwards?|skywards?|{_TOWARDS} the (?:sky|ceiling))", ("lying_back",))),
    _group(_FORWARD + _BACKWARD,
           (r"forwards?|ahead|onwards?", _FORWARD),
           (r"backwards?|reverse|retreat\w*|rearwards?|back (?:up|off|away)|back ?flip", _BACKWARD)),
    _group(("standing", "two_legs", "three_legs"),  # how many feet a quadruped stands on
           (r"four|fours|every (?:foot|leg|paw)|all (?:your |its |the )?(?:feet|legs|paws)", ("standing",)),
           (r"three", ("three_legs",)),
           (r"two|pair|both", ("two_legs",))),
    _group(("arm_up", "arms_up"),  # one arm raised or both; hands that hold the body up ("on your hands") are not
           (r"(?<!on )(?<!onto )both|two|arms|(?<!on )(?<!onto )(?<!on your )(?<!onto your )"
            r"(?<!on both )(?<!onto both )(?<!on its )hands", ("arms_up",)),
           (r"one|single|a hand|an arm|either", ("arm_up",))),
    _group(_POSTURES + _INVERTED,  # one side: a handstand or a headstand is not a stand
           (r"handstands?|hand-stands?|headstands?|head-stands?|upside[- ]down|inverted"
            r"|on(?:to)? (?:your|its|both|two) hands|on(?:to)? (?:your|its) head"
            rf"|feet (?:in|{_TOWARDS}) the (?:sky|air|ceiling)", _INVERTED),
           unless=r"plank|planks|push[- ]?ups?|press[- ]?ups?|crawl|crawls|crawling|knees?"),
    _group(_POSTURES,  # standing, lying, sitting, kneeling or crouching: last, so the groups above narrow first
           (r"stand|stands|standing|stood|upright|erect|on(?:to)? (?:your|its|both|two) feet|to (?:your|its) feet",
            ("standing", "one_leg")),
           (r"lie|lies|lying|lay|laying", _LYING),
           (r"sit|sits|sitting|seated|sat|(?:your|its) (?:backside|bottom|rear|behind|bum)", ("sitting",)),
           (r"kneel|kneels|kneeling|knees?", ("kneeling",)),
           (r"squat|squats|squatting|crouch|crouches|crouching|hunker|hunkers|hunched", ("crouching",)),
           # "stand in a lunge", "bend over": the upright words describe a posture no side names
           unless=r"lunge|lunges|lunging|bend|bends|bending|bent|lean|leans|leaning"),
)


def _words(words: str) -> re.Pattern[str]:
    return re.compile(rf"\b(?:{words})\b")


_COMPILED = tuple((tuple((_words(words), side) for words, side in group.sides),
                   _words(group.unless) if group.unless else None) for group in GROUPS)


def named(prompt: str) -> list[Side]:
    """The sides a prompt's words name: of each group, the one side named where no other is."""
    text = prompt.lower()
    out = []
    for sides, unless in _COMPILED:
        hits = [side for words, side in sides if words.search(text)]
        if len(hits) == 1 and not (unless and unless.search(text)):
            out.append(hits[0])
    return out
