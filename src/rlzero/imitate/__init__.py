"""The *imitate* step: a z from projected states, and the policy pi_z it selects.

RLZero's closed form matches the state distribution of the projected states: z = normalise(mean B(s)).
The Theorem 1 variant learns nu = log(rho_E / rho) with a small classifier and uses z = E_rho[nu B].

The closed form is the default, as in the paper. On clips of the models' own reward-inference behaviour,
snapped to the grounding set's nearest states (benchmarks/results/video_to_behaviour.md, 9 tasks over the
four domains, 5 episodes each, MuJoCo 4.1.0; measured before the state encoder's predictions themselves
became what is imitated, see :mod:`rlzero.project.state_index`), the mean fraction of reward inference's return was
0.615 for the closed form, 0.562 for the discriminator, 0.543 for ``search`` (:mod:`rlzero.imitate.search`)
and 0.542 for ``tracking`` (:mod:`rlzero.imitate.tracking`, a z per phase of the clip); on the held-out
rerun 0.606, 0.635, 0.719 and 0.512 (video_to_behaviour_heldout.md). The rule, fixed before the numbers:
the highest mean on the first run (the cheaper method on a tie), and tracking only with a lead of 0.05.
Per task the picture differs, which is why all four stay one argument away: tracking follows a gait
(walker walk 1.12, cheetah walk 0.40 against the closed form's 0.92 and 0.17), the discriminator settled
quadruped stand (0.92 against 0.54), neither held on every held-out clip.

One projector earns more with another method: the stickman's state encoder with ``kernel``
(:mod:`rlzero.imitate.kernel`), 0.94 of reward inference over stand and walk against the closed form's
0.56 (stand 1.45 against 0.61; benchmarks/results/video_to_behaviour_kernel.md), while on the other
three domains the kernel lost (walker 0.88 against 1.13, cheetah 0.00 against 0.43, quadruped 0.31
against 0.97). The rule, fixed before that run (a diagnostic on the same clips had been seen): a domain
takes the kernel where it leads by 0.05 on the development clips. Held out, the stickman's lead held
(0.77 against 0.48; at dm_control's default quality 0.69 against 0.55), and its ground-truth stand clip
earned 1.05 against 0.61. On a person's video (the pose projector) it lost, so the closed form stays
there.

The cheetah's state encoder earns more with ``matching`` (:mod:`rlzero.imitate.matching`, FB-IL's distribution
matching through F; session 19). Over the development clips (seeds 1000 and 2000) its mean fraction was 0.455
against the closed form's 0.245 (walk 0.09 / 1.10 against 0.83 / 0.09), while it lost on walker (0.845 against
0.862), quadruped (0.55 against 0.68) and the stickman (0.49 against the kernel's 0.91); the rule, fixed before
any return of it, was the kernel's: a lead of 0.05 on the development clips. Held out (seed 3000) the cheetah's
walk earned 0.94 against 0.10 (1.02 at dm_control's default quality at 256 px, 0.97 through H.264), its run
0.07 against 0.04; the ground-truth walk clip 0.94 against 0.11 (benchmarks/results/
video_to_behaviour_matching*.md, ground_truth.md). A second rule, written before its runs, asked where the
occupancy should start: at the clip's states, at the environment's resets, or both. The quadruped took
matching from both (dev 0.78 against the closed form's 0.68; held out 0.51 against 0.37; its ground-truth
stand 0.58 against 0.30, walk 0.81 against 0.92); no other domain changed. ``default_method`` says which
method applies, ``MatchingConfig.measured`` where matching starts.

Session 20 replaced the quadruped's state encoder (trained on segments drawn evenly over state clusters) and
decided its method again on fresh clips (seeds 5000, 7000, 9000), since 4 development cells had proved too
few to tell these settings apart: with the new encoder the closed form led, 0.81 against the old default's
0.72 (matching 0.79); on fresh held-out clips 0.67 against 0.45. So the quadruped is back on the closed form.

Session 30 decided every domain's method again on ten clips per task instead of one (benchmarks/clip_spread.py,
clip_spread*.md: dm_control's default rendering at 256 px, 5 episodes per clip), since one clip's fraction had
ranged over 0.39-1.48 on the quadruped. The rule, written before any method but the defaults had been seen on those
clips: the highest mean over a domain's tasks replaces its default if it leads by 0.05, loses no task by more than
0.10 and answers within 1 s, and then does not lose on fresh clips. The walker moved to ``matching``: 0.862 against
the closed form's 0.788 (stand 1.07 / 0.96, walk 0.71 / 0.70, run 0.80 / 0.71), held out 0.858 against 0.762. The
other three kept theirs, which were already the highest (cheetah matching 0.55, quadruped closed form 0.80,
stickman kernel 0.84).

Session 32 added the ``repertoire`` (:mod:`rlzero.imitate.repertoire`): z is looked up, not computed, as the
reward-free z whose observed rollouts are described most like the clip's states. The rule, written before any
rendered clip's number (dm_control's own 240x320 render through an mp4, ten clips per task): a domain takes it where
it leads the default by 0.05 over its tasks, loses no task by more than 0.10 and answers within 1 s, and then does not
lose on fresh clips. The stickman took it: 1.20 / 0.81 on stand / walk against the kernel's 1.26 / 0.53, held out
1.15 / 0.84 against 1.19 / 0.52, in 0.1 s. Elsewhere it lost (walker 0.89 against matching's 0.92, cheetah 0.33
against 0.58, quadruped 0.39 against the closed form's 0.76): the state encoder's errors move a clip's description
as far as the distance between behaviours, and the table holds few good walkers.

Session 34 added the ``profile`` (:mod:`rlzero.imitate.profile`): reward inference on the reward "be where the clip
is, within its own spread per dimension". From true states it is the best walk imitation here (walker walk 0.89
against the closed form's 0.72); from the state encoder's predictions it lost in all four domains (walker 0.74 /
0.49 / 0.60 against matching's 1.05 / 0.83 / 0.87), since the encoder halves forward speed. No default changed.

Session 35 moved the cheetah to the ``repertoire``, with three changes that let it see speed: a state encoder that
also trained on the repertoire's 50 least-covered sustained motions (``rlzero ground --coverage 50``), rows described
over 1000-step rollouts (300 steps overstated what a row sustains), and ``retrieval="balanced"`` (the motion's terms
weigh as much as posture and spread together). On dm_control 240x320 mp4 clips it earned run / walk 1.63 / 0.71
against matching's 0.38 / 0.78 (dev), and 1.66 / 0.81 against 0.29 / 0.70 on fresh clips, in 0.1-0.3 s.

Imagined clips are imitated in closed form too (``IMAGINED_METHOD``): on held-out walker expert clips
(benchmarks/results/imagine_chain_walker.md, measured with the earlier frame index), the imagined clip
earned 497 / 238 on stand / walk in closed form against 413 / 99 with the discriminator.
"""

from __future__ import annotations

from ..lazy import lazy_attributes

METHODS = ("closed_form", "discriminator", "kernel", "matching", "profile", "repertoire", "search", "tracking")
DEFAULT_METHOD = "closed_form"
IMAGINED_METHOD = "closed_form"
#: (domain, projector) pairs whose measured best method is not the default (see the module docstring)
MEASURED_METHODS = {("stickman", "state-cnn"): "repertoire", ("cheetah", "state-cnn"): "repertoire",
                    ("walker", "state-cnn"): "matching"}


def default_method(domain: str, projector: str) -> str:
    """The method a video is imitated with when none is named: the measured best for this projector."""
    return MEASURED_METHODS.get((domain, projector), DEFAULT_METHOD)


_POLICY = {name: "policy" for name in ("Policy", "TrackingPolicy", "infer_z", "tracking_policy")}
__all__ = ["DEFAULT_METHOD", "IMAGINED_METHOD", "MEASURED_METHODS", "METHODS", "default_method", *_POLICY]
# The policy half needs torch and the simulator; the method names above do not.
__getattr__ = lazy_attributes(__name__, _POLICY)
