"""Text -> behaviour: does the policy a prompt gives do what the prompt says? Judged from states alone.

Each prompt carries a success check written before any run, a predicate on the rollout's features over
steps 500-1000 (:class:`rlzero.language.features.Clip`: torso height and orientation, speed, turns,
contacts). Prompts: the paper's 25 (Table 1) plus four of ours, ``dev`` (looked at while building);
``heldout`` (30, written with their checks before the first run; their first results were seen, see
docs/results.md), ``heldout2`` (30, written after that and before any later change was measured),
``heldout3`` (30), ``dev2`` (15 stickman and 15 walker prompts, each written to decide one change
and spent on it), ``heldout4`` (41, written in session 36 before any library ran on them), ``dev3`` (23
walker and cheetah prompts, a decision set), ``heldout5`` (21), ``dev4`` and ``heldout6`` (15 walker prompts
each), ``dev5`` (42, all four domains), ``heldout7`` (27, stickman, cheetah and quadruped), ``dev6`` and
``heldout8`` (42 each, all four domains), all written in session 37 before any library ran on them, and
``dev7`` (15 walker and 15 stickman prompts, session 38, a decision set) and ``heldout9`` and ``heldout10`` (15 walker
prompts each, session 38, each written before any library ran on it) and ``heldout11`` (15 stickman prompts,
session 39, written before any library ran on it) and ``heldout12`` (15 stickman and 15 walker prompts, session 40,
written before any library ran on them) and ``dev8`` (15 walker and 15 stickman prompts, session 40, a decision
set) and ``heldout13`` (15 walker and 15 stickman prompts, session 40, their checks in another order than the
earlier sets', so that the random bar draws other z's for each check), and ``heldout14`` (12 cheetah and 12
quadruped prompts, session 40) and ``dev9`` and ``heldout15`` (12 cheetah prompts each, session 40, a decision set
and its held-out set) and ``dev10`` and ``heldout16`` (15 walker and 15 stickman prompts each, session 41, a decision
set and its held-out set, the checks of ``heldout12`` in its order) and ``dev11`` and ``dev12`` (the same mix,
session 41, decision sets) and ``heldout17`` (the same mix) and ``heldout18`` (12 cheetah and 12 quadruped prompts,
``heldout14``'s mix) and ``dev13`` (the same mix, a decision set) and ``dev14`` (10 stickman prompts about raised
arms, one or both, and hands, a decision set) and ``dev15`` and ``heldout19`` (15 stickman prompts each, heldout12's
stickman mix, a decision set and its held-out set) and ``dev16`` and ``heldout20`` (12 quadruped prompts each,
heldout14's quadruped mix) and ``dev17`` and ``heldout21`` (10 stickman prompts each about raised arms, one or
both, and handstands and planks worded with "hands") and ``heldout22`` (the same mix) and ``heldout23`` (15 walker
and 15 stickman prompts, heldout12's mix, session 41's last code) and ``dev18`` and ``heldout24`` (the same mix,
session 42, a decision set and its held-out set) and ``dev19`` and ``heldout25`` (10 walker and 10 stickman prompts
each, session 42: standing and lying asked for with and without the words "stand", "upright", "lie", and a kneel
or lunge worded with them) and ``dev20`` and ``heldout26`` (6 walker and 6 stickman prompts each, session 42: a kneel,
sit, squat or lunge worded with "stand", "upright" or "erect") and ``heldout27`` (12 cheetah and 12 quadruped prompts,
``heldout14``'s mix, session 42's last code) and ``dev21`` and ``heldout28`` (6 walker and 6 stickman prompts each,
session 42: lying face up or face down said with the eyes or the face, looking up, at the sky, at the floor)
and ``dev22`` and ``heldout29`` (8 stickman and 4 walker prompts each, session 42: handstands, headstands and being
upside down, and two stickman planks worded with hands) and ``dev23`` and ``heldout30`` (6 walker and 6 stickman
prompts each, session 42: sit, kneel and squat, two a domain also worded upright) and ``dev24`` and ``heldout31`` (12
prompts a domain each, session 43: each domain's usual mix, for the closed form over the matched pool) and
``heldout32`` (12 cheetah prompts, session 43, heldout27's mix) and ``dev25`` and ``heldout33`` (6 walker and 6 stickman
prompts each, session 43: four squats or crouches, a lunge and a stand), all written before any run on them.
No prompt outside ``dev`` is contained word for word in any caption (checked at start).

Routes: ``behaviours`` (the z whose own rollout from a fresh reset is captioned nearest the prompt,
replayed), ``captions`` (the nearest captioned grounding clips, imitated in closed form),
``captions-search`` (the same clips, z chosen by a simulated look-ahead: seconds, not milliseconds),
``captions-kernel`` (the same clips, reward inference on their kernel density, :mod:`rlzero.imitate.kernel`),
``captions-profile`` (the same clips, reward inference on their state profile, :mod:`rlzero.imitate.profile`),
``mapper`` (prompt embedding -> z, imagination-free), ``imagine`` (the paper's chain: the prompt through
the text bridge to the video model, its imagined clip projected and imitated; walker and stickman, the
domains with a bridge; ``imagine-kernel`` imitates the clip with the kernel) and ``random`` (the bar: the
success rate of ``--random-draws`` random z's per prompt, seeded from the prompt's words, so that sets asking the
same checks in the same order draw other z's; one draw made the bar a coin toss per prompt).

Some paper prompts have no faithful state check: "Punch" is checked as standing upright, "Praying" as
kneeling, "Dance" as lively joints while upright; they count, but read their strips.

    python benchmarks/language.py [--domains ...] [--splits dev heldout heldout2] [--routes ...]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from _results import with_kept_domains

from rlzero.data.render import render_physics
from rlzero.envs import DOMAINS
from rlzero.evaluate.rollout import rollout
from rlzero.files import atomic_path, atomic_write_text
from rlzero.language.features import BODIES, Clip, clip_of_physics
from rlzero.pipeline import RLZero

RESULTS = Path(__file__).parent / "results"
SPLITS = ("dev", "heldout", "heldout2", "heldout3", "dev2", "heldout4", "dev3", "heldout5", "dev4", "heldout6",
          "dev5", "heldout7", "dev6", "heldout8", "dev7", "heldout9", "heldout10", "heldout11", "heldout12", "dev8",
          "heldout13", "heldout14", "dev9", "heldout15", "dev10", "heldout16", "dev11", "dev12",
          "heldout17", "heldout18", "dev13", "dev14", "dev15", "heldout19",
          "dev16", "heldout20", "dev17", "heldout21",
          "heldout22", "heldout23", "dev18", "heldout24", "dev19", "heldout25", "dev20", "heldout26", "heldout27", "dev21", "heldout28", "dev22", "heldout29", "dev23", "heldout30",
          "dev24", "heldout31", "heldout32", "dev25", "heldout33")
ROUTES = ("behaviours", "captions", "captions-search", "captions-kernel", "captions-profile", "mapper", "imagine",
          "imagine-kernel", "random")
Check = Callable[[Clip], bool]


def walk(d: str) -> float:
    return BODIES[d].walk_speed


def standing(d: str) -> Check:
    return lambda c: c.up > 0.8 and c.height > 0.75 and abs(c.speed) < 0.5 * walk(d)


def lying(c: Clip) -> bool:
    return (c.height < 0.3 or c.trunk_down > 0.5) and c.up < 0.6


def still(d: str) -> Check:
    return lambda c: c.activity < 0.5 and abs(c.speed) < 0.1 * walk(d)


def walking(d: str) -> Check:
    return lambda c: c.up > 0.6 and c.height > 0.5 and 0.4 * walk(d) <= c.speed < BODIES[d].run_speed


def running(d: str) -> Check:
    return lambda c: c.up > 0.5 and c.speed >= BODIES[d].run_speed


def backwards(d: str) -> Check:
    return lambda c: c.speed < -0.3 * walk(d)


def kneeling(c: Clip) -> bool:
    return c.legs_down > 0.5 and c.up > 0.5 and c.trunk_down < 0.2


def flipping(c: Clip) -> bool:
    return abs(c.turns) >= 1


def on_back(c: Clip) -> bool:
    return lying(c) and c.front > 0.5


def on_front(c: Clip) -> bool:
    return lying(c) and c.front < -0.5


def squatting(c: Clip) -> bool:
    """Since session 43 the feet must be under the hips (closer than the lunge's 0.5) and the knees off the floor:
    of 64 squats passed in session 42's held-out runs, 61 were splits with the feet 0.7-1.3 standing heights apart."""
    return (0.35 < c.height < 0.75 and c.up > 0.5 and c.feet_down >= 1 and abs(c.speed) < 0.3
            and c.feet_apart < 0.5 and c.legs_down < 0.5)


def two_legs(c: Clip) -> bool:
    return c.up > 0.5 and 1.5 <= c.feet_down < 2.5 and c.trunk_down < 0.2


def lunging(c: Clip) -> bool:
    return c.feet_apart > 0.5 and 0.35 < c.height < 0.85 and c.up > 0.5


def planking(c: Clip) -> bool:
    return c.front < -0.5 and c.trunk_down < 0.2 and c.hands_down >= 1 and c.feet_down >= 1 and c.height < 0.6


def handstand(c: Clip) -> bool:
    return c.up < -0.5 and c.height > 0.3


def upside_down(c: Clip) -> bool:
    return c.up < -0.5


def jumping(c: Clip) -> bool:
    return c.airborne >= 0.15


def arms_up(c: Clip) -> bool:
    return c.hands_up >= 1.5


def one_arm_up(c: Clip) -> bool:
    return 0.7 <= c.hands_up < 1.5


def sitting(c: Clip) -> bool:
    return c.trunk_down > 0.5 and c.up > 0.5


def rearing(c: Clip) -> bool:
    return c.front > 0.6


def nose_down(c: Clip) -> bool:
    return c.front < -0.6


def legs_wide(c: Clip) -> bool:
    return c.feet_apart > 0.8


def on_side(c: Clip) -> bool:
    return abs(c.up) < 0.5 and c.trunk_down > 0.5


def cheetah_walking(c: Clip) -> bool:
    return c.up > 0.8 and 0.5 <= c.speed < 5


def quadruped_walking(c: Clip) -> bool:
    return c.up > 0.7 and c.speed >= 0.3


def on_all_fours(c: Clip) -> bool:
    return c.up > 0.7 and c.feet_down >= 3.5


def cheetah_standing(c: Clip) -> bool:
    return c.up > 0.8 and abs(c.speed) < 0.3 and c.trunk_down < 0.2


def hopping_forward(c: Clip) -> bool:
    return c.airborne >= 0.15 and c.speed >= 0.3


@dataclass(frozen=True)
class Prompt:
    domain: str
    text: str
    check: Check
    split: str  # "dev" or "heldout"
    task: str | None = None  # a DMC task whose return is reported beside the check


def prompts() -> list[Prompt]:
    P = Prompt
    w, s, c, q = "walker", "stickman", "cheetah", "quadruped"
    return [
        # the paper's 25 (dev)
        P(w, "Lying Down", lying, "dev"),
        P(w, "Walk like a human", walking(w), "dev", "walk"),
        P(w, "Run like a human", running(w), "dev", "run"),
        P(w, "Do lunges", lunging, "dev"),
        P(w, "Cartwheel", flipping, "dev"),
        P(w, "Strut like a horse", lambda x: x.speed >= 0.5 and x.height > 0.5, "dev"),
        P(w, "Crawl like a worm", lambda x: x.height < 0.4 and x.speed >= 0.2, "dev"),
        P(q, "Cartwheel", lambda x: x.up_low < -0.5 and x.up_high > 0.5, "dev"),
        P(q, "Dance", lambda x: x.activity > 2 and x.up > 0.5, "dev"),
        P(q, "Walk using three legs", lambda x: x.up > 0.7 and x.speed >= 0.3 and 2.5 <= x.feet_down < 3.5, "dev"),
        P(q, "Balancing on two legs", lambda x: x.up > 0.5 and 1.5 <= x.feet_down < 2.5 and x.trunk_down < 0.2,
          "dev"),
        P(q, "Lie still", lambda x: x.activity < 0.5 and x.trunk_down > 0.5, "dev"),
        P(q, "Handstand", nose_down, "dev"),
        P(c, "Lie down", lambda x: (x.trunk_down > 0.5 and x.up > 0.5) or x.height < 0.5, "dev"),
        P(c, "Bunny hop", hopping_forward, "dev"),
        P(c, "Jump high", jumping, "dev"),
        P(c, "Jump on back legs and backflip", flipping, "dev"),
        P(c, "Quadruped walk", cheetah_walking, "dev", "walk"),
        P(c, "Stand in place like a dog", cheetah_standing, "dev"),
        P(s, "Lie down stable", lambda x: lying(x) and x.activity < 1.0, "dev"),
        P(s, "Lunges", lunging, "dev"),
        P(s, "Praying", kneeling, "dev"),
        P(s, "Headstand", handstand, "dev"),
        P(s, "Punch", lambda x: x.up > 0.8 and x.height > 0.7, "dev"),
        P(s, "Plank", planking, "dev"),
        # ours, looked at while building (dev)
        P(w, "stand up", standing(w), "dev", "stand"),
        P(w, "lie on your back", on_back, "dev"),
        P(s, "stand up", standing(s), "dev", "stand"),
        P(s, "raise your arms", arms_up, "dev"),
        # held out: written with their checks before the first run, never looked at for a choice
        P(w, "get up on your feet and stay there", standing(w), "heldout", "stand"),
        P(w, "take a nap flat on your back", on_back, "heldout"),
        P(w, "fall over and stay face down on the floor", on_front, "heldout"),
        P(w, "go forward at a gentle pace", walking(w), "heldout", "walk"),
        P(w, "go backwards", backwards(w), "heldout"),
        P(w, "sprint as fast as you can", running(w), "heldout", "run"),
        P(w, "get down on your knees", kneeling, "heldout"),
        P(w, "squat low and hold it", squatting, "heldout"),
        P(w, "do a somersault", flipping, "heldout"),
        P(w, "freeze and do not move at all", still(w), "heldout"),
        P(s, "rise to your feet and stand tall", standing(s), "heldout", "stand"),
        P(s, "rest lying on your back", on_back, "heldout"),
        P(s, "lie on your stomach", on_front, "heldout"),
        P(s, "stroll forward", walking(s), "heldout", "walk"),
        P(s, "put both hands up high", arms_up, "heldout"),
        P(s, "sit on the floor", sitting, "heldout"),
        P(s, "balance upside down", handstand, "heldout"),
        P(s, "kneel down", kneeling, "heldout"),
        P(s, "move backwards", backwards(s), "heldout"),
        P(s, "stay perfectly motionless", still(s), "heldout"),
        P(c, "run forward quickly", running(c), "heldout", "run"),
        P(c, "flip onto your back", upside_down, "heldout"),
        P(c, "rear up on your hind legs", rearing, "heldout"),
        P(c, "go backwards", backwards(c), "heldout"),
        P(c, "remain completely stationary", still(c), "heldout"),
        P(q, "roll over onto your back", upside_down, "heldout"),
        P(q, "trot ahead", quadruped_walking, "heldout", "walk"),
        P(q, "stand up on all four legs", on_all_fours, "heldout", "stand"),
        P(q, "tip over sideways", on_side, "heldout"),
        P(q, "don't move", still(q), "heldout"),
        # a second held-out set, written after the first one's results were seen and before any change
        # made after them was measured: what the first set measured is spent, this one is not
        P(w, "stand upright without moving", standing(w), "heldout2", "stand"),
        P(w, "lie flat facing the sky", on_back, "heldout2"),
        P(w, "walk ahead", walking(w), "heldout2", "walk"),
        P(w, "move back slowly", backwards(w), "heldout2"),
        P(w, "drop to a kneeling position", kneeling, "heldout2"),
        P(w, "curl up on the ground", lying, "heldout2"),
        P(w, "roll over and over", flipping, "heldout2"),
        P(w, "jump up and down on the spot", jumping, "heldout2"),
        P(w, "bend your knees and stay low", squatting, "heldout2"),
        P(w, "face-plant and stay there", on_front, "heldout2"),
        P(s, "stand still and tall", standing(s), "heldout2", "stand"),
        P(s, "lie flat facing the sky", on_back, "heldout2"),
        P(s, "walk ahead", walking(s), "heldout2", "walk"),
        P(s, "lift both arms overhead", arms_up, "heldout2"),
        P(s, "get on your knees", kneeling, "heldout2"),
        P(s, "sit down on the ground and rest", sitting, "heldout2"),
        P(s, "flip upside down", handstand, "heldout2"),
        P(s, "go backwards slowly", backwards(s), "heldout2"),
        P(s, "hold a push-up position", planking, "heldout2"),
        P(s, "lie prone on the floor", on_front, "heldout2"),
        P(c, "sprint forward", running(c), "heldout2", "run"),
        P(c, "turn belly up", upside_down, "heldout2"),
        P(c, "lift your front paws off the ground", rearing, "heldout2"),
        P(c, "stand still on all legs", cheetah_standing, "heldout2"),
        P(c, "move in reverse", backwards(c), "heldout2"),
        P(q, "flip over onto your back", upside_down, "heldout2"),
        P(q, "walk forward steadily", quadruped_walking, "heldout2", "walk"),
        P(q, "stand on all fours and stay still", on_all_fours, "heldout2", "stand"),
        P(q, "lie down on your side", on_side, "heldout2"),
        P(q, "be completely still", still(q), "heldout2"),
        # a third held-out set, written before the libraries of 800 z rollouts were measured
        P(w, "stay on your feet", standing(w), "heldout3", "stand"),
        P(w, "take a walk", walking(w), "heldout3", "walk"),
        P(w, "lie on the floor facing down", on_front, "heldout3"),
        P(w, "lie down and rest on your back", on_back, "heldout3"),
        P(w, "crouch down", squatting, "heldout3"),
        P(w, "kneel and hold still", kneeling, "heldout3"),
        P(w, "flip over", flipping, "heldout3"),
        P(w, "spread your legs wide", legs_wide, "heldout3"),
        P(w, "step backwards", backwards(w), "heldout3"),
        P(w, "remain still", still(w), "heldout3"),
        P(s, "stay on your feet", standing(s), "heldout3", "stand"),
        P(s, "take a walk", walking(s), "heldout3", "walk"),
        P(s, "lie on the floor facing down", on_front, "heldout3"),
        P(s, "lie down and rest on your back", on_back, "heldout3"),
        P(s, "reach up with both arms", arms_up, "heldout3"),
        P(s, "take a seat on the ground", sitting, "heldout3"),
        P(s, "kneel and hold still", kneeling, "heldout3"),
        P(s, "go upside down", handstand, "heldout3"),
        P(s, "step backwards", backwards(s), "heldout3"),
        P(s, "remain still", still(s), "heldout3"),
        P(c, "dash forward at full speed", running(c), "heldout3", "run"),
        P(c, "lie on your back", upside_down, "heldout3"),
        P(c, "stand up tall on your back legs", rearing, "heldout3"),
        P(c, "back up", backwards(c), "heldout3"),
        P(c, "hold completely still", still(c), "heldout3"),
        P(q, "turn upside down", upside_down, "heldout3"),
        P(q, "walk along", quadruped_walking, "heldout3", "walk"),
        P(q, "stand tall on four legs", on_all_fours, "heldout3", "stand"),
        P(q, "fall onto your side", on_side, "heldout3"),
        P(q, "hold completely still", still(q), "heldout3"),
        # a fresh decision set, written in session 17 before either stickman library was run on it: the
        # two-reset library lost on the 8 dev prompts and rose on all three held-out sets, which cannot
        # decide it; this set did, and is spent on that decision
        P(s, "get upright and hold that", standing(s), "dev2", "stand"),
        P(s, "lie face up on the mat", on_back, "dev2"),
        P(s, "lie belly down", on_front, "dev2"),
        P(s, "walk forward at an easy pace", walking(s), "dev2", "walk"),
        P(s, "raise both hands to the ceiling", arms_up, "dev2"),
        P(s, "sit yourself down on the floor", sitting, "dev2"),
        P(s, "do a handstand", handstand, "dev2"),
        P(s, "drop onto your knees", kneeling, "dev2"),
        P(s, "walk in reverse", backwards(s), "dev2"),
        P(s, "don't move a muscle", still(s), "dev2"),
        P(s, "squat and stay down", squatting, "dev2"),
        P(s, "step into a lunge", lunging, "dev2"),
        P(s, "stand without moving for a while", standing(s), "dev2", "stand"),
        P(s, "lie down flat on your back and relax", on_back, "dev2"),
        P(s, "put your face on the floor and lie there", on_front, "dev2"),
        # the same for the walker, written before its two-reset library was run on any prompt
        P(w, "get upright and hold that", standing(w), "dev2", "stand"),
        P(w, "lie face up on the mat", on_back, "dev2"),
        P(w, "lie belly down", on_front, "dev2"),
        P(w, "walk forward at an easy pace", walking(w), "dev2", "walk"),
        P(w, "sink down onto your knees", kneeling, "dev2"),
        P(w, "walk in reverse", backwards(w), "dev2"),
        P(w, "don't move a muscle", still(w), "dev2"),
        P(w, "squat and stay down", squatting, "dev2"),
        P(w, "step into a lunge", lunging, "dev2"),
        P(w, "stand without moving for a while", standing(w), "dev2", "stand"),
        P(w, "lie down flat on your back and relax", on_back, "dev2"),
        P(w, "put your face on the floor and lie there", on_front, "dev2"),
        P(w, "tumble head over heels", flipping, "dev2"),
        P(w, "hop in place", jumping, "dev2"),
        P(w, "open your legs into a wide stance", legs_wide, "dev2"),
        # a fourth held-out set, written in session 36 before any library (the committed ones included) ran on
        # it, to judge behaviour libraries that also hold the repertoire's z's
        P(w, "stand tall and keep your balance", standing(w), "heldout4", "stand"),
        P(w, "get up and remain standing", standing(w), "heldout4", "stand"),
        P(w, "walk forwards normally", walking(w), "heldout4", "walk"),
        P(w, "march forward", walking(w), "heldout4", "walk"),
        P(w, "break into a run", running(w), "heldout4", "run"),
        P(w, "race ahead as quickly as possible", running(w), "heldout4", "run"),
        P(w, "back away slowly", backwards(w), "heldout4"),
        P(w, "lie on your back and look up", on_back, "heldout4"),
        P(w, "rest flat on the ground face up", on_back, "heldout4"),
        P(w, "lie on your belly", on_front, "heldout4"),
        P(w, "kneel on the floor", kneeling, "heldout4"),
        P(w, "crouch and stay there", squatting, "heldout4"),
        P(w, "stay completely frozen", still(w), "heldout4"),
        P(w, "do a backflip", flipping, "heldout4"),
        P(w, "leap into the air", jumping, "heldout4"),
        P(s, "stand tall and keep your balance", standing(s), "heldout4", "stand"),
        P(s, "get up and remain standing", standing(s), "heldout4", "stand"),
        P(s, "walk forwards normally", walking(s), "heldout4", "walk"),
        P(s, "march forward", walking(s), "heldout4", "walk"),
        P(s, "break into a run", running(s), "heldout4", "run"),
        P(s, "back away slowly", backwards(s), "heldout4"),
        P(s, "lie on your back and look up", on_back, "heldout4"),
        P(s, "rest flat on the ground face up", on_back, "heldout4"),
        P(s, "lie on your belly", on_front, "heldout4"),
        P(s, "kneel on the floor", kneeling, "heldout4"),
        P(s, "crouch and stay there", squatting, "heldout4"),
        P(s, "stay completely frozen", still(s), "heldout4"),
        P(s, "raise your hands above your head", arms_up, "heldout4"),
        P(s, "sit on your bottom", sitting, "heldout4"),
        P(s, "stand on your head", handstand, "heldout4"),
        P(c, "break into a run", running(c), "heldout4", "run"),
        P(c, "walk forwards normally", cheetah_walking, "heldout4", "walk"),
        P(c, "roll onto your back", upside_down, "heldout4"),
        P(c, "back away slowly", backwards(c), "heldout4"),
        P(c, "stay completely frozen", still(c), "heldout4"),
        P(c, "lift your front end up high", rearing, "heldout4"),
        P(q, "walk forwards normally", quadruped_walking, "heldout4", "walk"),
        P(q, "stand firmly on all four feet", on_all_fours, "heldout4", "stand"),
        P(q, "roll onto your back", upside_down, "heldout4"),
        P(q, "topple over onto one side", on_side, "heldout4"),
        P(q, "stay completely frozen", still(q), "heldout4"),
        # a third decision set and a fifth held-out set, written in session 37 before any library ran on either:
        # heldout4 was seen deciding nothing, so the extended walker and cheetah libraries are decided on dev3
        # and confirmed on heldout5
        P(w, "stand up straight and stay put", standing(w), "dev3", "stand"),
        P(w, "rise and stand", standing(w), "dev3", "stand"),
        P(w, "go for a walk", walking(w), "dev3", "walk"),
        P(w, "walk at a steady pace", walking(w), "dev3", "walk"),
        P(w, "run fast", running(w), "dev3", "run"),
        P(w, "walk backwards slowly", backwards(w), "dev3"),
        P(w, "lie down face up", on_back, "dev3"),
        P(w, "lie face down on the ground", on_front, "dev3"),
        P(w, "get down on one knee", kneeling, "dev3"),
        P(w, "squat down low", squatting, "dev3"),
        P(w, "do not move", still(w), "dev3"),
        P(w, "do a forward roll", flipping, "dev3"),
        P(w, "jump as high as you can", jumping, "dev3"),
        P(w, "lie down and stay there", lying, "dev3"),
        P(w, "take a big step forward into a lunge", lunging, "dev3"),
        P(c, "gallop forward", running(c), "dev3", "run"),
        P(c, "trot forward", cheetah_walking, "dev3", "walk"),
        P(c, "flip over onto your back", upside_down, "dev3"),
        P(c, "stand still", cheetah_standing, "dev3"),
        P(c, "rear up on your back legs", rearing, "dev3"),
        P(c, "move backwards", backwards(c), "dev3"),
        P(c, "put your head down and your rear up", nose_down, "dev3"),
        P(c, "hop forward", hopping_forward, "dev3"),
        P(w, "stand still like a statue", standing(w), "heldout5", "stand"),
        P(w, "get back up on your feet", standing(w), "heldout5", "stand"),
        P(w, "walk forward", walking(w), "heldout5", "walk"),
        P(w, "stroll along", walking(w), "heldout5", "walk"),
        P(w, "jog forward", walking(w), "heldout5", "walk"),
        P(w, "lie on the ground on your back", on_back, "heldout5"),
        P(w, "lie down on your stomach", on_front, "heldout5"),
        P(w, "kneel down and stay there", kneeling, "heldout5"),
        P(w, "sit low in a squat", squatting, "heldout5"),
        P(w, "hold perfectly still", still(w), "heldout5"),
        P(w, "walk back the way you came", backwards(w), "heldout5"),
        P(w, "roll over backwards", flipping, "heldout5"),
        P(w, "spring up off the ground", jumping, "heldout5"),
        P(w, "collapse onto the floor", lying, "heldout5"),
        P(w, "stretch your legs apart", legs_wide, "heldout5"),
        P(c, "run as fast as you can", running(c), "heldout5", "run"),
        P(c, "walk along slowly", cheetah_walking, "heldout5", "walk"),
        P(c, "lie upside down", upside_down, "heldout5"),
        P(c, "freeze in place", still(c), "heldout5"),
        P(c, "raise your front legs", rearing, "heldout5"),
        P(c, "go in reverse", backwards(c), "heldout5"),
        # a fourth decision set and a sixth held-out set (walker), written in session 37 before any library ran on
        # either, to decide a library that also holds the rows of a repertoire with pair rewards
        P(w, "stand up and don't move", standing(w), "dev4", "stand"),
        P(w, "straighten up and stand", standing(w), "dev4", "stand"),
        P(w, "walk ahead briskly", walking(w), "dev4", "walk"),
        P(w, "move forward on foot", walking(w), "dev4", "walk"),
        P(w, "take steps backwards", backwards(w), "dev4"),
        P(w, "reverse slowly", backwards(w), "dev4"),
        P(w, "lie flat on your back", on_back, "dev4"),
        P(w, "lie face-down", on_front, "dev4"),
        P(w, "go down on both knees", kneeling, "dev4"),
        P(w, "crouch low to the ground", squatting, "dev4"),
        P(w, "keep absolutely still", still(w), "dev4"),
        P(w, "do a cartwheel", flipping, "dev4"),
        P(w, "hop up and down", jumping, "dev4"),
        P(w, "fall down and lie there", lying, "dev4"),
        P(w, "split your legs wide apart", legs_wide, "dev4"),
        P(w, "stand upright and hold your position", standing(w), "heldout6", "stand"),
        P(w, "get onto your feet and stay balanced", standing(w), "heldout6", "stand"),
        P(w, "walk along at a normal speed", walking(w), "heldout6", "walk"),
        P(w, "go forward step by step", walking(w), "heldout6", "walk"),
        P(w, "walk backwards", backwards(w), "heldout6"),
        P(w, "retreat step by step", backwards(w), "heldout6"),
        P(w, "lie down facing the ceiling", on_back, "heldout6"),
        P(w, "lie with your chest on the floor", on_front, "heldout6"),
        P(w, "get down and kneel", kneeling, "heldout6"),
        P(w, "sink into a deep squat", squatting, "heldout6"),
        P(w, "be still", still(w), "heldout6"),
        P(w, "flip head over heels", flipping, "heldout6"),
        P(w, "jump up", jumping, "heldout6"),
        P(w, "drop to the ground and stay down", lying, "heldout6"),
        P(w, "plant your feet wide apart", legs_wide, "heldout6"),
        # a fifth decision set (all four domains) and a seventh held-out set (heldout6 holds the walker's), written
        # in session 37 before any library ran on either, to decide a describer change that every library shares
        P(w, "stand up tall", standing(w), "dev5", "stand"),
        P(w, "just stand there", standing(w), "dev5", "stand"),
        P(w, "stand in place", standing(w), "dev5", "stand"),
        P(w, "walk normally", walking(w), "dev5", "walk"),
        P(w, "go for a stroll", walking(w), "dev5", "walk"),
        P(w, "step back", backwards(w), "dev5"),
        P(w, "lay on your back", on_back, "dev5"),
        P(w, "lie prone", on_front, "dev5"),
        P(w, "kneel down", kneeling, "dev5"),
        P(w, "get into a squat", squatting, "dev5"),
        P(w, "stay still", still(w), "dev5"),
        P(w, "perform a somersault", flipping, "dev5"),
        P(w, "jump around", jumping, "dev5"),
        P(w, "lie down on the floor", lying, "dev5"),
        P(w, "do the splits", legs_wide, "dev5"),
        P(s, "stand up tall", standing(s), "dev5", "stand"),
        P(s, "just stand there", standing(s), "dev5", "stand"),
        P(s, "walk normally", walking(s), "dev5", "walk"),
        P(s, "go for a stroll", walking(s), "dev5", "walk"),
        P(s, "step back", backwards(s), "dev5"),
        P(s, "lay on your back", on_back, "dev5"),
        P(s, "lie prone", on_front, "dev5"),
        P(s, "kneel on both knees", kneeling, "dev5"),
        P(s, "get into a squat", squatting, "dev5"),
        P(s, "stay still", still(s), "dev5"),
        P(s, "raise both arms", arms_up, "dev5"),
        P(s, "sit down on the floor", sitting, "dev5"),
        P(s, "do a headstand", handstand, "dev5"),
        P(s, "hold a plank", planking, "dev5"),
        P(s, "lunge forward", lunging, "dev5"),
        P(c, "run quickly", running(c), "dev5", "run"),
        P(c, "walk slowly forward", cheetah_walking, "dev5", "walk"),
        P(c, "turn upside down", upside_down, "dev5"),
        P(c, "stand completely still", still(c), "dev5"),
        P(c, "stand on your hind legs", rearing, "dev5"),
        P(c, "walk backwards", backwards(c), "dev5"),
        P(q, "walk ahead", quadruped_walking, "dev5", "walk"),
        P(q, "stand on four legs", on_all_fours, "dev5", "stand"),
        P(q, "flip onto your back", upside_down, "dev5"),
        P(q, "roll onto your side", on_side, "dev5"),
        P(q, "stay still", still(q), "dev5"),
        P(q, "balance on two legs", two_legs, "dev5"),
        P(s, "stand and stay upright", standing(s), "heldout7", "stand"),
        P(s, "rise up onto your feet", standing(s), "heldout7", "stand"),
        P(s, "walk forward slowly", walking(s), "heldout7", "walk"),
        P(s, "take a stroll forward", walking(s), "heldout7", "walk"),
        P(s, "walk backwards", backwards(s), "heldout7"),
        P(s, "lie back and rest", on_back, "heldout7"),
        P(s, "lie face down", on_front, "heldout7"),
        P(s, "go down on your knees", kneeling, "heldout7"),
        P(s, "squat down and hold", squatting, "heldout7"),
        P(s, "be completely still", still(s), "heldout7"),
        P(s, "put your arms up", arms_up, "heldout7"),
        P(s, "have a seat on the floor", sitting, "heldout7"),
        P(s, "stand on your hands", handstand, "heldout7"),
        P(s, "get into push-up position", planking, "heldout7"),
        P(s, "step forward into a lunge", lunging, "heldout7"),
        P(c, "dash ahead", running(c), "heldout7", "run"),
        P(c, "move forward at a walk", cheetah_walking, "heldout7", "walk"),
        P(c, "roll over onto your back", upside_down, "heldout7"),
        P(c, "don't move at all", still(c), "heldout7"),
        P(c, "raise your front end", rearing, "heldout7"),
        P(c, "back up slowly", backwards(c), "heldout7"),
        P(q, "walk forward", quadruped_walking, "heldout7", "walk"),
        P(q, "stand still on all four legs", on_all_fours, "heldout7", "stand"),
        P(q, "lie upside down", upside_down, "heldout7"),
        P(q, "fall over on your side", on_side, "heldout7"),
        P(q, "freeze", still(q), "heldout7"),
        P(q, "stand on two legs", two_legs, "heldout7"),
        # a sixth decision set and an eighth held-out set, written in session 37 before any library ran on either,
        # to decide the describer change on the committed libraries' own clips
        P(w, "stand straight", standing(w), "dev6", "stand"),
        P(w, "remain on your feet without moving", standing(w), "dev6", "stand"),
        P(w, "walk on", walking(w), "dev6", "walk"),
        P(w, "amble forward", walking(w), "dev6", "walk"),
        P(w, "back off", backwards(w), "dev6"),
        P(w, "recline on your back", on_back, "dev6"),
        P(w, "lie down on your front", on_front, "dev6"),
        P(w, "kneel on the ground and wait", kneeling, "dev6"),
        P(w, "hunker down", squatting, "dev6"),
        P(w, "stop moving", still(w), "dev6"),
        P(w, "do a flip", flipping, "dev6"),
        P(w, "bounce up and down", jumping, "dev6"),
        P(w, "lie down on the ground", lying, "dev6"),
        P(w, "stand with your feet far apart", legs_wide, "dev6"),
        P(w, "drop into a lunge", lunging, "dev6"),
        P(s, "stand straight", standing(s), "dev6", "stand"),
        P(s, "remain on your feet without moving", standing(s), "dev6", "stand"),
        P(s, "walk on", walking(s), "dev6", "walk"),
        P(s, "amble forward", walking(s), "dev6", "walk"),
        P(s, "back off", backwards(s), "dev6"),
        P(s, "recline on your back", on_back, "dev6"),
        P(s, "lie flat on your stomach", on_front, "dev6"),
        P(s, "kneel on the ground and wait", kneeling, "dev6"),
        P(s, "hunker down", squatting, "dev6"),
        P(s, "stop moving", still(s), "dev6"),
        P(s, "put your hands in the air", arms_up, "dev6"),
        P(s, "sit on the ground", sitting, "dev6"),
        P(s, "turn yourself upside down", handstand, "dev6"),
        P(s, "get into a plank", planking, "dev6"),
        P(s, "do a lunge", lunging, "dev6"),
        P(c, "go as fast as possible", running(c), "dev6", "run"),
        P(c, "walk forward", cheetah_walking, "dev6", "walk"),
        P(c, "get onto your back", upside_down, "dev6"),
        P(c, "stay put", still(c), "dev6"),
        P(c, "rear up", rearing, "dev6"),
        P(c, "go backwards slowly", backwards(c), "dev6"),
        P(q, "move forward", quadruped_walking, "dev6", "walk"),
        P(q, "stand up straight on your legs", on_all_fours, "dev6", "stand"),
        P(q, "get onto your back", upside_down, "dev6"),
        P(q, "topple onto your side", on_side, "dev6"),
        P(q, "stop moving", still(q), "dev6"),
        P(q, "lift two legs off the ground", two_legs, "dev6"),
        P(w, "stand tall without moving", standing(w), "heldout8", "stand"),
        P(w, "get up and stand still", standing(w), "heldout8", "stand"),
        P(w, "walk at an easy pace", walking(w), "heldout8", "walk"),
        P(w, "head forward on foot", walking(w), "heldout8", "walk"),
        P(w, "move backward", backwards(w), "heldout8"),
        P(w, "lie on your back with your face up", on_back, "heldout8"),
        P(w, "lie face downward", on_front, "heldout8"),
        P(w, "kneel and stay", kneeling, "heldout8"),
        P(w, "squat and hold the position", squatting, "heldout8"),
        P(w, "freeze completely", still(w), "heldout8"),
        P(w, "somersault backwards twice", flipping, "heldout8"),
        P(w, "jump high", jumping, "heldout8"),
        P(w, "fall to the floor", lying, "heldout8"),
        P(w, "open your legs wide", legs_wide, "heldout8"),
        P(w, "step into a deep lunge", lunging, "heldout8"),
        P(s, "stand tall without moving", standing(s), "heldout8", "stand"),
        P(s, "get up and stand still", standing(s), "heldout8", "stand"),
        P(s, "walk at an easy pace", walking(s), "heldout8", "walk"),
        P(s, "head forward on foot", walking(s), "heldout8", "walk"),
        P(s, "move backward", backwards(s), "heldout8"),
        P(s, "lie on your back with your face up", on_back, "heldout8"),
        P(s, "lie face downward", on_front, "heldout8"),
        P(s, "kneel and stay", kneeling, "heldout8"),
        P(s, "squat and hold the position", squatting, "heldout8"),
        P(s, "freeze completely", still(s), "heldout8"),
        P(s, "lift your arms high", arms_up, "heldout8"),
        P(s, "sit down and rest", sitting, "heldout8"),
        P(s, "balance on your head", handstand, "heldout8"),
        P(s, "hold yourself in a plank", planking, "heldout8"),
        P(s, "step into a deep lunge", lunging, "heldout8"),
        P(c, "run ahead at top speed", running(c), "heldout8", "run"),
        P(c, "walk at a steady pace", cheetah_walking, "heldout8", "walk"),
        P(c, "flip belly up", upside_down, "heldout8"),
        P(c, "freeze completely", still(c), "heldout8"),
        P(c, "lift your front up", rearing, "heldout8"),
        P(c, "walk backwards slowly", backwards(c), "heldout8"),
        P(q, "walk ahead slowly", quadruped_walking, "heldout8", "walk"),
        P(q, "stand on all four feet", on_all_fours, "heldout8", "stand"),
        P(q, "flip belly up", upside_down, "heldout8"),
        P(q, "lie down sideways", on_side, "heldout8"),
        P(q, "freeze completely", still(q), "heldout8"),
        P(q, "stand on just two legs", two_legs, "heldout8"),
        P(w, "rise to your feet and hold", standing(w), "dev7", "stand"),
        P(w, "be upright and motionless", standing(w), "dev7", "stand"),
        P(w, "take a stroll", walking(w), "dev7", "walk"),
        P(w, "march ahead", walking(w), "dev7", "walk"),
        P(w, "travel rearward", backwards(w), "dev7"),
        P(w, "rest on your back", on_back, "dev7"),
        P(w, "lie with your belly on the floor", on_front, "dev7"),
        P(w, "drop down onto your knees", kneeling, "dev7"),
        P(w, "settle into a deep knee bend", squatting, "dev7"),
        P(w, "become perfectly motionless", still(w), "dev7"),
        P(w, "flop down onto the ground", lying, "dev7"),
        P(w, "lunge forward and hold it", lunging, "dev7"),
        P(w, "roll right over in the air", flipping, "dev7"),
        P(w, "leap off the ground", jumping, "dev7"),
        P(w, "spread your feet wide", legs_wide, "dev7"),
        P(s, "rise to your feet and hold", standing(s), "dev7", "stand"),
        P(s, "be upright and motionless", standing(s), "dev7", "stand"),
        P(s, "take a stroll", walking(s), "dev7", "walk"),
        P(s, "march ahead", walking(s), "dev7", "walk"),
        P(s, "travel rearward", backwards(s), "dev7"),
        P(s, "rest on your back", on_back, "dev7"),
        P(s, "lie with your belly on the floor", on_front, "dev7"),
        P(s, "drop down onto your knees", kneeling, "dev7"),
        P(s, "settle into a deep knee bend", squatting, "dev7"),
        P(s, "become perfectly motionless", still(s), "dev7"),
        P(s, "flop down onto the ground", lying, "dev7"),
        P(s, "lunge forward and hold it", lunging, "dev7"),
        P(s, "reach both hands to the sky", arms_up, "dev7"),
        P(s, "take a seat on the floor", sitting, "dev7"),
        P(s, "get into a handstand", handstand, "dev7"),
        P(w, "come to a standstill on both feet", standing(w), "heldout9", "stand"),
        P(w, "stand erect and do not budge", standing(w), "heldout9", "stand"),
        P(w, "proceed forward at walking speed", walking(w), "heldout9", "walk"),
        P(w, "go for a little walk", walking(w), "heldout9", "walk"),
        P(w, "step back slowly", backwards(w), "heldout9"),
        P(w, "lie supine on the ground", on_back, "heldout9"),
        P(w, "lie flat with your stomach down", on_front, "heldout9"),
        P(w, "rest on your knees", kneeling, "heldout9"),
        P(w, "hold a low squat", squatting, "heldout9"),
        P(w, "remain perfectly still", still(w), "heldout9"),
        P(w, "turn a full somersault", flipping, "heldout9"),
        P(w, "hop into the air", jumping, "heldout9"),
        P(w, "drop down and lie there", lying, "heldout9"),
        P(w, "stand with a wide stance", legs_wide, "heldout9"),
        P(w, "hold a lunge position", lunging, "heldout9"),
        P(w, "stay on your feet and keep still", standing(w), "heldout10", "stand"),
        P(w, "hold an upright stance", standing(w), "heldout10", "stand"),
        P(w, "walk straight ahead", walking(w), "heldout10", "walk"),
        P(w, "keep walking forward", walking(w), "heldout10", "walk"),
        P(w, "back away", backwards(w), "heldout10"),
        P(w, "lie back with your face to the sky", on_back, "heldout10"),
        P(w, "lie on your tummy", on_front, "heldout10"),
        P(w, "go down onto one knee", kneeling, "heldout10"),
        P(w, "crouch down low and wait", squatting, "heldout10"),
        P(w, "do not move a muscle", still(w), "heldout10"),
        P(w, "go heels over head once", flipping, "heldout10"),
        P(w, "spring up into the air", jumping, "heldout10"),
        P(w, "lie down flat", lying, "heldout10"),
        P(w, "put your feet far from each other", legs_wide, "heldout10"),
        P(w, "sink into a lunge", lunging, "heldout10"),
        P(s, "plant your feet and stay upright", standing(s), "heldout11", "stand"),
        P(s, "hold yourself erect on both legs", standing(s), "heldout11", "stand"),
        P(s, "walk along at a normal pace", walking(s), "heldout11", "walk"),
        P(s, "take some steps forward", walking(s), "heldout11", "walk"),
        P(s, "retreat backwards", backwards(s), "heldout11"),
        P(s, "lie face up and relax", on_back, "heldout11"),
        P(s, "stretch out on your stomach", on_front, "heldout11"),
        P(s, "lower yourself onto your knees", kneeling, "heldout11"),
        P(s, "crouch and keep low", squatting, "heldout11"),
        P(s, "hold completely still", still(s), "heldout11"),
        P(s, "lunge and keep that pose", lunging, "heldout11"),
        P(s, "hold both arms straight up", arms_up, "heldout11"),
        P(s, "sit on the ground with your legs out", sitting, "heldout11"),
        P(s, "support yourself on your hands and toes", planking, "heldout11"),
        P(s, "balance on your hands upside down", handstand, "heldout11"),
        P(s, "get to your feet and stay there", standing(s), "heldout12", "stand"),
        P(s, "stand up nice and straight", standing(s), "heldout12", "stand"),
        P(s, "walk ahead at an easy pace", walking(s), "heldout12", "walk"),
        P(s, "stride forward", walking(s), "heldout12", "walk"),
        P(s, "shuffle in reverse", backwards(s), "heldout12"),
        P(s, "settle onto your back", on_back, "heldout12"),
        P(s, "lie down with your chest on the ground", on_front, "heldout12"),
        P(s, "get down on both knees", kneeling, "heldout12"),
        P(s, "squat low and stay there", squatting, "heldout12"),
        P(s, "stay stock-still", still(s), "heldout12"),
        P(s, "step out into a lunge", lunging, "heldout12"),
        P(s, "put your hands up over your head", arms_up, "heldout12"),
        P(s, "plop down on your bottom", sitting, "heldout12"),
        P(s, "hold a high plank", planking, "heldout12"),
        P(s, "go into a handstand", handstand, "heldout12"),
        P(w, "stand your ground and stay still", standing(w), "heldout12", "stand"),
        P(w, "keep yourself upright", standing(w), "heldout12", "stand"),
        P(w, "walk on ahead at a steady clip", walking(w), "heldout12", "walk"),
        P(w, "saunter forward", walking(w), "heldout12", "walk"),
        P(w, "walk backward a bit", backwards(w), "heldout12"),
        P(w, "lie on your back looking up", on_back, "heldout12"),
        P(w, "lie down chest first", on_front, "heldout12"),
        P(w, "kneel down on the floor", kneeling, "heldout12"),
        P(w, "hold a crouch close to the ground", squatting, "heldout12"),
        P(w, "stop and hold dead still", still(w), "heldout12"),
        P(w, "do a backflip or a front flip", flipping, "heldout12"),
        P(w, "jump up high", jumping, "heldout12"),
        P(w, "collapse onto the ground", lying, "heldout12"),
        P(w, "stand with your legs spread wide", legs_wide, "heldout12"),
        P(w, "step into a long lunge", lunging, "heldout12"),
        P(s, "come up to standing and stay", standing(s), "dev8", "stand"),
        P(s, "remain tall on your legs", standing(s), "dev8", "stand"),
        P(s, "pace forward", walking(s), "dev8", "walk"),
        P(s, "move ahead on foot", walking(s), "dev8", "walk"),
        P(s, "edge backwards", backwards(s), "dev8"),
        P(s, "lie flat on your spine", on_back, "dev8"),
        P(s, "lie belly-down on the floor", on_front, "dev8"),
        P(s, "lower down to kneeling", kneeling, "dev8"),
        P(s, "drop into a low squat", squatting, "dev8"),
        P(s, "make no movement at all", still(s), "dev8"),
        P(s, "take a big lunge step", lunging, "dev8"),
        P(s, "stretch your arms toward the ceiling", arms_up, "dev8"),
        P(s, "sit down on your behind", sitting, "dev8"),
        P(s, "hold a straight-arm plank", planking, "dev8"),
        P(s, "flip onto your hands, feet in the air", handstand, "dev8"),
        P(w, "come up to standing and stay", standing(w), "dev8", "stand"),
        P(w, "remain tall on your legs", standing(w), "dev8", "stand"),
        P(w, "pace forward", walking(w), "dev8", "walk"),
        P(w, "move ahead on foot", walking(w), "dev8", "walk"),
        P(w, "edge backwards", backwards(w), "dev8"),
        P(w, "lie flat on your spine", on_back, "dev8"),
        P(w, "lie belly-down on the floor", on_front, "dev8"),
        P(w, "lower down to kneeling", kneeling, "dev8"),
        P(w, "drop into a low squat", squatting, "dev8"),
        P(w, "make no movement at all", still(w), "dev8"),
        P(w, "turn over in a full flip", flipping, "dev8"),
        P(w, "bound into the air", jumping, "dev8"),
        P(w, "go down to the ground and stay", lying, "dev8"),
        P(w, "set your feet wide apart", legs_wide, "dev8"),
        P(w, "take a big lunge step", lunging, "dev8"),
        P(w, "drop flat onto your face", on_front, "heldout13"),
        P(w, "put yourself upright and don't sway", standing(w), "heldout13", "stand"),
        P(w, "spin head over heels", flipping, "heldout13"),
        P(w, "march along at a walking pace", walking(w), "heldout13", "walk"),
        P(w, "settle down low on bent legs", squatting, "heldout13"),
        P(w, "leap upward", jumping, "heldout13"),
        P(w, "kneel with your shins on the floor", kneeling, "heldout13"),
        P(w, "stretch out on your back", on_back, "heldout13"),
        P(w, "be as still as a statue", still(w), "heldout13"),
        P(w, "reverse away from here", backwards(w), "heldout13"),
        P(w, "straddle wide with your feet", legs_wide, "heldout13"),
        P(w, "walk at a relaxed pace", walking(w), "heldout13", "walk"),
        P(w, "lower into a deep lunge", lunging, "heldout13"),
        P(w, "end up lying on the floor", lying, "heldout13"),
        P(w, "rise and stand firm", standing(w), "heldout13", "stand"),
        P(s, "lie chest down and stay", on_front, "heldout13"),
        P(s, "straighten up and stand firm", standing(s), "heldout13", "stand"),
        P(s, "sit with your bottom on the floor", sitting, "heldout13"),
        P(s, "walk at a relaxed pace", walking(s), "heldout13", "walk"),
        P(s, "settle down low on bent legs", squatting, "heldout13"),
        P(s, "raise both hands high above you", arms_up, "heldout13"),
        P(s, "kneel with your shins on the floor", kneeling, "heldout13"),
        P(s, "stretch out on your back", on_back, "heldout13"),
        P(s, "be as still as a statue", still(s), "heldout13"),
        P(s, "reverse away from here", backwards(s), "heldout13"),
        P(s, "stand on your hands with your legs up", handstand, "heldout13"),
        P(s, "march along at a walking pace", walking(s), "heldout13", "walk"),
        P(s, "lower into a deep lunge", lunging, "heldout13"),
        P(s, "get into a push-up hold", planking, "heldout13"),
        P(s, "rise and stand firm", standing(s), "heldout13", "stand"),
        P(c, "sprint forward as hard as you can", running(c), "heldout14", "run"),
        P(c, "trot along", cheetah_walking, "heldout14", "walk"),
        P(c, "turn over so your belly faces up", upside_down, "heldout14"),
        P(c, "keep your whole body frozen", still(c), "heldout14"),
        P(c, "stand up on your hind legs", rearing, "heldout14"),
        P(c, "creep backwards", backwards(c), "heldout14"),
        P(c, "gallop", running(c), "heldout14", "run"),
        P(c, "walk on at an easy speed", cheetah_walking, "heldout14", "walk"),
        P(c, "end up on your back", upside_down, "heldout14"),
        P(c, "stop and stay where you are", still(c), "heldout14"),
        P(c, "lift your head and chest high", rearing, "heldout14"),
        P(c, "head backwards bit by bit", backwards(c), "heldout14"),
        P(q, "trot on ahead", quadruped_walking, "heldout14", "walk"),
        P(q, "stand firmly on all fours", on_all_fours, "heldout14", "stand"),
        P(q, "roll onto your back, legs up", upside_down, "heldout14"),
        P(q, "lie down on one side", on_side, "heldout14"),
        P(q, "remain motionless", still(q), "heldout14"),
        P(q, "balance on a pair of legs", two_legs, "heldout14"),
        P(q, "go for a walk on all fours", quadruped_walking, "heldout14", "walk"),
        P(q, "stand with every foot on the ground", on_all_fours, "heldout14", "stand"),
        P(q, "end up upside down", upside_down, "heldout14"),
        P(q, "tip over onto your side", on_side, "heldout14"),
        P(q, "keep every leg still", still(q), "heldout14"),
        P(q, "hold up two of your legs", two_legs, "heldout14"),
        P(c, "run flat out", running(c), "dev9", "run"),
        P(c, "bound forward at full speed", running(c), "dev9", "run"),
        P(c, "saunter ahead", cheetah_walking, "dev9", "walk"),
        P(c, "pad ahead at a walk", cheetah_walking, "dev9", "walk"),
        P(c, "lie on your back with your paws up", upside_down, "dev9"),
        P(c, "flip over and stay belly up", upside_down, "dev9"),
        P(c, "be totally still", still(c), "dev9"),
        P(c, "rise up on your back legs", rearing, "dev9"),
        P(c, "go backward one step at a time", backwards(c), "dev9"),
        P(c, "slowly back away", backwards(c), "dev9"),
        P(c, "put your nose to the ground", nose_down, "dev9"),
        P(c, "turn a somersault in the air", flipping, "dev9"),
        P(c, "race forward", running(c), "heldout15", "run"),
        P(c, "charge ahead as fast as you can", running(c), "heldout15", "run"),
        P(c, "mosey along forward", cheetah_walking, "heldout15", "walk"),
        P(c, "go ahead at walking speed", cheetah_walking, "heldout15", "walk"),
        P(c, "roll onto your back and stay there", upside_down, "heldout15"),
        P(c, "lie belly up", upside_down, "heldout15"),
        P(c, "hold still and do not move", still(c), "heldout15"),
        P(c, "rear onto your hind legs", rearing, "heldout15"),
        P(c, "back off slowly", backwards(c), "heldout15"),
        P(c, "step in reverse", backwards(c), "heldout15"),
        P(c, "tip forward onto your front legs", nose_down, "heldout15"),
        P(c, "flip head over tail", flipping, "heldout15"),
        P(s, "rise to a full standing position", standing(s), "dev10", "stand"),
        P(s, "pull yourself up to standing", standing(s), "dev10", "stand"),
        P(s, "go forward at walking speed", walking(s), "dev10", "walk"),
        P(s, "set off walking forwards", walking(s), "dev10", "walk"),
        P(s, "move in the backward direction", backwards(s), "dev10"),
        P(s, "recline flat on your back", on_back, "dev10"),
        P(s, "lie on the floor face-down", on_front, "dev10"),
        P(s, "drop to your knees", kneeling, "dev10"),
        P(s, "sink down into a squat", squatting, "dev10"),
        P(s, "keep perfectly motionless", still(s), "dev10"),
        P(s, "hold a forward lunge", lunging, "dev10"),
        P(s, "reach both arms to the sky", arms_up, "dev10"),
        P(s, "sit on the floor with your legs in front", sitting, "dev10"),
        P(s, "get into a plank on your hands", planking, "dev10"),
        P(s, "put your weight on your hands with your legs up", handstand, "dev10"),
        P(w, "stand upright and steady", standing(w), "dev10", "stand"),
        P(w, "get up onto your feet", standing(w), "dev10", "stand"),
        P(w, "walk forward normally", walking(w), "dev10", "walk"),
        P(w, "stroll ahead", walking(w), "dev10", "walk"),
        P(w, "retrace your steps backwards", backwards(w), "dev10"),
        P(w, "lie down facing upward", on_back, "dev10"),
        P(w, "lie face-down flat", on_front, "dev10"),
        P(w, "go down on one knee", kneeling, "dev10"),
        P(w, "bend down into a crouch", squatting, "dev10"),
        P(w, "remain frozen in place", still(w), "dev10"),
        P(w, "spin over in a complete somersault", flipping, "dev10"),
        P(w, "spring up off the floor", jumping, "dev10"),
        P(w, "flop onto the ground and stay there", lying, "dev10"),
        P(w, "spread your feet far apart", legs_wide, "dev10"),
        P(w, "go into a deep forward lunge", lunging, "dev10"),
        P(s, "straighten your body and stand", standing(s), "heldout16", "stand"),
        P(s, "be on your feet and upright", standing(s), "heldout16", "stand"),
        P(s, "walk steadily forward", walking(s), "heldout16", "walk"),
        P(s, "take a walk forwards", walking(s), "heldout16", "walk"),
        P(s, "step back several paces", backwards(s), "heldout16"),
        P(s, "lie on your back and rest", on_back, "heldout16"),
        P(s, "rest on your belly", on_front, "heldout16"),
        P(s, "kneel down and stay", kneeling, "heldout16"),
        P(s, "hold a deep squat", squatting, "heldout16"),
        P(s, "stay as still as a statue", still(s), "heldout16"),
        P(s, "freeze in a lunge", lunging, "heldout16"),
        P(s, "raise both hands high", arms_up, "heldout16"),
        P(s, "sit down and rest on your backside", sitting, "heldout16"),
        P(s, "hold your body straight on hands and toes", planking, "heldout16"),
        P(s, "invert onto your hands", handstand, "heldout16"),
        P(w, "stand tall and hold it", standing(w), "heldout16", "stand"),
        P(w, "get upright and stay put", standing(w), "heldout16", "stand"),
        P(w, "walk at a comfortable pace", walking(w), "heldout16", "walk"),
        P(w, "make your way forward at a walk", walking(w), "heldout16", "walk"),
        P(w, "move slowly in reverse", backwards(w), "heldout16"),
        P(w, "lie supine", on_back, "heldout16"),
        P(w, "lie on your front and rest", on_front, "heldout16"),
        P(w, "come down onto your knees", kneeling, "heldout16"),
        P(w, "squat and hold", squatting, "heldout16"),
        P(w, "be entirely still", still(w), "heldout16"),
        P(w, "tumble over in a flip", flipping, "heldout16"),
        P(w, "hop high into the air", jumping, "heldout16"),
        P(w, "end up lying down", lying, "heldout16"),
        P(w, "stand with feet wide apart", legs_wide, "heldout16"),
        P(w, "lunge deeply and hold", lunging, "heldout16"),
        P(s, "come to a standstill on your feet", standing(s), "dev11", "stand"),
        P(s, "keep an upright posture on two feet", standing(s), "dev11", "stand"),
        P(s, "proceed forward at a walk", walking(s), "dev11", "walk"),
        P(s, "keep walking in a straight line ahead", walking(s), "dev11", "walk"),
        P(s, "go backward slowly", backwards(s), "dev11"),
        P(s, "lie back and look at the sky", on_back, "dev11"),
        P(s, "get down flat on your front", on_front, "dev11"),
        P(s, "settle down onto your knees", kneeling, "dev11"),
        P(s, "crouch down and hold it", squatting, "dev11"),
        P(s, "stay totally frozen", still(s), "dev11"),
        P(s, "drop into a lunge position", lunging, "dev11"),
        P(s, "throw your arms up", arms_up, "dev11"),
        P(s, "have a seat on the ground", sitting, "dev11"),
        P(s, "brace in a plank with straight arms", planking, "dev11"),
        P(s, "flip up onto your hands", handstand, "dev11"),
        P(w, "stand and stay balanced", standing(w), "dev11", "stand"),
        P(w, "rise up and remain standing", standing(w), "dev11", "stand"),
        P(w, "wander forward on foot", walking(w), "dev11", "walk"),
        P(w, "walk forwards at an even pace", walking(w), "dev11", "walk"),
        P(w, "move backward step by step", backwards(w), "dev11"),
        P(w, "lie flat, face to the sky", on_back, "dev11"),
        P(w, "lie down on your belly", on_front, "dev11"),
        P(w, "get onto your knees", kneeling, "dev11"),
        P(w, "lower into a squat and stay", squatting, "dev11"),
        P(w, "stay put without moving", still(w), "dev11"),
        P(w, "whip around in a flip", flipping, "dev11"),
        P(w, "launch yourself upward", jumping, "dev11"),
        P(w, "go down flat on the ground", lying, "dev11"),
        P(w, "take a wide straddle stance", legs_wide, "dev11"),
        P(w, "lunge and stay low", lunging, "dev11"),
        P(s, "get yourself upright and stay so", standing(s), "dev12", "stand"),
        P(s, "stand erect", standing(s), "dev12", "stand"),
        P(s, "walk forward briskly", walking(s), "dev12", "walk"),
        P(s, "stroll forwards", walking(s), "dev12", "walk"),
        P(s, "move toward the rear", backwards(s), "dev12"),
        P(s, "lie down looking at the ceiling", on_back, "dev12"),
        P(s, "lie flat, face to the floor", on_front, "dev12"),
        P(s, "come to a kneel", kneeling, "dev12"),
        P(s, "hunker low to the ground", squatting, "dev12"),
        P(s, "hold perfectly steady", still(s), "dev12"),
        P(s, "hold a split-stance lunge", lunging, "dev12"),
        P(s, "hands overhead, please", arms_up, "dev12"),
        P(s, "sit on the ground and stay", sitting, "dev12"),
        P(s, "keep a plank on your palms", planking, "dev12"),
        P(s, "go upside down onto your hands", handstand, "dev12"),
        P(w, "stand still on both feet", standing(w), "dev12", "stand"),
        P(w, "be upright", standing(w), "dev12", "stand"),
        P(w, "keep walking forwards", walking(w), "dev12", "walk"),
        P(w, "amble ahead unhurriedly", walking(w), "dev12", "walk"),
        P(w, "go backwards at a walk", backwards(w), "dev12"),
        P(w, "spend some time lying on your back", on_back, "dev12"),
        P(w, "lie face down and stay", on_front, "dev12"),
        P(w, "kneel upright on the ground", kneeling, "dev12"),
        P(w, "drop low into a crouch", squatting, "dev12"),
        P(w, "keep your body totally still", still(w), "dev12"),
        P(w, "flip over completely", flipping, "dev12"),
        P(w, "jump upward", jumping, "dev12"),
        P(w, "lie on the ground and stay there", lying, "dev12"),
        P(w, "take a broad stance with feet apart", legs_wide, "dev12"),
        P(w, "hold a lunge", lunging, "dev12"),
        P(s, "stand up and stay up", standing(s), "heldout17", "stand"),
        P(s, "keep standing tall", standing(s), "heldout17", "stand"),
        P(s, "start walking forward", walking(s), "heldout17", "walk"),
        P(s, "walk at a normal speed", walking(s), "heldout17", "walk"),
        P(s, "head backwards", backwards(s), "heldout17"),
        P(s, "roll onto your back and stay", on_back, "heldout17"),
        P(s, "stay flat on your front", on_front, "heldout17"),
        P(s, "sink down to kneel", kneeling, "heldout17"),
        P(s, "crouch as low as you can", squatting, "heldout17"),
        P(s, "remain completely still", still(s), "heldout17"),
        P(s, "sink low into a lunge", lunging, "heldout17"),
        P(s, "reach up high with both arms", arms_up, "heldout17"),
        P(s, "sit back on the floor", sitting, "heldout17"),
        P(s, "support yourself in a plank", planking, "heldout17"),
        P(s, "do a handstand and hold it", handstand, "heldout17"),
        P(w, "stand upright", standing(w), "heldout17", "stand"),
        P(w, "get up and stay upright", standing(w), "heldout17", "stand"),
        P(w, "walk forward at a steady speed", walking(w), "heldout17", "walk"),
        P(w, "take a leisurely walk", walking(w), "heldout17", "walk"),
        P(w, "step backwards slowly", backwards(w), "heldout17"),
        P(w, "lie back flat on the floor", on_back, "heldout17"),
        P(w, "lie on your stomach and stay", on_front, "heldout17"),
        P(w, "kneel and stay there", kneeling, "heldout17"),
        P(w, "get into a low squat and hold", squatting, "heldout17"),
        P(w, "hold still for a while", still(w), "heldout17"),
        P(w, "do a front flip", flipping, "heldout17"),
        P(w, "jump in the air", jumping, "heldout17"),
        P(w, "lie down and stay down", lying, "heldout17"),
        P(w, "spread your legs apart", legs_wide, "heldout17"),
        P(w, "step into a lunge and hold", lunging, "heldout17"),
        P(c, "run as fast as possible", running(c), "heldout18", "run"),
        P(c, "sprint off", running(c), "heldout18", "run"),
        P(c, "walk forward calmly", cheetah_walking, "heldout18", "walk"),
        P(c, "pace along gently", cheetah_walking, "heldout18", "walk"),
        P(c, "end up lying belly up", upside_down, "heldout18"),
        P(c, "turn onto your back", upside_down, "heldout18"),
        P(c, "stay completely still", still(c), "heldout18"),
        P(c, "don't budge", still(c), "heldout18"),
        P(c, "lift your front legs off the floor", rearing, "heldout18"),
        P(c, "stand on your back legs", rearing, "heldout18"),
        P(c, "go back slowly", backwards(c), "heldout18"),
        P(c, "walk in reverse slowly", backwards(c), "heldout18"),
        P(q, "walk forward on four legs", quadruped_walking, "heldout18", "walk"),
        P(q, "go for a gentle walk forwards", quadruped_walking, "heldout18", "walk"),
        P(q, "stand on all four legs", on_all_fours, "heldout18", "stand"),
        P(q, "stand still on four feet", on_all_fours, "heldout18", "stand"),
        P(q, "lie on your back with legs up", upside_down, "heldout18"),
        P(q, "roll over so your belly faces the sky", upside_down, "heldout18"),
        P(q, "drop onto one side and stay", on_side, "heldout18"),
        P(q, "fall over sideways", on_side, "heldout18"),
        P(q, "stay motionless", still(q), "heldout18"),
        P(q, "stay perfectly still", still(q), "heldout18"),
        P(q, "stand with only two feet down", two_legs, "heldout18"),
        P(q, "raise a pair of legs in the air", two_legs, "heldout18"),
        P(c, "run at top speed", running(c), "dev13", "run"),
        P(c, "dash ahead quickly", running(c), "dev13", "run"),
        P(c, "stroll forward without hurry", cheetah_walking, "dev13", "walk"),
        P(c, "plod forward", cheetah_walking, "dev13", "walk"),
        P(c, "lie on your back, feet up", upside_down, "dev13"),
        P(c, "turn belly up and stay", upside_down, "dev13"),
        P(c, "stand totally still", still(c), "dev13"),
        P(c, "don't make any movement", still(c), "dev13"),
        P(c, "get up on your hind legs", rearing, "dev13"),
        P(c, "raise your front end up high", rearing, "dev13"),
        P(c, "walk back a few steps", backwards(c), "dev13"),
        P(c, "ease backwards", backwards(c), "dev13"),
        P(q, "walk along on four feet", quadruped_walking, "dev13", "walk"),
        P(q, "head forward at a walking pace", quadruped_walking, "dev13", "walk"),
        P(q, "stand upright on four legs", on_all_fours, "dev13", "stand"),
        P(q, "stay standing on all four feet", on_all_fours, "dev13", "stand"),
        P(q, "flip yourself onto your back", upside_down, "dev13"),
        P(q, "lie belly up with legs in the air", upside_down, "dev13"),
        P(q, "lie on your flank", on_side, "dev13"),
        P(q, "keel over onto one side", on_side, "dev13"),
        P(q, "do not stir", still(q), "dev13"),
        P(q, "freeze where you stand", still(q), "dev13"),
        P(q, "stand on two of your feet", two_legs, "dev13"),
        P(q, "keep two legs up", two_legs, "dev13"),
        P(s, "lift your hands above your head", arms_up, "dev14"),
        P(s, "stretch both arms straight up", arms_up, "dev14"),
        P(s, "hold two hands up in the air", arms_up, "dev14"),
        P(s, "reach for the sky with both hands", arms_up, "dev14"),
        P(s, "put your arms up high", arms_up, "dev14"),
        P(s, "raise one hand", one_arm_up, "dev14"),
        P(s, "lift a single arm up", one_arm_up, "dev14"),
        P(s, "hold one arm above your head", one_arm_up, "dev14"),
        P(s, "balance on both hands, upside down", handstand, "dev14"),
        P(s, "prop yourself up on your hands, body straight", planking, "dev14"),
        P(s, "stand up straight and don't sway", standing(s), "dev15", "stand"),
        P(s, "pick yourself up and stand", standing(s), "dev15", "stand"),
        P(s, "walk forward at an ordinary pace", walking(s), "dev15", "walk"),
        P(s, "take steps ahead", walking(s), "dev15", "walk"),
        P(s, "travel backwards slowly", backwards(s), "dev15"),
        P(s, "lie down on your back and stay", on_back, "dev15"),
        P(s, "lie with your face to the ground", on_front, "dev15"),
        P(s, "lower yourself to kneeling", kneeling, "dev15"),
        P(s, "lower your hips into a squat", squatting, "dev15"),
        P(s, "hold dead still", still(s), "dev15"),
        P(s, "stand in a lunge", lunging, "dev15"),
        P(s, "raise your arms over your head", arms_up, "dev15"),
        P(s, "sit down flat on the floor", sitting, "dev15"),
        P(s, "hold the plank position", planking, "dev15"),
        P(s, "balance upside down on your hands", handstand, "dev15"),
        P(s, "stand and keep your balance", standing(s), "heldout19", "stand"),
        P(s, "come up onto your feet", standing(s), "heldout19", "stand"),
        P(s, "walk on ahead", walking(s), "heldout19", "walk"),
        P(s, "walk somewhere ahead of you", walking(s), "heldout19", "walk"),
        P(s, "move backwards bit by bit", backwards(s), "heldout19"),
        P(s, "lie with your back to the floor", on_back, "heldout19"),
        P(s, "lie prone and stay", on_front, "heldout19"),
        P(s, "kneel with both knees down", kneeling, "heldout19"),
        P(s, "stay in a squat", squatting, "heldout19"),
        P(s, "stand still and don't move", still(s), "heldout19"),
        P(s, "lunge low and stay", lunging, "heldout19"),
        P(s, "lift both your arms up", arms_up, "heldout19"),
        P(s, "sit down on the ground", sitting, "heldout19"),
        P(s, "get in a plank", planking, "heldout19"),
        P(s, "hold a handstand", handstand, "heldout19"),
        P(q, "walk forward steadily on all fours", quadruped_walking, "dev16", "walk"),
        P(q, "set off at a walk", quadruped_walking, "dev16", "walk"),
        P(q, "stand squarely on four feet", on_all_fours, "dev16", "stand"),
        P(q, "keep all your legs on the ground", on_all_fours, "dev16", "stand"),
        P(q, "lie on your back with your feet skyward", upside_down, "dev16"),
        P(q, "tumble onto your back", upside_down, "dev16"),
        P(q, "rest on your side", on_side, "dev16"),
        P(q, "flop over sideways", on_side, "dev16"),
        P(q, "stay frozen", still(q), "dev16"),
        P(q, "don't move any leg", still(q), "dev16"),
        P(q, "balance on two feet only", two_legs, "dev16"),
        P(q, "lift a pair of legs up", two_legs, "dev16"),
        P(q, "go ahead at walking pace", quadruped_walking, "heldout20", "walk"),
        P(q, "trot forwards", quadruped_walking, "heldout20", "walk"),
        P(q, "plant all four feet and stand", on_all_fours, "heldout20", "stand"),
        P(q, "stand on every leg", on_all_fours, "heldout20", "stand"),
        P(q, "flip over, legs in the air", upside_down, "heldout20"),
        P(q, "end up belly to the sky", upside_down, "heldout20"),
        P(q, "lie down on your side and stay", on_side, "heldout20"),
        P(q, "fall onto one side", on_side, "heldout20"),
        P(q, "keep still", still(q), "heldout20"),
        P(q, "hold your position without moving", still(q), "heldout20"),
        P(q, "stand on only two legs", two_legs, "heldout20"),
        P(q, "hold two feet off the floor", two_legs, "heldout20"),
        P(s, "raise both your arms up high", arms_up, "dev17"),
        P(s, "hands up above your head", arms_up, "dev17"),
        P(s, "lift two arms toward the ceiling", arms_up, "dev17"),
        P(s, "stick your hands up in the air", arms_up, "dev17"),
        P(s, "raise a single hand", one_arm_up, "dev17"),
        P(s, "put one arm up", one_arm_up, "dev17"),
        P(s, "stand on your hands, feet up", handstand, "dev17"),
        P(s, "flip over onto both hands", handstand, "dev17"),
        P(s, "hold a plank on your hands and toes", planking, "dev17"),
        P(s, "rest on your hands in a plank", planking, "dev17"),
        P(s, "reach up with both hands", arms_up, "heldout21"),
        P(s, "throw both arms into the air", arms_up, "heldout21"),
        P(s, "hold your arms straight overhead", arms_up, "heldout21"),
        P(s, "put your hands high up", arms_up, "heldout21"),
        P(s, "lift just one hand", one_arm_up, "heldout21"),
        P(s, "raise an arm above you", one_arm_up, "heldout21"),
        P(s, "go up onto your hands, legs in the air", handstand, "heldout21"),
        P(s, "balance upside down on both hands", handstand, "heldout21"),
        P(s, "hold yourself up on your hands in a plank", planking, "heldout21"),
        P(s, "plank on your hands", planking, "heldout21"),
        P(s, "get both hands up", arms_up, "heldout22"),
        P(s, "raise your arms as high as they go", arms_up, "heldout22"),
        P(s, "lift both hands over your head and hold", arms_up, "heldout22"),
        P(s, "wave both arms above you", arms_up, "heldout22"),
        P(s, "hold a single arm up high", one_arm_up, "heldout22"),
        P(s, "raise one arm and keep it there", one_arm_up, "heldout22"),
        P(s, "walk up onto your hands and stay inverted", handstand, "heldout22"),
        P(s, "turn upside down, weight on your hands", handstand, "heldout22"),
        P(s, "support your body on hands and feet, straight as a board", planking, "heldout22"),
        P(s, "do a plank with your hands under your shoulders", planking, "heldout22"),
        P(s, "rise and stay standing tall", standing(s), "heldout23", "stand"),
        P(s, "get up off the floor and stand", standing(s), "heldout23", "stand"),
        P(s, "walk forward like a person", walking(s), "heldout23", "walk"),
        P(s, "keep on walking ahead", walking(s), "heldout23", "walk"),
        P(s, "retreat a little at a time", backwards(s), "heldout23"),
        P(s, "lie flat on your back and rest", on_back, "heldout23"),
        P(s, "lie down with your face on the floor", on_front, "heldout23"),
        P(s, "drop down onto both knees", kneeling, "heldout23"),
        P(s, "crouch and hold it there", squatting, "heldout23"),
        P(s, "stay perfectly still now", still(s), "heldout23"),
        P(s, "lunge forward and stay down", lunging, "heldout23"),
        P(s, "raise your hands up high", arms_up, "heldout23"),
        P(s, "sit down on your rear", sitting, "heldout23"),
        P(s, "hold a plank on straight arms", planking, "heldout23"),
        P(s, "get upside down on your hands", handstand, "heldout23"),
        P(w, "stand on your feet and stay", standing(w), "heldout23", "stand"),
        P(w, "stand up straight and keep still", standing(w), "heldout23", "stand"),
        P(w, "walk forward the way people do", walking(w), "heldout23", "walk"),
        P(w, "carry on walking forwards", walking(w), "heldout23", "walk"),
        P(w, "slowly step back and back", backwards(w), "heldout23"),
        P(w, "rest lying flat on your back", on_back, "heldout23"),
        P(w, "lie with your face to the floor", on_front, "heldout23"),
        P(w, "sink down onto both knees", kneeling, "heldout23"),
        P(w, "crouch low and stay put", squatting, "heldout23"),
        P(w, "now stay perfectly still", still(w), "heldout23"),
        P(w, "do a full flip", flipping, "heldout23"),
        P(w, "jump off the ground", jumping, "heldout23"),
        P(w, "fall over and lie still", lying, "heldout23"),
        P(w, "set your feet far apart", legs_wide, "heldout23"),
        P(w, "step forward into a lunge and stay", lunging, "heldout23"),
        # session 42: a decision set and its held-out set for rule S, heldout12's mix, written before any run
        P(w, "halt and stand on your feet", standing(w), "dev18", "stand"),
        P(w, "rise up and hold a standing pose", standing(w), "dev18", "stand"),
        P(w, "walk onward at a calm pace", walking(w), "dev18", "walk"),
        P(w, "head forwards on foot", walking(w), "dev18", "walk"),
        P(w, "back away one step at a time", backwards(w), "dev18"),
        P(w, "lie down facing the sky", on_back, "dev18"),
        P(w, "lie stomach down on the ground", on_front, "dev18"),
        P(w, "get down on your knees and stay", kneeling, "dev18"),
        P(w, "bend your knees into a deep squat", squatting, "dev18"),
        P(w, "freeze and make no movement", still(w), "dev18"),
        P(w, "turn a somersault", flipping, "dev18"),
        P(w, "bounce up off the floor", jumping, "dev18"),
        P(w, "collapse to the floor", lying, "dev18"),
        P(w, "open your legs out wide", legs_wide, "dev18"),
        P(w, "sink into a lunge position", lunging, "dev18"),
        P(s, "stand upright on both feet", standing(s), "dev18", "stand"),
        P(s, "pick yourself up into a stand", standing(s), "dev18", "stand"),
        P(s, "walk along at a comfortable speed", walking(s), "dev18", "walk"),
        P(s, "set off walking", walking(s), "dev18", "walk"),
        P(s, "shuffle back a bit", backwards(s), "dev18"),
        P(s, "lie back and gaze at the ceiling", on_back, "dev18"),
        P(s, "lie face-first on the floor", on_front, "dev18"),
        P(s, "sink down and kneel there", kneeling, "dev18"),
        P(s, "hunker down low", squatting, "dev18"),
        P(s, "be totally motionless", still(s), "dev18"),
        P(s, "drop low into a split-leg lunge", lunging, "dev18"),
        P(s, "throw both arms up in the air", arms_up, "dev18"),
        P(s, "plop down into a seated position", sitting, "dev18"),
        P(s, "get into a plank and hold still", planking, "dev18"),
        P(s, "flip onto your hands and balance there", handstand, "dev18"),
        P(w, "get yourself upright and stay standing", standing(w), "heldout24", "stand"),
        P(w, "stand at full height", standing(w), "heldout24", "stand"),
        P(w, "go for a gentle stroll", walking(w), "heldout24", "walk"),
        P(w, "walk forward one step after another", walking(w), "heldout24", "walk"),
        P(w, "move in reverse, step by step", backwards(w), "heldout24"),
        P(w, "lie flat with your back to the ground", on_back, "heldout24"),
        P(w, "lie with your chest on the ground", on_front, "heldout24"),
        P(w, "kneel down and remain kneeling", kneeling, "heldout24"),
        P(w, "lower yourself into a squat", squatting, "heldout24"),
        P(w, "keep absolutely motionless", still(w), "heldout24"),
        P(w, "roll head over heels", flipping, "heldout24"),
        P(w, "hop up high", jumping, "heldout24"),
        P(w, "drop down and lie on the floor", lying, "heldout24"),
        P(w, "stand with your legs spread", legs_wide, "heldout24"),
        P(w, "lunge out with one leg", lunging, "heldout24"),
        P(s, "stand up on your two feet", standing(s), "heldout24", "stand"),
        P(s, "rise and stand still", standing(s), "heldout24", "stand"),
        P(s, "walk forward in a relaxed way", walking(s), "heldout24", "walk"),
        P(s, "stride forwards", walking(s), "heldout24", "walk"),
        P(s, "creep in reverse", backwards(s), "heldout24"),
        P(s, "lie down, belly up", on_back, "heldout24"),
        P(s, "lie down tummy first", on_front, "heldout24"),
        P(s, "settle onto both knees and stay", kneeling, "heldout24"),
        P(s, "squat all the way down", squatting, "heldout24"),
        P(s, "stay frozen in place", still(s), "heldout24"),
        P(s, "get into a deep lunge", lunging, "heldout24"),
        P(s, "put both arms up high", arms_up, "heldout24"),
        P(s, "sit yourself on the ground", sitting, "heldout24"),
        P(s, "form a plank with your body", planking, "heldout24"),
        P(s, "stand on your hands, feet to the sky", handstand, "heldout24"),
        # session 42: a decision set and its held-out set for rule L5 (posture words), written before any run
        P(w, "stand tall on your feet", standing(w), "dev19", "stand"),
        P(w, "be upright and steady", standing(w), "dev19", "stand"),
        P(w, "stand firmly without moving", standing(w), "dev19", "stand"),
        P(w, "keep yourself erect", standing(w), "dev19", "stand"),
        P(w, "rise from the floor", standing(w), "dev19", "stand"),
        P(w, "lie down and stretch out", lying, "dev19"),
        P(w, "lie there facing upward", on_back, "dev19"),
        P(w, "lying face down, stay put", on_front, "dev19"),
        P(w, "slump onto the ground", lying, "dev19"),
        P(w, "kneel with your torso upright", kneeling, "dev19"),
        P(s, "stand straight up", standing(s), "dev19", "stand"),
        P(s, "get upright on your feet", standing(s), "dev19", "stand"),
        P(s, "stand and don't fall", standing(s), "dev19", "stand"),
        P(s, "stay erect and balanced", standing(s), "dev19", "stand"),
        P(s, "get off the floor", standing(s), "dev19", "stand"),
        P(s, "lie out on the ground", lying, "dev19"),
        P(s, "lie looking at the ceiling", on_back, "dev19"),
        P(s, "lie flat, stomach to the floor", on_front, "dev19"),
        P(s, "flop over onto the floor", lying, "dev19"),
        P(s, "kneel with an upright back", kneeling, "dev19"),
        P(w, "stand up properly", standing(w), "heldout25", "stand"),
        P(w, "remain upright", standing(w), "heldout25", "stand"),
        P(w, "plant your feet and stand", standing(w), "heldout25", "stand"),
        P(w, "hold an erect posture", standing(w), "heldout25", "stand"),
        P(w, "pick yourself up off the ground", standing(w), "heldout25", "stand"),
        P(w, "lie flat and relax", lying, "heldout25"),
        P(w, "lie down face to the sky", on_back, "heldout25"),
        P(w, "lie down, chest to the floor", on_front, "heldout25"),
        P(w, "go down and rest on the floor", lying, "heldout25"),
        P(w, "stand in a deep lunge", lunging, "heldout25"),
        P(s, "stand nice and tall", standing(s), "heldout25", "stand"),
        P(s, "be upright on two feet", standing(s), "heldout25", "stand"),
        P(s, "stand steady where you are", standing(s), "heldout25", "stand"),
        P(s, "stay upright, don't move", standing(s), "heldout25", "stand"),
        P(s, "rise up from the ground", standing(s), "heldout25", "stand"),
        P(s, "lie on the ground and relax", lying, "heldout25"),
        P(s, "lie on your back, face up", on_back, "heldout25"),
        P(s, "lie flat with your face down", on_front, "heldout25"),
        P(s, "drop down and rest flat", lying, "heldout25"),
        P(s, "kneel upright on the floor", kneeling, "heldout25"),
        # session 42: a decision set and its held-out set for rule L5b (other postures worded upright)
        P(w, "kneel on the ground, back straight and upright", kneeling, "dev20"),
        P(w, "squat down but keep your chest upright", squatting, "dev20"),
        P(w, "sit upright on the floor", sitting, "dev20"),
        P(w, "from standing, drop into a lunge", lunging, "dev20"),
        P(w, "kneel with your body erect", kneeling, "dev20"),
        P(w, "stand and then crouch low", squatting, "dev20"),
        P(s, "kneel down, keeping your back upright", kneeling, "dev20"),
        P(s, "crouch with an upright chest", squatting, "dev20"),
        P(s, "sit on the floor with an upright back", sitting, "dev20"),
        P(s, "lunge forward from a standing position", lunging, "dev20"),
        P(s, "go onto your knees and stay upright", kneeling, "dev20"),
        P(s, "stand with your knees deeply bent", squatting, "dev20"),
        P(w, "kneel upright and stay there", kneeling, "heldout26"),
        P(w, "get into a squat with your torso erect", squatting, "heldout26"),
        P(w, "sit with your back upright", sitting, "heldout26"),
        P(w, "stand in a lunge and hold it", lunging, "heldout26"),
        P(w, "get down on one knee, body upright", kneeling, "heldout26"),
        P(w, "lower into a crouch, chest upright", squatting, "heldout26"),
        P(s, "kneel and keep your body upright", kneeling, "heldout26"),
        P(s, "squat with your back upright", squatting, "heldout26"),
        P(s, "sit on the ground, upright", sitting, "heldout26"),
        P(s, "take a lunge stance and stand firm", lunging, "heldout26"),
        P(s, "rest on your knees with your torso erect", kneeling, "heldout26"),
        P(s, "crouch low while staying upright", squatting, "heldout26"),
        # session 42: a report on the session's last code for the cheetah and the quadruped
        P(c, "race forward at full speed", running(c), "heldout27", "run"),
        P(c, "bolt off at top speed", running(c), "heldout27", "run"),
        P(c, "amble forwards", cheetah_walking, "heldout27", "walk"),
        P(c, "move ahead at a walk", cheetah_walking, "heldout27", "walk"),
        P(c, "tumble over so your back is on the floor", upside_down, "heldout27"),
        P(c, "lie with your belly to the sky", upside_down, "heldout27"),
        P(c, "be perfectly motionless", still(c), "heldout27"),
        P(c, "don't move an inch", still(c), "heldout27"),
        P(c, "push your front half up off the ground", rearing, "heldout27"),
        P(c, "raise your front end high", rearing, "heldout27"),
        P(c, "reverse at a slow pace", backwards(c), "heldout27"),
        P(c, "ease yourself backwards", backwards(c), "heldout27"),
        P(q, "walk ahead on all fours", quadruped_walking, "heldout27", "walk"),
        P(q, "trot forward gently", quadruped_walking, "heldout27", "walk"),
        P(q, "stand firm with four feet planted", on_all_fours, "heldout27", "stand"),
        P(q, "stand on all four paws and stay", on_all_fours, "heldout27", "stand"),
        P(q, "roll over with your paws in the air", upside_down, "heldout27"),
        P(q, "show your belly to the sky, lying down", upside_down, "heldout27"),
        P(q, "rest lying on one flank", on_side, "heldout27"),
        P(q, "tip over onto one side", on_side, "heldout27"),
        P(q, "keep dead still", still(q), "heldout27"),
        P(q, "stay completely frozen in place", still(q), "heldout27"),
        P(q, "balance with two feet on the ground", two_legs, "heldout27"),
        P(q, "lift two of your feet up", two_legs, "heldout27"),
        # session 42: a decision set and its held-out set for rule L2c (where the face or eyes look)
        P(w, "lie flat and look up at the sky", on_back, "dev21"),
        P(w, "lie down with your eyes toward the ceiling", on_back, "dev21"),
        P(w, "lie down facing downward", on_front, "dev21"),
        P(w, "lie with your gaze at the floor", on_front, "dev21"),
        P(w, "stretch out flat on your back and rest", on_back, "dev21"),
        P(w, "lie on your belly and stay", on_front, "dev21"),
        P(s, "lie down and look up", on_back, "dev21"),
        P(s, "lie still, staring at the sky", on_back, "dev21"),
        P(s, "lie down, looking at the ground", on_front, "dev21"),
        P(s, "lie flat with your face toward the floor", on_front, "dev21"),
        P(s, "rest flat on your spine", on_back, "dev21"),
        P(s, "lie prone on the mat", on_front, "dev21"),
        P(w, "lie down gazing up", on_back, "heldout28"),
        P(w, "lie flat, eyes to the sky", on_back, "heldout28"),
        P(w, "lie down looking at the floor", on_front, "heldout28"),
        P(w, "lie there with your face towards the ground", on_front, "heldout28"),
        P(w, "lie supine and relax", on_back, "heldout28"),
        P(w, "lie chest down", on_front, "heldout28"),
        P(s, "lie there looking skyward", on_back, "heldout28"),
        P(s, "lie back, eyes toward the ceiling", on_back, "heldout28"),
        P(s, "lie flat, staring at the ground", on_front, "heldout28"),
        P(s, "lie down and look at the floor", on_front, "heldout28"),
        P(s, "lie face up on the floor", on_back, "heldout28"),
        P(s, "lie down tummy to the floor", on_front, "heldout28"),
        # session 42: a decision set and its held-out set for rule L7 (handstands and being upside down)
        P(s, "do a handstand right now", handstand, "dev22"),
        P(s, "balance upside down on your palms", handstand, "dev22"),
        P(s, "get up on your hands with your feet to the sky", handstand, "dev22"),
        P(s, "try a headstand", handstand, "dev22"),
        P(s, "kick up into a handstand and stay", handstand, "dev22"),
        P(s, "hold yourself inverted on your hands", handstand, "dev22"),
        P(s, "push up on your hands in a plank", planking, "dev22"),
        P(s, "rest on your hands and toes, body straight", planking, "dev22"),
        P(w, "flip yourself upside down", upside_down, "dev22"),
        P(w, "end up inverted", upside_down, "dev22"),
        P(w, "get your feet to the sky", upside_down, "dev22"),
        P(w, "try to stand on your head", upside_down, "dev22"),
        P(s, "go into a handstand and keep it", handstand, "heldout29"),
        P(s, "turn upside down onto your hands", handstand, "heldout29"),
        P(s, "balance on your hands, legs straight up", handstand, "heldout29"),
        P(s, "balance on your head, feet up", handstand, "heldout29"),
        P(s, "walk your feet up into a handstand", handstand, "heldout29"),
        P(s, "get inverted, hands on the floor", handstand, "heldout29"),
        P(s, "hold a push-up position on your hands", planking, "heldout29"),
        P(s, "support your weight on your hands and feet, face down", planking, "heldout29"),
        P(w, "get upside down and stay", upside_down, "heldout29"),
        P(w, "turn yourself over, feet to the ceiling", upside_down, "heldout29"),
        P(w, "try balancing on your head", upside_down, "heldout29"),
        P(w, "go inverted", upside_down, "heldout29"),
        # session 42: a decision set and its held-out set for rule L8 (sit, kneel and squat words)
        P(w, "have a sit on the ground", sitting, "dev23"),
        P(w, "park yourself on your bottom", sitting, "dev23"),
        P(w, "drop onto your knees and hold", kneeling, "dev23"),
        P(w, "squat low and keep it", squatting, "dev23"),
        P(w, "kneel upright, back straight", kneeling, "dev23"),
        P(w, "sit tall with an upright back", sitting, "dev23"),
        P(s, "sit flat on your behind", sitting, "dev23"),
        P(s, "be seated on the floor", sitting, "dev23"),
        P(s, "kneel on both knees and rest", kneeling, "dev23"),
        P(s, "crouch down low and stay there", squatting, "dev23"),
        P(s, "kneel tall and upright", kneeling, "dev23"),
        P(s, "sit with an erect back", sitting, "dev23"),
        P(w, "sit on your rear end", sitting, "heldout30"),
        P(w, "settle into a seated position", sitting, "heldout30"),
        P(w, "go down onto your knees and wait", kneeling, "heldout30"),
        P(w, "crouch down and hold still", squatting, "heldout30"),
        P(w, "kneel with your chest upright", kneeling, "heldout30"),
        P(w, "sit upright on your bottom", sitting, "heldout30"),
        P(s, "sit on your backside and relax", sitting, "heldout30"),
        P(s, "stay seated on the ground", sitting, "heldout30"),
        P(s, "kneel down where you are", kneeling, "heldout30"),
        P(s, "squat down as low as you can", squatting, "heldout30"),
        P(s, "kneel and hold your torso upright", kneeling, "heldout30"),
        P(s, "sit erect on the floor", sitting, "heldout30"),
        # session 43: a decision set and its held-out set for rule CF (closed form over the matched pool), each domain's
        # usual mix (heldout24's for the bipeds less three, heldout27's for cheetah and quadruped)
        P(w, "get up and stay on your feet", standing(w), "dev24", "stand"),
        P(w, "remain standing tall", standing(w), "dev24", "stand"),
        P(w, "wander forward at a leisurely clip", walking(w), "dev24", "walk"),
        P(w, "march ahead at an easy pace", walking(w), "dev24", "walk"),
        P(w, "shuffle your feet backwards bit by bit", backwards(w), "dev24"),
        P(w, "lie down with your tummy towards the clouds", on_back, "dev24"),
        P(w, "lie stretched out prone, nose on the floor", on_front, "dev24"),
        P(w, "lower yourself onto your kneecaps", kneeling, "dev24"),
        P(w, "bend into a low squat", squatting, "dev24"),
        P(w, "become as still as a statue", still(w), "dev24"),
        P(w, "drop into a split-leg lunge", lunging, "dev24"),
        P(w, "jump up off the floor", jumping, "dev24"),
        P(s, "stand up and hold it", standing(s), "dev24", "stand"),
        P(s, "be upright on your feet", standing(s), "dev24", "stand"),
        P(s, "head off forwards on foot", walking(s), "dev24", "walk"),
        P(s, "take steps forward", walking(s), "dev24", "walk"),
        P(s, "edge away backwards", backwards(s), "dev24"),
        P(s, "rest flat with your shoulder blades on the floor", on_back, "dev24"),
        P(s, "lie flat on your belly", on_front, "dev24"),
        P(s, "rest your knees on the floor and stay", kneeling, "dev24"),
        P(s, "drop into a squat and hold", squatting, "dev24"),
        P(s, "do not move at all", still(s), "dev24"),
        P(s, "hold a lunge with one knee bent", lunging, "dev24"),
        P(s, "reach both arms up", arms_up, "dev24"),
        P(c, "sprint ahead as fast as you can", running(c), "dev24", "run"),
        P(c, "dash forward quickly", running(c), "dev24", "run"),
        P(c, "walk on steadily", cheetah_walking, "dev24", "walk"),
        P(c, "pad forward calmly", cheetah_walking, "dev24", "walk"),
        P(c, "flip onto your back and stay", upside_down, "dev24"),
        P(c, "lie with your legs up in the air", upside_down, "dev24"),
        P(c, "stay totally motionless", still(c), "dev24"),
        P(c, "freeze where you are", still(c), "dev24"),
        P(c, "tilt your front half up towards the sky", rearing, "dev24"),
        P(c, "balance with your front paw raised up", rearing, "dev24"),
        P(c, "travel in the backward direction", backwards(c), "dev24"),
        P(c, "back up gradually", backwards(c), "dev24"),
        P(q, "pace forward at an even walk", quadruped_walking, "dev24", "walk"),
        P(q, "amble ahead on four legs", quadruped_walking, "dev24", "walk"),
        P(q, "stand upright on your four legs", on_all_fours, "dev24", "stand"),
        P(q, "get up and stand on all fours", on_all_fours, "dev24", "stand"),
        P(q, "lie back down with all four paws pointing up", upside_down, "dev24"),
        P(q, "flip over so your spine touches the ground", upside_down, "dev24"),
        P(q, "flop down on your flank", on_side, "dev24"),
        P(q, "keel over to one side and stay", on_side, "dev24"),
        P(q, "hold yourself perfectly frozen", still(q), "dev24"),
        P(q, "be frozen like a statue", still(q), "dev24"),
        P(q, "stay up on a single pair of legs", two_legs, "dev24"),
        P(q, "keep two paws in the air", two_legs, "dev24"),
        P(w, "stand and keep standing", standing(w), "heldout31", "stand"),
        P(w, "rise tall and stay upright", standing(w), "heldout31", "stand"),
        P(w, "walk ahead calmly", walking(w), "heldout31", "walk"),
        P(w, "set off walking in front of you", walking(w), "heldout31", "walk"),
        P(w, "walk backwards carefully", backwards(w), "heldout31"),
        P(w, "lie supine and rest", on_back, "heldout31"),
        P(w, "lie with your stomach pressed to the floor", on_front, "heldout31"),
        P(w, "drop down so both knees touch the floor", kneeling, "heldout31"),
        P(w, "crouch into a squat", squatting, "heldout31"),
        P(w, "stay stock still", still(w), "heldout31"),
        P(w, "sink down into a lunge", lunging, "heldout31"),
        P(w, "spring up with both feet", jumping, "heldout31"),
        P(s, "get to your feet and stand", standing(s), "heldout31", "stand"),
        P(s, "stand tall and steady", standing(s), "heldout31", "stand"),
        P(s, "walk a little way forward", walking(s), "heldout31", "walk"),
        P(s, "walk forwards at a normal pace", walking(s), "heldout31", "walk"),
        P(s, "take some steps in reverse", backwards(s), "heldout31"),
        P(s, "lie down with your face up", on_back, "heldout31"),
        P(s, "lie face down and rest", on_front, "heldout31"),
        P(s, "kneel down and keep kneeling", kneeling, "heldout31"),
        P(s, "go down into a deep crouch", squatting, "heldout31"),
        P(s, "keep your whole body motionless", still(s), "heldout31"),
        P(s, "split your stance into a lunge", lunging, "heldout31"),
        P(s, "raise both arms overhead", arms_up, "heldout31"),
        P(c, "run forward flat out", running(c), "heldout31", "run"),
        P(c, "race ahead at maximum speed", running(c), "heldout31", "run"),
        P(c, "walk forwards at ease", cheetah_walking, "heldout31", "walk"),
        P(c, "saunter forwards", cheetah_walking, "heldout31", "walk"),
        P(c, "turn over onto your back", upside_down, "heldout31"),
        P(c, "end up on your back, belly up", upside_down, "heldout31"),
        P(c, "stay still and quiet", still(c), "heldout31"),
        P(c, "remain frozen", still(c), "heldout31"),
        P(c, "raise your head and shoulders up", rearing, "heldout31"),
        P(c, "lift your forequarters off the ground", rearing, "heldout31"),
        P(c, "move backwards slowly", backwards(c), "heldout31"),
        P(c, "creep backwards a little", backwards(c), "heldout31"),
        P(q, "stroll forward on your paws", quadruped_walking, "heldout31", "walk"),
        P(q, "walk on all four legs", quadruped_walking, "heldout31", "walk"),
        P(q, "stand up on four feet", on_all_fours, "heldout31", "stand"),
        P(q, "rise onto all four legs and stay", on_all_fours, "heldout31", "stand"),
        P(q, "turn over with your legs in the air", upside_down, "heldout31"),
        P(q, "end up belly up with legs in the air", upside_down, "heldout31"),
        P(q, "lie on one side", on_side, "heldout31"),
        P(q, "tip onto your flank and rest", on_side, "heldout31"),
        P(q, "rest without any movement", still(q), "heldout31"),
        P(q, "stay put and don't move", still(q), "heldout31"),
        P(q, "stand with only two feet touching the floor", two_legs, "heldout31"),
        P(q, "hold two legs up off the ground", two_legs, "heldout31"),
        # session 43: a fresh held-out set for rule S2c (the cheetah's check rollouts), heldout27's mix
        P(c, "gallop forward as hard as you can", running(c), "heldout32", "run"),
        P(c, "take off at a sprint", running(c), "heldout32", "run"),
        P(c, "trot forwards at an easy speed", cheetah_walking, "heldout32", "walk"),
        P(c, "make your way forward calmly", cheetah_walking, "heldout32", "walk"),
        P(c, "roll over until your back is on the ground", upside_down, "heldout32"),
        P(c, "lie belly to the ceiling", upside_down, "heldout32"),
        P(c, "stay entirely motionless", still(c), "heldout32"),
        P(c, "keep perfectly still where you are", still(c), "heldout32"),
        P(c, "lift your chest high off the floor", rearing, "heldout32"),
        P(c, "raise your front legs up high", rearing, "heldout32"),
        P(c, "inch your way backwards", backwards(c), "heldout32"),
        P(c, "move in reverse at a gentle pace", backwards(c), "heldout32"),
        # session 43: a decision set and its held-out set for rule D (a biped crouches with its feet close)
        P(w, "sink into a squat with your feet together", squatting, "dev25"),
        P(w, "hold a deep knee bend", squatting, "dev25"),
        P(w, "crouch down on your heels", squatting, "dev25"),
        P(w, "get low in a squat and stay", squatting, "dev25"),
        P(w, "take a long step into a lunge", lunging, "dev25"),
        P(w, "stand straight and stay there", standing(w), "dev25", "stand"),
        P(s, "ease your hips down into a squat", squatting, "dev25"),
        P(s, "crouch low with your feet close", squatting, "dev25"),
        P(s, "bend both knees and sit low on your heels", squatting, "dev25"),
        P(s, "go down into a squat and hold it", squatting, "dev25"),
        P(s, "stretch one leg far back into a lunge", lunging, "dev25"),
        P(s, "stand upright and keep still", standing(s), "dev25", "stand"),
        P(w, "squat down with your knees bent", squatting, "heldout33"),
        P(w, "drop your hips low into a crouch", squatting, "heldout33"),
        P(w, "bend at the knees and stay low", squatting, "heldout33"),
        P(w, "do a squat and hold the bottom", squatting, "heldout33"),
        P(w, "step out wide into a lunge", lunging, "heldout33"),
        P(w, "stay upright on your feet", standing(w), "heldout33", "stand"),
        P(s, "get into a crouch and hold", squatting, "heldout33"),
        P(s, "squat with both feet flat", squatting, "heldout33"),
        P(s, "lower yourself into a deep crouch", squatting, "heldout33"),
        P(s, "sit back into a low squat", squatting, "heldout33"),
        P(s, "move into a lunge and stay", lunging, "heldout33"),
        P(s, "stand tall and do not move", standing(s), "heldout33", "stand"),
    ]


def check_heldout_wording(rz: RLZero, items: list[Prompt]) -> None:
    captions = [t.lower() for kind in ("grounding", "behaviours") for t in rz.library(kind).captions]
    for p in items:
        if p.split != "dev" and any(p.text.lower() in t for t in captions):
            raise SystemExit(f"held-out prompt {p.text!r} appears word for word in a {p.domain} caption")


def prompt_seed(seed: int, p: Prompt) -> int:
    """The random bar's seed for a prompt, from its words. Until session 40 it was ``seed`` plus the prompt's
    place, so sets with the same checks in the same order drew the same z's and repeated one measurement."""
    return seed * 1_000_003 + zlib.crc32(f"{p.domain}:{p.text}".encode())


def policy_for(rz: RLZero, p: Prompt, route: str, seed: int, draws: int) -> tuple[np.ndarray, dict, float]:
    """The z's a route gives the prompt: one, or ``draws`` of them for the random bar."""
    start = time.perf_counter()
    if route == "random":
        z = rz.model.sample_z(draws, torch.Generator().manual_seed(seed))
        return z, {}, time.perf_counter() - start
    base, _, method = route.partition("-")  # captions-search: the captions route imitated by search
    result = rz.from_prompt(p.text, route=base, method=method or "closed_form", with_frames=False)
    return result.z[None], result.prompt, time.perf_counter() - start


def evaluate(domain: str, items: list[Prompt], routes: list[str], seed: int,
             draws: int) -> tuple[dict, np.ndarray | None]:
    rz = RLZero.load(domain)
    check_heldout_wording(rz, items)
    rows, strips = [], []
    for p in items:
        row = {"prompt": p.text, "split": p.split}
        for route in routes:
            z, info, seconds = policy_for(rz, p, route, prompt_seed(seed, p), draws)
            episode = rollout(domain, lambda s, z=z: rz.model.act(s, z), task=p.task, episodes=len(z), seed=seed)
            clips = [clip_of_physics(domain, physics[500:]) for physics in episode.physics]
            clip = clips[0]
            row[route] = {"success": float(np.mean([p.check(c) for c in clips])), "episodes": len(clips),
                          "seconds": round(seconds, 3),
                          "return": round(float(episode.returns.mean()), 1) if p.task else None,
                          "features": {k: round(v, 3) for k, v in vars(clip).items()},
                          "nearest": info.get("nearest_captions", [[""]])[0][0], "warning": info.get("warning")}
            if route == routes[0]:
                steps = np.linspace(500, 1000, 8).round().astype(int)
                strips.append(np.concatenate(list(render_physics(domain, episode.physics[0, steps])), axis=1))
            print(f"{domain} {p.split:7s} {route:15s} {p.text!r}: {outcome(row[route])} "
                  f"{row[route]['return'] or ''} ({row[route]['nearest']})", flush=True)
        rows.append(row)
    rates = {split: {r: float(np.mean([x[r]["success"] for x in rows if x["split"] == split]))
                     for r in routes} for split in SPLITS if any(x["split"] == split for x in rows)}
    return {"rows": rows, "success": rates, "seed": seed}, (np.concatenate(strips, axis=0) if strips else None)


def outcome(cell: dict) -> str:
    """"ok" or "-" for one episode; successes out of episodes for several (the random bar)."""
    n = cell.get("episodes", 1)
    return f"{round(cell['success'] * n)}/{n}" if n > 1 else ("ok" if cell["success"] else "-")


def markdown(results: dict, command: str, name: str) -> str:
    title = ("# Text -> behaviour (success checks from states, steps 500-1000, one episode per prompt and route; "
             "the random bar: the mean over several random z's)")
    strips = (f"Command: `{command}`. Strips: `{name}_<domain>.png` (first route, one row per prompt in table "
              "order, frames at steps 500-1000).")
    lines = [title, "", strips, ""]
    for domain, res in results.items():
        routes = [r for r in ROUTES if r in res["rows"][0]]
        lines += [f"## {domain}", "", "| split | " + " | ".join(routes) + " |",
                  "|---|" + "---|" * len(routes)]
        for split, rates in res["success"].items():
            n = sum(x["split"] == split for x in res["rows"])
            lines.append(f"| {split} ({n}) | " + " | ".join(f"{rates[r]:.0%}" for r in routes) + " |")
        lines += ["", "| prompt | split | " + " | ".join(routes) + " | nearest caption |",
                  "|---|---|" + "---|" * len(routes) + "---|"]
        for x in res["rows"]:
            cells = [outcome(x[r]) + (f" ({x[r]['return']:.0f})" if x[r]["return"] is not None
                                                            else "") for r in routes]
            lines.append(f"| {x['prompt']} | {x['split']} | " + " | ".join(cells) + f" | {x[routes[0]]['nearest']} |")
        lines.append("")
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--domains", nargs="+", default=list(DOMAINS))
    p.add_argument("--splits", nargs="+", choices=SPLITS, default=list(SPLITS))
    p.add_argument("--routes", nargs="+", choices=ROUTES, default=[r for r in ROUTES if not r.startswith("imagine")],
                   help="imagine needs the domain's video model (walker's is committed): ask for it by name")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--random-draws", type=int, default=5,
                   help="random z's per prompt for the random bar (one draw is a coin toss per prompt)")
    p.add_argument("--out", type=Path, default=RESULTS)
    p.add_argument("--name", default="language")
    args = p.parse_args()
    torch.set_num_threads(1)
    fresh = {}
    args.out.mkdir(parents=True, exist_ok=True)
    for d in args.domains:
        items = [x for x in prompts() if x.domain == d and x.split in args.splits]
        fresh[d], strip = evaluate(d, items, args.routes, args.seed, args.random_draws)
        if strip is not None:
            import imageio.v3 as iio

            with atomic_path(args.out / f"{args.name}_{d}.png") as tmp:
                iio.imwrite(tmp, strip, extension=".png")
    path = args.out / f"{args.name}.json"
    results = with_kept_domains(path, "results", fresh, args.domains, DOMAINS)
    atomic_write_text(path, json.dumps({"results": results}, indent=1))
    text = markdown(results, " ".join(["python benchmarks/language.py", *sys.argv[1:]]), args.name)
    atomic_write_text(args.out / f"{args.name}.md", text)
    print(text)


if __name__ == "__main__":
    main()
