"""Captions of the agent's own clips, decided from its states: the paired text a video-language model
would otherwise have to supply.

A clip (:class:`rlzero.language.features.Clip`) gets at most one *posture* (standing, lying on its back,
...), at most one *motion* (still, walking forwards, flipping, ...) and any *extras* (arms raised, legs
wide apart, ...). Each label has several phrasings, and posture and motion are also joined into one
sentence, so a prompt worded either way finds it. The whole vocabulary is :data:`PHRASES`; a label is
only ever given by the rules below, which read nothing but the clip's numbers.
"""

from __future__ import annotations

from .features import BODIES, Clip

#: label -> its phrasings. ``{body}`` is the domain's noun ("the walker").
PHRASES: dict[str, tuple[str, ...]] = {
    # postures
    "standing": ("standing upright", "stand up", "standing tall on its feet", "{body} stands up straight"),
    "one_leg": ("standing on one leg", "balance on one foot", "{body} balances on a single leg"),
    "crouching": ("crouching low", "squat down", "knees bent in a low crouch"),
    "bent_over": ("bending over", "leaning far over with the feet on the ground", "bent at the waist"),
    "kneeling": ("kneeling", "kneel on the ground", "down on its knees"),
    "sitting": ("sitting on the ground", "sit down", "{body} sits on the floor"),
    "lying_back": ("lying on its back", "lie down on your back", "flat on its back facing up"),
    "lying_front": ("lying face down", "lie on your front", "flat on its belly facing the ground"),
    "lying": ("lying on the ground", "lie down", "{body} lies flat on the floor"),
    "lying_side": ("lying on its side", "lie on your side", "tipped over on its side"),
    "upside_down": ("upside down", "turned upside down", "{body} is inverted with its feet up"),
    "on_back_upside_down": ("upside down on its back", "legs in the air, back on the ground",
                            "flipped over on its back"),
    "plank": ("holding a plank", "in a plank position on hands and feet",
              "body straight, face down, on hands and toes"),
    "rearing": ("standing up on its back legs", "reared up on the hind legs", "front raised high, on its back feet"),
    "nose_down": ("nose down on its front legs", "tipped forward onto the front legs", "head down, hind end raised"),
    "two_legs": ("balancing on two legs", "standing on only two feet", "two legs on the ground, two in the air"),
    "three_legs": ("standing on three legs", "one leg lifted, three on the ground", "on three feet"),
    # motions
    "still": ("staying still", "not moving", "hold still", "motionless"),
    "fidget": ("moving its limbs in place", "wriggling without going anywhere", "kicking its legs in place"),
    "slow_forward": ("moving slowly forwards", "inching forward", "creeping ahead slowly"),
    "slow_backward": ("moving slowly backwards", "inching backward", "creeping back slowly"),
    "walk_forward": ("walking forwards", "walk", "{body} walks ahead at a steady pace", "stepping forward"),
    "walk_backward": ("walking backwards", "walk backward", "{body} steps back"),
    "run_forward": ("running forwards fast", "run", "{body} sprints ahead", "running at high speed"),
    "run_backward": ("running backwards fast", "run backward", "{body} races backwards"),
    "crawl_forward": ("crawling forwards along the ground", "crawl", "dragging itself forward on the floor"),
    "crawl_backward": ("crawling backwards along the ground", "crawl backward", "sliding back on the floor"),
    "hopping": ("hopping", "jumping up and down", "jump", "bouncing off the ground"),
    "flip_forward": ("flipping forwards", "front flip", "somersault forwards", "rolling over head first"),
    "flip_backward": ("flipping backwards", "backflip", "somersault backwards", "rolling over backwards"),
    "rolling": ("rolling over", "turning over and over on the ground", "tumbling"),
    # extras
    "arms_up": ("both arms raised above the head", "raise your arms", "hands up in the air"),
    "arm_up": ("one arm raised", "raise a hand", "one hand up above the head"),
    "hands_on_ground": ("hands on the ground", "leaning on its hands", "palms on the floor"),
    "legs_apart": ("legs wide apart", "feet spread far apart", "doing the splits"),
    "lunge": ("in a lunge", "do lunges", "one foot forward, knees bent, body low"),
    "leg_up": ("one leg raised high", "lift a leg", "kicking one leg up"),
    "airborne": ("in the air", "off the ground", "all limbs off the floor"),
}

