"""What the thesis found, to set beside our numbers (5.1, 5.2, 5.3, appendix F).

RQ1 (5.2) gives a verdict per room and state source: ground truth solves all three rooms, set 1 only the
small square, set 2 the small square and the L-shape, sets 3 and 4 all three. It gives numbers of target
hits in the last 100 episodes only for the large square: the set-3 encoder reaches target 1 (our env.target=0)
98 times (5.3.1, fig. 5.22a) and target 2 (env.target=1) 56 times (5.3.1, fig. 5.22b; 5.4.1). The
ground-truth baseline, which solves all three rooms, is section 5.1.

RQ2 (5.3, 5.4, 5.5) gives numbers for the recurrent encoder (fig. 4.8) beside the non-recurrent one: 72 and
50 hits for the large square's two targets; 50 in the one-colour L-shape, where the thesis's late-fusion
encoder reached it 2 times and its early-fusion encoder 51 (5.5.3, fig. 5.37); no policy in the large square
with cones. With the visual feature near target 2 the non-recurrent encoder reached it 80 times (5.4.1), and
in the square with an obstacle it learned to reach the target reliably (5.4.2).
"""

from __future__ import annotations

from dataclasses import dataclass

RQ1_ROOMS = ("small_square", "l_shape", "large_square")
SOLVED: dict[str, set[str]] = {"gt": set(RQ1_ROOMS), "set1": {"small_square"},
                               "set2": {"small_square", "l_shape"}, "set3": set(RQ1_ROOMS),
                               "set4": set(RQ1_ROOMS)}
# (room, env.target, state source) -> hits in the last 100 episodes the thesis reports
HITS: dict[tuple[str, int, str], int] = {("large_square", 0, "set3"): 98, ("large_square", 1, "set3"): 56}
# RQ2 (5.3-5.5): (room, env.target) -> (solved or None, hits or None, source), for the recurrent encoder, and
# for the non-recurrent set-3 encoder by its fusion (its RQ1 rooms above)
RECURRENT: dict[tuple[str, int], tuple[bool | None, int | None, str]] = {
    ("large_square", 0): (None, 72, "5.3.1, fig. 5.22a"), ("large_square", 1): (None, 50, "5.3.1, fig. 5.22b"),
    ("l_shape_one_color", 0): (None, 50, "5.3.2, fig. 5.24"),
    ("large_square_cones", 0): (False, None, "5.3.3, 6"),
}
NON_RECURRENT: dict[tuple[str, int, str], tuple[bool | None, int | None, str]] = {
    ("l_shape_one_color", 0, "late_fusion"): (None, 2, "5.3.2, fig. 5.24"),
    ("l_shape_one_color", 0, "early_fusion"): (None, 51, "5.5.3, fig. 5.37"),
    ("large_square_feature", 1, ""): (None, 80, "5.4.1, fig. 5.28"),
    ("square_obstacle", 0, ""): (True, None, "5.4.2, fig. 5.29"),
}


@dataclass(frozen=True)
class ThesisResult:
    solved: bool | None  # None: the thesis ran no such experiment
    hits: int | None  # target hits in the last 100 episodes, where the thesis gives the number
    source: str


def thesis_result(env: str, target: int, state: str, encoder: str = "") -> ThesisResult:
    """The thesis's verdict (and number, where it gives one) for a room, target and state source: the RQ1
    rooms' prior sets and ground truth, and RQ2's recurrent and non-recurrent set-3 encoders."""
    if "recurrent" in encoder:
        return ThesisResult(*RECURRENT[(env, target)]) if (env, target) in RECURRENT else ThesisResult(None, None, "")
    if state == "set3":
        fusion = next((f for f in ("late_fusion", "early_fusion") if f in encoder), "")
        for key in ((env, target, fusion), (env, target, "")):
            if key in NON_RECURRENT:
                return ThesisResult(*NON_RECURRENT[key])
    if env not in RQ1_ROOMS or state not in SOLVED:
        return ThesisResult(None, None, "")
    hits = HITS.get((env, target, state))
    if target != 0:  # RQ1's verdicts are for target 1; target 2 has a number alone (one run in three solved it)
        return ThesisResult(None, hits, "5.3.1, fig. 5.22b; 5.4.1") if hits is not None else \
            ThesisResult(None, None, "")
    if state == "gt":  # the ground-truth baseline is section 5.1's
        return ThesisResult(env in SOLVED[state], None, "5.1")
    return ThesisResult(env in SOLVED[state], hits, "5.2; 5.3.1, fig. 5.22a" if hits is not None else "5.2")


# The gym tasks from pixels (5.4.3): what the thesis says it found, per task and state source (it ran set 3).
TASK_FINDINGS: dict[tuple[str, str], str] = {
    ("pendulum", "gt"): "converges after episode 40 at about -144 mean episode reward (5.4.3)",
    ("pendulum", "set3"): "states on a circle; on [s, s - s_prev] balances in most episodes after episode 90 "
                          "(5.4.3, fig. 5.30)",
    ("lunar_lander", "set3"): "one cluster of states per episode's landscape; no policy learned (5.4.3, fig. 5.31)",
}


def task_finding(env: str, state: str) -> str:
    """The thesis's finding for a gym task and state source, or "-" where it reports none."""
    return TASK_FINDINGS.get((env, state), "-")
