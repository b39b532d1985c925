"""Partners for the priors' pairs (thesis 4.2.2, algorithms 3 and 4), vectorised over the batch.

For each sample of a batch one partner is searched in the SRL memory: the memory is scanned in splits
(about 1000 samples) starting at a random place per sample; in the first split holding samples that
satisfy the condition, one of them is picked at random. Continuous priors have no condition: their
partner is a random sample (the thesis's "2x batch split in two").

Samples that end an episode have no o_{t+1}: they are never anchors nor partners. For a recurrent encoder
the first L-1 samples of every episode are left out as well: they are context only (4.2.3).

How the scan is computed: its results are those of scanning split by split, bit for bit, random stream
included, but the splits are not materialised. A grid over the condition's own values (actions, or reward
variations), cells a tolerance wide, lists per anchor only the samples of its split in neighbouring cells,
and the condition is evaluated on those few (``_window_entries``). A loose condition (reward variations:
about one sample in seven matches) is tested on the whole first split instead, as ranks of the sorted values
against each anchor's interval (``_dense_first_split``). The few anchors with nothing in their first split
look at the whole memory at once, which tells their first split with a match. The scan's random keys, one
float32 per sample of every split scanned, are drawn only where a kept sample needs one: numpy's PCG64
stream is computed at those places and the generator advanced past the rest (``_draw``). That reads the
generator's private state; ``fast=False`` draws every key with numpy's own ``Generator.random`` instead, to the
same bits (tests/test_fast_paths.py holds them equal), and the fast path refuses to run where numpy's PCG64 no
longer gives the stream it computes.
"""

from __future__ import annotations

import functools
import itertools
import sys
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from srlcli.data.episodes import steps_in_episode
from srlcli.schema import REWARD_VARIATIONS  # the two readings of Delta r_t (PairMemory.from_arrays)

# Condition name -> what a partner t2 of anchor t1 must satisfy.
CONDITIONS = {
    "none": "any sample",
    "action": "||a_t1 - a_t2|| < eps (eqs. 3.8, 3.10)",
    "action_reward": "||a_t1 - a_t2|| < eps and |r_t1+1 - r_t2+1| > mu (eq. 3.9)",
    "reward_variation": "|Delta r_t1 - Delta r_t2| < kappa (eqs. 3.5, 3.6)",
}


@dataclass
class PairMemory:
    """What pair conditions look at, for every sample of a dataset."""

    action: np.ndarray  # [N, 2]
    reward: np.ndarray  # [N] r_{t+1}
    reward_variation: np.ndarray  # [N] Delta r of each sample, 0 where undefined (episode ends)
    candidates: np.ndarray  # [M] indices with an o_{t+1} (and the context): the possible anchors and partners
    # Structures the search builds once per memory (per-candidate columns, grids): the arrays above are fixed.
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @classmethod
    def from_arrays(cls, action: np.ndarray, reward: np.ndarray, episode_end: np.ndarray,
                    context: int = 0, reward_variation: str = "next") -> PairMemory:
        """Builds the memory. Stored rewards are r_{t+1}. The reward variation Delta r_t of sample t is, with
        ``reward_variation``:

        - ``next``: reward[t+1] - reward[t] = r_{t+2} - r_{t+1}, as algorithm 4 writes r_{S+1} - r_S over memory
          entries (the next transition's change: the step before a collision carries the terminal jump);
          undefined (0) where sample t ends its episode;
        - ``eq3_5``: reward[t] - reward[t-1] = r_{t+1} - r_t, as eq. 3.5 defines it beside Delta s_t = s_{t+1} -
          s_t; undefined (0) at the first sample of an episode;
        - ``algorithm4``: |reward[t+1] - reward[t]|, algorithm 4 as printed (Delta r = ||r_{S+1} - r_S||): ``next``
          with its norm, so a rise and a fall of the same size count as the same variation.

        Candidates need ``context`` earlier samples in their episode (L - 1 for sequences of length L)."""
        if reward_variation not in REWARD_VARIATIONS:
            raise ValueError(f"reward_variation must be one of {', '.join(REWARD_VARIATIONS)}, "
                             f"got {reward_variation!r}")
        reward = reward.astype(np.float32)
        end = episode_end.astype(bool)  # a copy
        end[-1] = True  # whatever the flag says, the memory holds no o_{t+1} for its last sample
        variation = np.zeros_like(reward)
        if reward_variation in ("next", "algorithm4"):
            variation[:-1] = reward[1:] - reward[:-1]
            variation[end] = 0.0
            if reward_variation == "algorithm4":
                variation = np.abs(variation)
        else:
            variation[1:] = reward[1:] - reward[:-1]
            variation[np.r_[True, end[:-1]]] = 0.0  # first samples: r_t is before the episode
        usable = ~end & (steps_in_episode(end) >= context) if context else ~end
        return cls(action.astype(np.float32), reward, variation, np.flatnonzero(usable))


# -- the conditions -----------------------------------------------------------------------------------------------
#
# Each is evaluated exactly as the plain scan writes it (float32 values, Python-float tolerances), on whichever
# (candidate, anchor) pairs the search looks at, so every pair gets the same verdict as in the scan.