#: torso height (share of the built height) above which an upright biped stands rather than crouches:
#: walker's stand task counts 1.2 m of its 1.3 (0.92), stickman's 1.15 of 1.25 (0.92)
STANDING_HEIGHT = 0.85
CROUCH_FEET = 0.5  # a biped's feet closer than this (/ standing height) in a crouch; wider, it is a lunge or a split

NOUNS = {"walker": "the walker", "stickman": "the stickman", "cheetah": "the cheetah", "quadruped": "the quadruped"}


def posture(domain: str, c: Clip) -> str | None:
    """The body's posture over the clip, or None where it changes too much to name."""
    if domain == "cheetah":
        if c.up < -0.5:
            return "on_back_upside_down"
        if c.front > 0.6 and c.front_feet_down < 0.2:
            return "rearing"
        if c.front < -0.6:
            return "nose_down"
        if c.up > 0.8 and c.height > 0.7 and c.feet_down >= 1:
            return "standing"
        if c.up > 0.6 and c.trunk_down > 0.5:
            return "lying"
        return None
    if domain == "quadruped":
        if c.up < -0.5:
            return "on_back_upside_down"
        if abs(c.up) <= 0.5 and c.trunk_down > 0.5:
            return "lying_side"
        if c.up > 0.7 and c.trunk_down > 0.5:
            return "lying"
        if c.up > 0.7 and 1.5 <= c.feet_down < 2.5:
            return "two_legs"
        if c.up > 0.7 and 2.5 <= c.feet_down < 3.5:
            return "three_legs"
        if c.up > 0.7 and c.height > 0.75:
            return "standing"
        if c.up > 0.7:
            return "crouching"
        return None
    # the planar bipeds: walker and stickman
    low = c.height < 0.3 or c.trunk_down > 0.5
    if domain == "stickman" and c.front < -0.5 and c.trunk_down < 0.2 and c.hands_down >= 1.5 and c.feet_down >= 1:
        return "plank"
    if c.up < -0.5 and c.height > 0.35:
        return "upside_down"
    if c.up > 0.5 and c.trunk_down > 0.5:
        return "sitting"
    if low:
        if c.front > 0.5:
            return "lying_back"
        if c.front < -0.5:
            return "lying_front"
        return "lying"
    if c.up > 0.5 and c.legs_down > 0.5:
        return "kneeling"
    if c.up > 0.8 and c.height > 0.7 and c.one_foot > 0.6:
        return "one_leg"
    if c.up > 0.8 and c.height > STANDING_HEIGHT:
        return "standing"
    if _low_upright(c):
        return "crouching" if c.feet_apart < CROUCH_FEET else None  # feet wider: a lunge or a split (:func:`extras`)
    if 0 < c.up <= 0.5 and c.height > 0.4 and c.feet_down >= 1:
        return "bent_over"
    return None


def _low_upright(c: Clip) -> bool:
    """A biped below standing height, torso up, on its feet: a crouch, or a lunge where the feet are wide."""
    return c.up > 0.5 and c.height > 0.4 and c.feet_down >= 1


def motion(domain: str, c: Clip, lying: bool) -> str | None:
    """What the body does over the clip: flips first, then travel by speed, then stillness."""
    body = BODIES[domain]
    if body.planar and abs(c.turns) >= 0.75:
        # rooty grows when the body pitches forwards (head towards +x) for every planar domain here
        forwards = c.turns > 0 if domain != "cheetah" else c.turns < 0
        return "rolling" if lying else ("flip_forward" if forwards else "flip_backward")
    speed = abs(c.speed)
    way = "forward" if c.speed > 0 else "backward"
    if c.airborne > 0.3 and not lying:
        return "hopping"
    if speed >= body.run_speed and not lying:
        return f"run_{way}"
    if speed >= 0.4 * body.walk_speed:
        return f"crawl_{way}" if lying else f"walk_{way}"
    if speed >= 0.15 * body.walk_speed:
        return f"slow_{way}"
    if c.activity < 0.5:
        return "still"
    if c.activity > 3.0:
        return "fidget"
    return None


