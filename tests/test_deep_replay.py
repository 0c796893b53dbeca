"""The experience-replay ring (rlcli/solvers/deep/replay.py): transitions land at the next places
of the ring and overwrite the oldest once it is full; a minibatch is drawn only from the
transitions held, uniformly (a chi-square test of the drawn indices)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

pytest.importorskip("jax")

from rlcli.solvers.deep import replay, runtime
from rlcli.solvers.deep.environment import Transition

jax, jnp, _ = runtime.modules("test")


def batch_of(ids: list[int]) -> Transition:
    """b transitions whose every field is its id (obs = id, next_obs = id + 0.5, …)."""
    i = np.asarray(ids, np.float32)
    return Transition(jnp.asarray(np.stack([i, -i], axis=1)), jnp.asarray(i.astype(np.int32)),
                      jnp.asarray(10 * i), jnp.asarray(np.stack([i + 0.5, -i], axis=1)),
                      jnp.asarray(i.astype(int) % 2 == 1), jnp.zeros(len(ids), bool),
                      jnp.zeros(len(ids)), jnp.zeros(len(ids)))


def filled(capacity: int, ids: list[list[int]]) -> Any:
    buffer = replay.empty(jnp, capacity, 2, (), jnp.int32)
    for chunk in ids:
        buffer = replay.add(jnp, buffer, batch_of(chunk))
    return buffer


def test_empty_ring() -> None:
    b = replay.empty(jnp, 4, 3, (2,), jnp.float32)
    assert b.obs.shape == (4, 3) and b.action.shape == (4, 2) and b.terminated.dtype == bool
    assert int(b.size) == 0 and int(b.position) == 0


def test_add_fills_in_order_then_wraps_around() -> None:
    b = filled(5, [[1, 2], [3]])
    assert int(b.size) == 3 and int(b.position) == 3
    np.testing.assert_array_equal(np.asarray(b.obs[:, 0]), [1, 2, 3, 0, 0])
    # 8 transitions in batches of 2 into 5 places: 1..5 fill it, 6, 7, 8 overwrite 1, 2, 3
    # (the batch [5, 6] straddles the end of the ring: 5 at place 4, 6 at place 0).
    b = filled(5, [[1, 2], [3, 4], [5, 6], [7, 8]])
    assert int(b.size) == 5 and int(b.position) == 3
    np.testing.assert_array_equal(np.asarray(b.obs[:, 0]), [6, 7, 8, 4, 5])
    np.testing.assert_array_equal(np.asarray(b.next_obs[:, 0]), [6.5, 7.5, 8.5, 4.5, 5.5])
    np.testing.assert_array_equal(np.asarray(b.action), [6, 7, 8, 4, 5])
    np.testing.assert_array_equal(np.asarray(b.reward), [60, 70, 80, 40, 50])
    np.testing.assert_array_equal(np.asarray(b.terminated), [False, True, False, False, True])


def test_sample_draws_whole_transitions_from_the_filled_part_only() -> None:
    b = filled(100, [[1, 2, 3], [4, 5, 6, 7]])  # 7 of 100 places held
    s = replay.sample(jax, b, jax.random.PRNGKey(0), 5000)
    ids = np.asarray(s.obs[:, 0])
    assert set(ids.astype(int)) == {1, 2, 3, 4, 5, 6, 7}  # never an empty place (id 0)
    # each drawn row is one transition: all its fields belong together
    np.testing.assert_array_equal(np.asarray(s.next_obs[:, 0]), ids + 0.5)
    np.testing.assert_array_equal(np.asarray(s.action), ids.astype(int))
    np.testing.assert_array_equal(np.asarray(s.reward), 10 * ids)
    np.testing.assert_array_equal(np.asarray(s.terminated), ids.astype(int) % 2 == 1)


@pytest.mark.parametrize("chunks", [[list(range(1, 11))],                      # 10 of 64 held
                                    [list(range(1, 9)), list(range(9, 17))]])  # 16 of 10: wrapped
def test_sample_is_uniform_over_what_the_ring_holds(chunks: list[list[int]]) -> None:
    capacity = 64 if len(chunks) == 1 else 10
    b = filled(capacity, chunks)
    held = np.asarray(b.obs[: int(b.size), 0]).astype(int)
    draws = 20_000
    ids = np.asarray(replay.sample(jax, b, jax.random.PRNGKey(1), draws).obs[:, 0]).astype(int)
    counts = np.array([(ids == i).sum() for i in held])
    assert counts.sum() == draws
    expected = draws / len(held)
    chi2 = ((counts - expected) ** 2 / expected).sum()
    # Pearson's statistic over the 10 held transitions is χ² with 9 degrees of freedom under
    # uniform sampling; 27.88 is its 0.999 quantile (scipy.stats.chi2.ppf(0.999, 9)). The key
    # is fixed, so the test is deterministic; a bias of a few percent in one index would
    # already exceed it at 20 000 draws.
    assert chi2 < 27.88, (chi2, counts)


def test_sample_inside_jit() -> None:
    b = filled(8, [[1, 2, 3]])
    ids = jax.jit(lambda buf, k: replay.sample(jax, buf, k, 256).obs[:, 0])(
        b, jax.random.PRNGKey(2))
    assert set(np.asarray(ids).astype(int)) <= {1, 2, 3}