def _action_close(x: dict, y: dict, eps: float) -> np.ndarray:
    return (x["v"] - y["v"]) ** 2 + (x["w"] - y["w"]) ** 2 < eps * eps


def _reward_apart(x: dict, y: dict, mu: float) -> np.ndarray:
    return np.abs(x["r"] - y["r"]) > mu


def _variation_close(x: dict, y: dict, kappa: float) -> np.ndarray:
    return np.abs(x["dr"] - y["dr"]) < kappa


@dataclass(frozen=True)
class _Test:
    """A condition as the scan applies it: ``entries(x, y)`` -> (kept [..], hit [..]) for candidate values ``x``
    and anchor values ``y``; an anchor is found in the first split holding a hit, and picks among the kept
    entries of that split (the same for algorithm 4; algorithm 3 keeps C1 and is found by C2).

    ``interval``, for a condition on one value: (rising(x, y), falling(x, y)) whose conjunction is ``kept``,
    the first false then true and the second true then false as x grows: the kept values are an interval."""

    fields: tuple[str, ...]  # the per-sample values it reads
    grid: tuple[str, ...]  # those it bounds: kept pairs differ by less than ``tolerance`` in each
    tolerance: float
    entries: Callable[[dict, dict], tuple[np.ndarray, np.ndarray]]
    interval: tuple[Callable, Callable] | None = None


def _test(condition: str, eps: float, kappa: float, mu: float) -> _Test:
    if condition == "reward_variation":
        close = functools.partial(_variation_close, kappa=kappa)
        # |d| < kappa, d = x - y rounded to float32 (which keeps d monotone in x): -kappa < d < kappa.
        interval = (lambda x, y: x - y > -kappa, lambda x, y: x - y < kappa)
        return _Test(("dr",), ("dr",), kappa, lambda x, y: (close(x, y),) * 2, interval)
    if condition == "action":
        close = functools.partial(_action_close, eps=eps)
        return _Test(("v", "w"), ("v", "w"), abs(eps), lambda x, y: (close(x, y),) * 2)
    if condition == "action_reward":
        return _Test(("v", "w", "r"), ("v", "w"), abs(eps),
                     lambda x, y: (_action_close(x, y, eps) & _reward_apart(x, y, mu),) * 2)
    if condition == "algorithm_3":  # kept: C1 = {||a - a_i|| < eps}; hit: C2 = C1 and {|r - r_i| > mu}
        def entries(x, y):
            in_c1 = _action_close(x, y, eps)
            return in_c1, in_c1 & _reward_apart(x, y, mu)
        return _Test(("v", "w", "r"), ("v", "w"), abs(eps), entries)
    raise ValueError(f"unknown pair condition '{condition}'; known: {', '.join(CONDITIONS)}")


# -- per-memory structures ----------------------------------------------------------------------------------------


