"""Every finite model is a simulator: vectorized sampling of x' ~ p(· | x, u) and r, for many
parallel episodes at once (and, for the learners, many seeds at once).

Sampling uses cumulative tables: the outcomes of all rows laid end to end with keys
``row + (cumulative probability within the row)``, so one ``searchsorted`` over a batch of
uniform draws ``row + U[0, 1)`` samples every (x, u) of the batch in O(log k) each, with no
Python loop over rows. ``Sampler`` is the one table every sampling learner reads: numpy
searches it here, the tabular learners' compiled loops scan a row of it
(``tabular.kernels.sample_next``), and the deep learners' compiled step reads it padded to
rectangular rows (``Sampler.padded``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .models import FiniteMDP


class Sampler:
    """Draws transitions of a ``FiniteMDP``: ``step(x, u, rng) -> (x', r, terminated)``."""

    def __init__(self, model: FiniteMDP):
        self.model = model
        self.n = model.n_states
        if model.outcomes is not None:
            o = model.outcomes
            indptr, nxt, prob, reward = o.indptr, o.next_state, o.probability, o.reward
        else:  # every outcome of (x, u) earns the expected reward r(x, u)
            P = model.P
            indptr, nxt, prob = P.indptr, P.indices, P.data
            reward = model.R.ravel()[P.row_ids()]
        lengths = np.diff(indptr)
        rows = np.repeat(np.arange(len(lengths)), lengths)
        running = np.concatenate(([0.0], np.cumsum(prob)))
        before = running[indptr[:-1]]  # probability mass of all earlier rows
        totals = running[indptr[1:]] - before
        within = running[1:] - np.repeat(before, lengths)
        # Keys rise from row to row + 1 across each row's outcomes (rows normalized to 1).
        self.keys = rows + within / np.repeat(np.where(totals > 0, totals, 1.0), lengths)
        self.indptr, self.next_state, self.reward = indptr, nxt, reward
        self.terminal = model.terminal

    def padded(self) -> tuple[np.ndarray, np.ndarray]:
        """The table row by row, for a loop that cannot search ragged rows (JAX's): per row
        u·|X| + x, its outcomes' next states and cumulative probabilities within the row,
        padded to the longest row with the row's last next state and 1; float32 probabilities,
        the last of a row 1 (a draw of U[0, 1) then always lands on one of its outcomes)."""
        lengths = np.diff(self.indptr)
        rows = len(lengths)
        width = max(1, int(lengths.max(initial=1)))
        row_of = np.repeat(np.arange(rows), lengths)
        column = np.arange(len(row_of)) - np.repeat(self.indptr[:-1], lengths)
        filled = lengths > 0
        last = np.zeros(rows, np.int32)  # an empty row (an unavailable input): state 0
        last[filled] = self.next_state[self.indptr[1:][filled] - 1]
        successors = np.repeat(last[:, None], width, axis=1)
        successors[row_of, column] = self.next_state
        cdf = np.ones((rows, width), np.float32)
        cdf[row_of, column] = self.keys - row_of
        cdf[np.flatnonzero(filled), lengths[filled] - 1] = 1.0
        return successors, cdf

    def step(
        self, x: np.ndarray, u: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """One transition for each (x[i], u[i]); the pairs must be available (non-empty rows)."""
        rows = u * self.n + x
        pos = np.searchsorted(self.keys, rows + rng.random(len(rows)), side="right")
        pos = np.minimum(pos, self.indptr[rows + 1] - 1)  # a draw at the row's rounding edge
        nxt = self.next_state[pos]
        return nxt, self.reward[pos], self.terminal[nxt]


def sample_rows(cumulative: np.ndarray, rows: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One categorical draw per index in ``rows`` from ``cumulative[rows]`` (rows of CDFs)."""
    c = cumulative[rows]
    draws = rng.random(len(rows)) * c[:, -1]
    return np.minimum((draws[:, None] >= c).sum(axis=1), c.shape[1] - 1)


def sample_initial(model: FiniteMDP, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` draws of x0 ~ p(x0)."""
    cdf = np.cumsum(model.initial)
    return np.minimum(
        np.searchsorted(cdf, rng.random(count) * cdf[-1], side="right"), model.n_states - 1
    )


@dataclass(frozen=True)
class Episodes:
    """Outcomes of a batch of episodes (one entry per episode)."""

    discounted_return: np.ndarray
    undiscounted_return: np.ndarray
    length: np.ndarray
    final_state: np.ndarray
    terminated: np.ndarray  # False: cut off by max_steps (a truncation, not a termination)


def rollout(
    model: FiniteMDP,
    policy: np.ndarray,
    episodes: int,
    max_steps: int,
    rng: np.random.Generator,
    sampler: Sampler | None = None,
) -> Episodes:
    """Run ``episodes`` episodes of the stochastic policy π(u | x) (shape (|X|, |U|)) in parallel."""
    sampler = sampler or Sampler(model)
    cumulative = np.cumsum(policy, axis=1)
    x = sample_initial(model, episodes, rng)
    done = model.terminal[x].copy()
    G = np.zeros(episodes)
    total = np.zeros(episodes)
    length = np.zeros(episodes, np.int64)
    discount = np.ones(episodes)
    for _ in range(max_steps):
        active = np.flatnonzero(~done)
        if len(active) == 0:
            break
        xa = x[active]
        u = sample_rows(cumulative, xa, rng)
        nxt, r, term = sampler.step(xa, u, rng)
        G[active] += discount[active] * r
        total[active] += r
        discount[active] *= model.discount
        length[active] += 1
        x[active] = nxt
        done[active] = term
    return Episodes(G, total, length, x, model.terminal[x])