def extras(domain: str, c: Clip, pose: str | None) -> list[str]:
    out = []
    if BODIES[domain].hands:
        if c.hands_up >= 1.5:
            out.append("arms_up")
        elif c.hands_up >= 0.7:
            out.append("arm_up")
        if c.hands_down >= 0.7 and pose not in ("plank",):
            out.append("hands_on_ground")
    if domain in ("walker", "stickman"):
        low_and_wide = pose is None and _low_upright(c)
        if c.feet_apart > 0.6 and (pose in ("crouching", "kneeling", "bent_over") or low_and_wide) and c.up > 0.5:
            out.append("lunge")
        elif c.feet_apart > 0.8 and (pose is None or pose in ("sitting", "crouching", "lying_back", "lying_front")):
            out.append("legs_apart")
        if pose in ("standing", "one_leg", "lying_back") and c.one_foot > 0.3:
            out.append("leg_up")
    if c.airborne > 0.5:
        out.append("airborne")
    return out


def labels(domain: str, c: Clip) -> list[str]:
    """The clip's labels: posture, then motion, then extras (each optional)."""
    pose = posture(domain, c)
    lying = pose in ("lying", "lying_back", "lying_front", "lying_side", "on_back_upside_down", "sitting")
    move = motion(domain, c, lying)
    return [x for x in (pose, move) if x] + extras(domain, c, pose)


#: motions that take the body somewhere: a clip doing one is not captioned with its posture alone
TRAVELS = frozenset({"slow_forward", "slow_backward", "walk_forward", "walk_backward", "run_forward", "run_backward",
                     "crawl_forward", "crawl_backward", "hopping", "flip_forward", "flip_backward", "rolling"})


_BIPED_POSTURES = ("standing", "one_leg", "crouching", "bent_over", "kneeling", "sitting", "lying_back", "lying_front",
                   "lying", "upside_down")
_POSTURES = {"walker": _BIPED_POSTURES, "stickman": _BIPED_POSTURES + ("plank",),
             "cheetah": ("on_back_upside_down", "rearing", "nose_down", "standing", "lying"),
             "quadruped": ("on_back_upside_down", "lying_side", "lying", "two_legs", "three_legs", "standing",
                           "crouching")}
_FLIPS = ("flip_forward", "flip_backward", "rolling")


def vocabulary(domain: str) -> tuple[str, ...]:
    """Every label the rules above can give a clip of ``domain`` (a walker has no hands to raise, a quadruped
    does not pitch over): what a prompt can find in that domain at best."""
    body = BODIES[domain]
    motions = [m for m in PHRASES if m in TRAVELS or m in ("still", "fidget")]
    extras = (("arms_up", "arm_up", "hands_on_ground") if body.hands else ()) + \
        (("lunge", "legs_apart", "leg_up") if domain in ("walker", "stickman") else ()) + ("airborne",)
    return _POSTURES[domain] + tuple(m for m in motions if body.planar or m not in _FLIPS) + extras


def captions(domain: str, c: Clip) -> list[str]:
    """Every phrasing of every label, and posture-motion sentences, for one clip. A travelling clip's posture
    is named only beside its motion ("standing upright, walking forwards"): alone, "stand up" would tie a
    walker striding upright with one standing still, and a stand prompt would replay either."""
    noun = NOUNS[domain]
    tags = labels(domain, c)
    pose = posture(domain, c)
    travels = any(t in TRAVELS for t in tags)
    out = [p.format(body=noun) for t in tags if not (travels and t == pose) for p in PHRASES[t]]
    rest = [t for t in tags if t != pose]
    if pose and rest:
        for first in PHRASES[pose][:2]:
            for second in PHRASES[rest[0]][:2]:
                out.append(f"{first}, {second}".format(body=noun))
        out.append(f"{noun} is {PHRASES[pose][0]} and {PHRASES[rest[0]][0]}".format(body=noun))
    return list(dict.fromkeys(out))