class _Grid:
    """The candidates bucketed on a grid over some of their values, cells wider than a tolerance: a sample
    within the tolerance of another (in every gridded value) lies in the same or a neighbouring cell.

    Positions run over the memory twice (p and p + M), so that any circular window of positions is one range.
    ``members`` lists them cell by cell, in order within a cell; ``table[u, b]`` is where in it cell u's first
    member at a position >= b * ``block`` stands, so that a cell's members in a window are one slice of it
    (give or take a block at either end). ``column``: the candidates' values in the order of ``members``. The
    grid has an empty cell more on every side, so that every cell's neighbours exist.
    """

    MAX_CELLS = 1 << 20  # in all: cells are widened where the tolerance is tiny against the values' spread
    MAX_TABLE = 1 << 23  # table entries: blocks are widened where the cells are many

    def __init__(self, values: list[np.ndarray], tolerance: float, columns: dict[str, np.ndarray]):
        values = [np.asarray(v, np.float64) for v in values]
        finite = [v[np.isfinite(v)] for v in values]
        self.low = np.array([f.min() if len(f) else 0.0 for f in finite])
        spread = max(float(f.max() - f.min()) if len(f) else 0.0 for f in finite)
        inner = int(self.MAX_CELLS ** (1 / len(values))) - 2  # cells per axis, at most
        # 1% wider than the tolerance: a pair that passes the condition in float32 (whose rounding can let a
        # difference a few ulp above the tolerance pass) still differs by less than one cell.
        floor = max(spread / (inner - 1), 1e-30)
        self.cell = tolerance * 1.01 if tolerance * 1.01 > floor else floor  # (also where tolerance is NaN)
        coords = self._coords(values, np.full(len(values), inner))
        self.shape = np.array([int(c.max()) + 2 for c in coords])  # the empty cells at 0 and shape - 1
        self.strides = np.cumprod(np.r_[1, self.shape[:0:-1]])[::-1]
        self.neighbours = np.array(list(itertools.product((-1, 0, 1), repeat=len(values)))) @ self.strides
        self.m = m = len(values[0])
        cell = self._cell(coords)
        self.members = np.argsort(np.concatenate([cell, cell]), kind="stable")  # positions 0 .. 2M - 1
        self.column = {f: np.concatenate([c, c])[self.members] for f, c in columns.items()}
        occupied, first, size = np.unique(cell[self.members[self.members < m]], return_index=True,
                                          return_counts=True)
        self.compact = np.full(int(np.prod(self.shape)), len(occupied))  # cell -> row of table; last: empty
        self.compact[occupied] = np.arange(len(occupied))
        # Candidates in each cell and its neighbours (the border cells are empty: rolling over them adds 0).
        around = np.zeros(len(self.compact), np.int64)
        around[occupied] = size
        around = around.reshape(self.shape)
        for axis in range(len(values)):
            around = around + np.roll(around, 1, axis) + np.roll(around, -1, axis)
        self.around = around.ravel()
        self.block = max(64, -(-len(occupied) * 2 * m // self.MAX_TABLE))
        blocks = -(-2 * m // self.block)
        count = np.bincount(self.compact[np.concatenate([cell, cell])] * blocks + np.arange(2 * m) // self.block,
                            minlength=len(occupied) * blocks).reshape(len(occupied), blocks)
        table = np.zeros((len(occupied) + 1, blocks + 1), np.int64)  # the last row: no cell, empty
        table[:-1, 1:] = np.cumsum(count, axis=1)
        table[:-1] += 2 * first[:, None]  # each cell's members start after twice those of the cells before it
        self.table, self.blocks = table.ravel(), blocks

    def _coords(self, values: list[np.ndarray], top: np.ndarray) -> list[np.ndarray]:
        """Cell coordinates, 1 .. top; values beyond (or NaN, which no condition accepts) go to the nearest
        cell: a few more samples listed, never one missed."""
        return [np.fmin(np.fmax(np.floor((v - lo) / self.cell) + 1, 1), t).astype(np.int64)
                for v, lo, t in zip(values, self.low, top, strict=True)]

    def _cell(self, coords: list[np.ndarray]) -> np.ndarray:
        return sum(c * s for c, s in zip(coords, self.strides, strict=True))

    def cells(self, anchor_values: list[np.ndarray]) -> np.ndarray:
        """Each anchor's cell [Q]."""
        return self._cell(self._coords([np.asarray(v, np.float64) for v in anchor_values], self.shape - 2))

    def slices(self, cell: np.ndarray, start: np.ndarray, length: int) -> np.ndarray:
        """[Q, 3^d, 2] (lo, hi): slices of ``members`` that hold (among others) the candidates in the cells
        around each of Q anchors (their ``cell``) whose position lies in the anchor's window [start, start +
        length) (start < M, length <= M)."""
        row = self.compact[cell[:, None] + self.neighbours] * (self.blocks + 1)  # [Q, 3^d]
        bounds = np.stack([start // self.block, -(-(start + length) // self.block)], axis=1)  # [Q, 2]
        return self.table[row[..., None] + bounds[:, None, :]]


class _Scan:
    """What the search reads of a memory, built once: per-candidate columns (contiguous, and twice over so
    that any circular window of positions is a plain slice), each candidate's position, and grids per
    (values, tolerance)."""

    def __init__(self, memory: PairMemory):
        self.candidates = cands = memory.candidates
        self.m = len(cands)
        self.per_sample = {"v": np.ascontiguousarray(memory.action[:, 0]),
                           "w": np.ascontiguousarray(memory.action[:, 1]),
                           "r": memory.reward, "dr": memory.reward_variation}
        self.column = {f: a[cands] for f, a in self.per_sample.items()}
        self.twice = {f: np.concatenate([c, c]) for f, c in self.column.items()}
        # Where each sample stands among the candidates (-1: not one); only where each is there once.
        self.unique = bool(np.all(np.diff(cands) > 0))
        self.position = np.full(len(memory.reward), -1)
        if self.unique:
            self.position[cands] = np.arange(self.m)
        self.grids: dict[tuple, _Grid] = {}
        self.sorted: dict = {}  # per value: its distinct values and ranks; per test: the intervals it keeps

    def ranks(self, f: str) -> tuple[np.ndarray, np.ndarray]:
        """(the distinct values of ``f`` among the candidates, sorted, [U]; each candidate's index in them, twice
        over [2M], as the smallest unsigned integers that hold them)."""
        if f not in self.sorted:
            values = np.unique(self.column[f])
            rank = np.searchsorted(values, self.column[f]).astype(np.uint16 if len(values) < 1 << 16 else np.uint32)
            self.sorted[f] = values, np.concatenate([rank, rank])
        return self.sorted[f]

    def intervals(self, test: _Test, position: np.ndarray, anchors: np.ndarray):
        """For a test on one value (``test.interval``): per anchor (lo, width) of the ranks of the values it
        keeps, in the ranks' dtype, or None where that cannot be settled. Found once for every candidate."""
        f = test.fields[0]
        values, ranks = self.ranks(f)

        def search(y):
            bounds = _interval(values, np.where(np.isnan(y), values[0], y), test.tolerance, *test.interval)
            if bounds is None:
                return None
            lo, hi = bounds
            return lo.astype(ranks.dtype), np.where(np.isnan(y), 0, np.maximum(hi - lo, 0)).astype(ranks.dtype)

        key = ("interval", f, test.tolerance)
        if key not in self.sorted:
            self.sorted[key] = search(self.column[f]) if self.m else None
        known = self.sorted[key]
        if known is None:
            return None
        if (position >= 0).all():
            return known[0][position], known[1][position]
        return search(self.per_sample[f][anchors])

    @staticmethod
    def of(memory: PairMemory) -> _Scan:
        if "scan" not in memory._cache:
            memory._cache["scan"] = _Scan(memory)
        return memory._cache["scan"]

    def grid(self, fields: tuple[str, ...], tolerance: float) -> _Grid:
        key = (fields, tolerance)
        if key not in self.grids:
            self.grids[key] = _Grid([self.column[f] for f in fields], tolerance,
                                    {**self.column, "candidate": self.candidates})
        return self.grids[key]


# -- the scan, without scanning -----------------------------------------------------------------------------------

# Listing a candidate through the grid costs about this many times testing one in a plain window: where the
# cells around the anchors hold more than 1 / GRID_COST of their windows (a loose condition), all the samples of
# the first splits are tested instead.
GRID_COST = 8


def _window_entries(scan: _Scan, test: _Test, anchors: np.ndarray, cell: np.ndarray, start: np.ndarray,
                    length: int):
    """The kept entries of ``test`` in each anchor's circular window of ``length`` positions from ``start``:
    (anchor [E] (an index into ``anchors``), offset in the window [E], hit [E]), grouped by anchor; ``cell``:
    the anchors' cells in the test's grid. The anchor itself is never an entry."""
    grid = scan.grid(test.grid, test.tolerance)
    bounds = grid.slices(cell, start, length).reshape(-1, 2)
    lo = bounds[:, 0]
    counts = bounds[:, 1] - lo
    first = counts.cumsum() - counts
    index = np.arange(first[-1] + counts[-1]) + (lo - first).repeat(counts)  # into grid.members
    who = np.arange(len(anchors)).repeat(counts.reshape(len(anchors), -1).sum(axis=1))
    offset = grid.members[index] - start[who]
    kept, hit = test.entries({f: grid.column[f][index] for f in test.fields},
                             {f: scan.per_sample[f][anchors][who] for f in test.fields})
    # The slices run up to a block beyond the window at either end; the anchor itself is no entry.
    kept &= (offset.astype(np.uint64) < length) & (grid.column["candidate"][index] != anchors[who])
    return who[kept], offset[kept], hit[kept]


def _interval(values: np.ndarray, y: np.ndarray, tolerance: float, rising: Callable, falling: Callable):
    """Per anchor value ``y`` [Q], the indices [lo, hi) of the sorted ``values`` where both ``rising`` and
    ``falling`` hold (about y -+ ``tolerance``), or None if a search did not settle."""
    size = len(values)
    bounds = []
    for test, guess in ((rising, y - tolerance), (falling, y + tolerance)):
        first = np.searchsorted(values, guess)  # where ``test`` changes is within rounding of it
        want = test is rising  # rising: the first true; falling: the first false
        for _ in range(64):
            before = (first > 0) & (test(values[np.maximum(first - 1, 0)], y) == want)
            after = (first < size) & (test(values[np.minimum(first, size - 1)], y) != want)
            if not (before.any() or after.any()):
                break
            first = first - before + after
        else:
            return None
        bounds.append(first)
    return bounds


def _dense_first_split(scan: _Scan, test: _Test, anchors: np.ndarray, offsets: np.ndarray, split: int):
    """The kept pairs [B, split] of every anchor's first split, tested sample by sample (a loose condition)."""
    position = scan.position[anchors]
    bounds = scan.intervals(test, position, anchors) if test.interval is not None else None
    if bounds is not None:  # a condition on one value: kept where lo <= the rank of the value < lo + width
        lo, width = bounds
        window = np.lib.stride_tricks.sliding_window_view(scan.ranks(test.fields[0])[1], split)[offsets]
        kept = window - lo[:, None] < width[:, None]  # (unsigned: below lo wraps around to the top)
    else:
        window = {f: np.lib.stride_tricks.sliding_window_view(scan.twice[f], split)[offsets] for f in test.fields}
        kept, _ = test.entries(window, {f: scan.per_sample[f][anchors, None] for f in test.fields})
    column = position - offsets
    column[column < 0] += scan.m
    mine = (position >= 0) & (column < split)
    kept[np.flatnonzero(mine), column[mine]] = False  # never the anchor itself
    return kept


def _first_split(scan: _Scan, test: _Test, anchors: np.ndarray, offsets: np.ndarray, split: int,
                 dense: bool = False):
    """Where the scan of algorithms 3 and 4 finds each anchor: returns (round [B], who [E], column [E], hit [E],
    kept [B, split] or None).

    ``round`` is the split (0, 1, ..) of the scan in which the anchor is found, ``rounds`` if in none; the
    entries are the kept pairs (anchor, column in that split) of the split that found it, grouped by anchor.
    With ``dense`` (algorithm 4 only), a loose condition's first split comes as the ``kept`` mask instead.
    """
    m = scan.m
    rounds = -(-m // split)
    grid = scan.grid(test.grid, test.tolerance)
    cell = grid.cells([scan.per_sample[f][anchors] for f in test.grid])
    first = np.full(len(anchors), rounds)
    kept = None
    # The grid would list about the samples around the anchors times the share split / m of the memory.
    if dense and scan.unique and GRID_COST * grid.around[cell].sum() > len(anchors) * m:
        kept = _dense_first_split(scan, test, anchors, offsets, split)
        first[kept.any(axis=1)] = 0
        who = column = np.zeros(0, np.int64)
        hit = np.zeros(0, bool)
    else:
        who, column, hit = _window_entries(scan, test, anchors, cell, offsets, split)
        first[who[hit]] = 0
        keep = first[who] == 0
        who, column, hit = who[keep], column[keep], hit[keep]
    rest = np.flatnonzero(first == rounds) if rounds > 1 else np.zeros(0, np.int64)
    if len(rest):
        # The few anchors with nothing in their first split: all their matches in the memory at once, each
        # placed in the scan by its offset from the anchor's start.
        r_who, offset, r_hit = _window_entries(scan, test, anchors[rest], cell[rest], offsets[rest], m)
        r_round = offset // split
        np.minimum.at(first, rest[r_who[r_hit]], r_round[r_hit])
        found_in = first[rest[r_who]]
        # The last split runs past the end of the memory onto the start of the first split: samples there are
        # entries of the last split again (algorithm 3's C1; a hit there would have been found in the first).
        again = (found_in == rounds - 1) & (offset < rounds * split - m)
        keep = (r_round == found_in) | again
        r_column = np.where(again, offset + m - (rounds - 1) * split, offset - r_round * split)
        who = np.concatenate([who, rest[r_who[keep]]])
        column = np.concatenate([column, r_column[keep]])
        hit = np.concatenate([hit, r_hit[keep]])
    return first, who, column, hit, kept


def _rounds(first: np.ndarray, rounds: int) -> tuple[np.ndarray, np.ndarray]:
    """The scan's rounds as it runs them: (anchors still searching in each round it runs [R], each anchor's
    row in the round that finds it [B]); the scan keeps the searching anchors in batch order and stops when
    none is left."""
    batch = len(first)
    if batch == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    last = rounds if (first == rounds).any() else int(first.max()) + 1
    searching = np.cumsum(np.bincount(first, minlength=rounds + 1)[::-1])[::-1][:last]
    row = np.arange(batch)  # found in the first round, where every anchor still searches
    later = np.flatnonzero((first > 0) & (first < rounds))
    if len(later):  # the anchors before it still searching in its round
        before = np.arange(batch) < later[:, None]
        row[later] = np.count_nonzero(before & (first >= first[later, None]), axis=1)
    return searching, row


def _pick(who: np.ndarray, column: np.ndarray, keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For entries grouped by anchor: (the anchors, the column of each one's entry with the largest key, the
    first such column on ties): the plain scan's argmax over the keys of its kept entries."""
    if len(who) == 0:
        return who, column
    starts = np.concatenate([[0], np.flatnonzero(who[1:] != who[:-1]) + 1])
    # The float32 key as its 24-bit integer in the high half, the column inverted in the low half: the
    # largest of these is the first column of the largest key.
    packed = ((keys * 2.0**24).astype(np.uint64) << 32) | (0xFFFFFFFF - column).astype(np.uint64)
    best = np.maximum.reduceat(packed, starts)
    return who[starts], (0xFFFFFFFF - (best & 0xFFFFFFFF)).astype(np.int64)


def _dense_pick(kept: np.ndarray, words: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(rows with a kept entry, the column of each one's kept entry with the largest key) for a block of
    float32 draws as their 32-bit ``words`` (the key is the top 24 bits): the plain scan's argmax."""
    # The low 8 bits set, so that keys equal in float32 tie exactly, and never 0 where kept (in place: the
    # words are the draw's own).
    masked = words.reshape(kept.shape)
    np.bitwise_or(masked, np.uint32(0xFF), out=masked)
    np.multiply(masked, kept, out=masked)
    pick = np.argmax(masked, axis=1)
    rows = np.flatnonzero(masked[np.arange(len(pick)), pick])
    return rows, pick[rows]


def find_partners(memory: PairMemory, anchors: np.ndarray, condition: str, rng: np.random.Generator,
                  eps: float = 0.01, kappa: float = 0.01, mu: float = 0.1,
                  split_size: int = 1000, fast: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Algorithm 4: returns (partners [B], found [B] bool) for ``anchors`` [B] under ``condition``.

    Anchors without a partner anywhere in the memory get a random one and found = False; the
    conditional priors recompute their condition and leave such pairs out of the expectation. ``fast``: the
    scan's keys computed from PCG64's private state (``_draw``); False draws them all with numpy, the same bits.
    """
    if condition not in CONDITIONS:
        raise ValueError(f"unknown pair condition '{condition}'; known: {', '.join(CONDITIONS)}")
    cands = memory.candidates
    partners = cands[rng.integers(len(cands), size=len(anchors))]
    found = np.zeros(len(anchors), dtype=bool)
    if condition == "none":
        return partners, ~found
    scan, anchors = _Scan.of(memory), np.asarray(anchors)
    m = scan.m
    split = min(split_size, m)
    offsets = rng.integers(m, size=len(anchors))
    if len(anchors) == 0:
        return partners, found
    test = _test(condition, eps, kappa, mu)
    first, who, column, _, kept = _first_split(scan, test, anchors, offsets, split, dense=True)
    searching, row = _rounds(first, -(-m // split))
    # Each round the scan draws a float32 key for every sample of every searching anchor's split, [searching,
    # split], and picks the kept entry with the largest key.
    keys, words = _draw(rng, [(np.float32, int(n) * split) for n in searching], first[who],
                        row[who] * split + column, first_whole=kept is not None, fast=fast)
    hit, pick = _pick(who, column, keys)
    if kept is not None:
        rows, picks = _dense_pick(kept, words)
        hit, pick = np.concatenate([rows, hit]), np.concatenate([picks, pick])
    partners[hit] = cands[(offsets[hit] + first[hit] * split + pick) % m]
    found[hit] = True
    return partners, found


def find_action_partners(memory: PairMemory, anchors: np.ndarray, rng: np.random.Generator, eps: float = 0.01,
                         mu: float = 0.1, split_size: int = 1000,
                         fast: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Algorithm 3 for set 1: returns (c1 [B], c2 [B], found [B]) from the first split (scanning from a random
    start per anchor) whose C2 = {||a - a_i|| < eps, |r - r_i| > mu} is not empty.

    c2 is uniform over C2 and c1 uniform over C1 = {||a - a_i|| < eps}, as in the thesis. Since C2 lies inside
    C1, c1 is coupled to c2: c1 = c2 with probability |C2| / |C1|, else uniform over C1 minus C2. Each
    marginal is unchanged, and the encoder sees one observation where the thesis would encode two. ``fast`` as
    for ``find_partners``.
    """
    cands = memory.candidates
    c1 = cands[rng.integers(len(cands), size=len(anchors))]
    c2 = c1.copy()
    found = np.zeros(len(anchors), dtype=bool)
    scan, anchors = _Scan.of(memory), np.asarray(anchors)
    m = scan.m
    split = min(split_size, m)
    offsets = rng.integers(m, size=len(anchors))
    if len(anchors) == 0:
        return c1, c2, found
    first, who, column, in_c2, _ = _first_split(scan, _test("algorithm_3", eps, 0.0, mu), anchors, offsets, split)
    rounds = -(-m // split)
    hit = np.flatnonzero(first < rounds)
    # Only rounds that find anchors draw: a float32 key per sample of the split of every anchor found, then a
    # float64 per anchor found (the coupling's share), both in batch order.
    finds = np.bincount(first[hit], minlength=rounds)
    drawing = np.flatnonzero(finds)
    segments = [s for k in drawing for s in ((np.float32, int(finds[k]) * split), (np.float64, int(finds[k])))]
    segment = np.zeros(rounds, np.int64)
    segment[drawing] = 2 * np.arange(len(drawing))
    order = np.argsort(first[hit], kind="stable")
    row = np.zeros(len(anchors), np.int64)  # each found anchor's place among those of its round
    row[hit[order]] = np.arange(len(hit)) - np.searchsorted(first[hit][order], first[hit][order])
    values, _ = _draw(rng, segments, np.concatenate([segment[first[who]], segment[first[hit]] + 1]),
                      np.concatenate([row[who] * split + column, row[hit]]), fast=fast)
    keys, share_draw = values[:len(who)], values[len(who):]
    with_c2, pick2 = _pick(who[in_c2], column[in_c2], keys[in_c2])
    with_only, pick_only = _pick(who[~in_c2], column[~in_c2], keys[~in_c2])
    # c1 = c2 with probability |C2| / |C1|, else uniform over C1 minus C2 (where that is not empty).
    size_c1 = np.bincount(who, minlength=len(anchors))[hit]
    size_c2 = np.bincount(who[in_c2], minlength=len(anchors))[hit]
    share = share_draw * size_c1 < size_c2
    column2 = np.zeros(len(anchors), np.int64)
    column2[with_c2] = pick2
    column1 = column2.copy()
    own = np.zeros(len(anchors), bool)
    own[hit[~share]] = True
    column1[with_only] = np.where(own[with_only], pick_only, column2[with_only])
    start = offsets[hit] + first[hit] * split
    c2[hit] = cands[(start + column2[hit]) % m]
    c1[hit] = cands[(start + column1[hit]) % m]
    found[hit] = True
    return c1, c2, found


# -- the scan's random keys, drawn only where they are looked at --------------------------------------------------
#
# numpy's PCG64 (numpy/random/src/pcg64) is a 128-bit LCG, state <- state * MULTIPLIER + inc, whose every step
# gives the 64-bit XSL-RR of the new state: rotate_right(high ^ low, high >> 58). A float32 is the top 24 bits
# of a 32-bit half: the low half of a fresh 64-bit step first, then its high half (held in the generator in
# between); a float64 is the top 53 bits of a whole step. j steps take a state s to a^j s + (1 + a + ..
# + a^(j-1)) inc, so any step's output is a few vectorised 128-bit multiplications away.

_PCG64_MULTIPLIER = 0x2360ED051FC65DA44385DF649FCCF645
_M64 = (1 << 64) - 1
_M128 = (1 << 128) - 1
_FINE = 4096  # steps covered by the per-generator tables; further ones by whole strides of _FINE


@functools.cache
def _pcg64_powers() -> tuple[list[int], list[int]]:
    """(a^j, 1 + a + .. + a^(j-1)) mod 2^128 for j = 0 .. _FINE."""
    power, total = [1], [0]
    for _ in range(_FINE):
        power.append(power[-1] * _PCG64_MULTIPLIER & _M128)
        total.append((total[-1] * _PCG64_MULTIPLIER + 1) & _M128)
    return power, total


def _halves(values: list[int]) -> tuple[np.ndarray, np.ndarray]:
    return (np.array([v >> 64 for v in values], np.uint64), np.array([v & _M64 for v in values], np.uint64))


@functools.lru_cache(maxsize=8)
def _pcg64_jumps(inc: int):
    """For a generator's increment: j steps (j < _FINE) as s -> A[j] s + C[j] (128-bit numbers as (high, low)
    uint64 arrays), and a stride of _FINE steps as Python ints."""
    power, total = _pcg64_powers()
    return _halves(power[:_FINE]), _halves([t * inc & _M128 for t in total[:_FINE]]), power[_FINE], \
        total[_FINE] * inc & _M128


def _mul_high(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The high 64 bits of the 128-bit products of uint64 arrays (in 32-bit pieces)."""
    a0, a1, b0, b1 = a & 0xFFFFFFFF, a >> 32, b & 0xFFFFFFFF, b >> 32
    middle = a1 * b0 + ((a0 * b0) >> 32)
    return a1 * b1 + (middle >> 32) + (((middle & 0xFFFFFFFF) + a0 * b1) >> 32)


def _pcg64_steps(state: int, inc: int, steps: np.ndarray) -> np.ndarray:
    """The 64-bit outputs of the generator at ``state`` after each of ``steps`` (>= 1) steps."""
    (a_high, a_low), (c_high, c_low), stride_a, stride_c = _pcg64_jumps(inc)
    stride, fine = np.divmod(steps, _FINE)
    strided = [state]
    for _ in range(int(stride.max(initial=0))):
        strided.append((stride_a * strided[-1] + stride_c) & _M128)
    s_high, s_low = (h[stride] for h in _halves(strided))
    a_high, a_low, c_high, c_low = a_high[fine], a_low[fine], c_high[fine], c_low[fine]
    low = a_low * s_low  # A s + C, mod 2^128
    high = _mul_high(a_low, s_low) + a_low * s_high + a_high * s_low
    total = low + c_low
    high = high + c_high + (total < low)
    mixed, turn = high ^ total, high >> 58
    return (mixed >> turn) | (mixed << ((64 - turn) & 63))


def _draw(rng: np.random.Generator, segments: list[tuple[type, int]], segment: np.ndarray, offset: np.ndarray,
          first_whole: bool = False, fast: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
    """The values [R] (as float64) that ``rng.random(n, dtype=dtype)`` for each (dtype, n) of ``segments`` in
    turn would return at the places (``segment`` [R], ``offset`` [R]), and with ``first_whole`` all of the
    first segment's (float32) as 32-bit words [n] (the float32 is the top 24 bits over 2^24; the low 8 bits are
    numpy's on the fast path, 0 on the plain one); leaves ``rng`` as those draws would.

    With numpy's PCG64 (any ``default_rng``) and ``fast``, only the values asked for are computed, and the
    generator is advanced past the rest (``_draw_pcg64``); otherwise each segment is drawn with numpy.
    """
    segment, offset = np.asarray(segment, np.int64), np.asarray(offset, np.int64)
    if not segments:
        return np.zeros(0), None
    if fast and type(rng.bit_generator) is np.random.PCG64:
        _check_pcg64_stream()
        return _draw_pcg64(rng, segments, segment, offset, first_whole)
    return _draw_plain(rng, segments, segment, offset, first_whole)


def _draw_plain(rng: np.random.Generator, segments: list[tuple[type, int]], segment: np.ndarray,
                offset: np.ndarray, first_whole: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """``_draw`` with numpy's own draws: every segment whole, from any bit generator."""
    values, words = np.empty(len(segment)), None
    for i, (dtype, n) in enumerate(segments):
        mine = segment == i
        drawn = rng.random(n, dtype=dtype)
        values[mine] = drawn[offset[mine]]
        if i == 0 and first_whole:
            words = (drawn * 2.0**24).astype(np.uint32) << np.uint32(8)
    return values, words


@functools.cache
def _check_pcg64_stream() -> None:
    """Raises unless numpy's PCG64 is still the stream ``_draw_pcg64`` computes (its state's layout, its steps,
    the halves a float32 takes): a numpy upgrade that changed it would otherwise change partners quietly.
    Checked once per process, against numpy's own draws on generators of its own (no fallback: a quiet one
    would change the numbers as quietly)."""
    # A half word held on entry and one held across a float64, odd float32 counts, places far past one table of
    # steps, a segment drawn whole and its words: every branch of _draw_pcg64.
    segments = [(np.float32, 6), (np.float64, 3), (np.float32, 2 * _FINE + 5)]
    segment = np.array([0, 0, 0, 0, 1, 2, 2, 2])
    offset = np.array([0, 1, 4, 5, 2, 0, _FINE + 1, 2 * _FINE + 4])
    fast, plain = (np.random.Generator(np.random.PCG64(20240601)) for _ in range(2))
    fast.random(1, dtype=np.float32), plain.random(1, dtype=np.float32)
    problem = None
    try:
        got, got_words = _draw_pcg64(fast, segments, segment, offset, first_whole=True)
        want, want_words = _draw_plain(plain, segments, segment, offset, first_whole=True)
        if not (np.array_equal(got, want) and np.array_equal(got_words >> 8, want_words >> 8)
                and fast.bit_generator.state == plain.bit_generator.state):
            problem = "its draws differ from numpy's own"
    except (KeyError, TypeError, AttributeError, ValueError) as e:  # the private state's layout changed
        problem = f"its state reads differently ({type(e).__name__}: {e})"
    if problem:
        raise RuntimeError(f"numpy {np.__version__}'s PCG64 is no longer the stream the partner search computes: "
                           f"{problem}; pass fast=False to find_partners and find_action_partners for numpy's own "
                           "draws, and check tests/test_fast_paths.py")


def _draw_pcg64(rng: np.random.Generator, segments: list[tuple[type, int]], segment: np.ndarray,
                offset: np.ndarray, first_whole: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """``_draw`` for numpy's PCG64 from its private state: only the values asked for are computed, and the
    generator is advanced past the rest; a segment asked for densely is drawn whole (as raw steps: cheaper
    there)."""
    bits = rng.bit_generator
    state = bits.state
    # How the draws consume steps. A float32 takes the low half of a fresh step and leaves its high half held
    # for the next float32 (a float64 takes a whole step, past the held half): the held parity flips with every
    # float32. numpy keeps the word after handing it out, so the generator's word is the high half of the last
    # step a float32 took (-1: the word held on entry).
    kind = np.array([dtype is np.float32 for dtype, _ in segments])
    n = np.array([n for _, n in segments], np.int64)
    floats = np.cumsum(np.where(kind, n, 0))
    buffered = (state["has_uint32"] + floats - np.where(kind, n, 0)) % 2 * kind  # at each segment's start
    used = np.where(kind, (n - buffered + 1) // 2, n)
    begin = np.cumsum(used) - used
    steps = int(begin[-1] + used[-1])
    last_step = np.maximum.accumulate(np.where(kind & (used > 0), begin + used - 1, -1))
    held_from = np.concatenate([[-1], last_step[:-1]])  # the step whose high half each segment starts with
    single = kind[segment]
    # Each place as (step from the generator's state, high half?); the first float32 of a segment may be the
    # held word. One more place: the word the generator holds at the end.
    g = offset - buffered[segment]
    step = np.concatenate([begin[segment] + np.where(single, g >> 1, offset), last_step[-1:]])
    high = np.concatenate([single & (g % 2 == 1), [True]])
    held = np.flatnonzero(single & (g < 0))
    step[held] = held_from[segment[held]]
    raw = np.zeros(len(step), np.uint64)
    owner = np.searchsorted(begin, step, side="right") - 1
    whole_draws = np.bincount(owner[step >= 0], minlength=len(segments)) * 16 > used
    whole_draws[0] |= first_whole
    computed = step < 0  # the word held on entry
    at, words = 0, None  # the generator's position, in steps
    for i in np.flatnonzero(whole_draws):
        bits.advance(int(begin[i]) - at)
        whole = bits.random_raw(int(used[i]))
        at = int(begin[i] + used[i])
        mine = (owner == i) & ~computed
        raw[mine] = whole[step[mine] - begin[i]]
        computed |= mine
        if i == 0 and first_whole:  # the float32 words: the held one if any, then low, high, low, .. halves
            halves = whole.view(np.uint32) if sys.byteorder == "little" else \
                np.stack([whole & 0xFFFFFFFF, whole >> 32], axis=1).astype(np.uint32).ravel()
            count = segments[0][1]
            words = np.concatenate([[np.uint32(state["uinteger"])], halves[:count - 1]]) if buffered[0] else \
                halves[:count]
    if not computed.all():
        raw[~computed] = _pcg64_steps(state["state"]["state"], state["state"]["inc"], step[~computed] + 1)
    bits.advance(steps - at)
    word = np.where(high, raw >> 32, raw & 0xFFFFFFFF)
    word[step < 0] = state["uinteger"]
    after = bits.state
    after["has_uint32"], after["uinteger"] = int(state["has_uint32"] + floats[-1]) % 2, int(word[-1])
    bits.state = after
    values = np.where(single, (word[:-1] >> 8) * 2.0**-24, (raw[:-1] >> 11) * 2.0**-53)
    return values, words
