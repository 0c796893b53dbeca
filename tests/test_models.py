"""The sparse container's products: the parallel row-split product is bit-identical to scipy's."""

from __future__ import annotations

import itertools

import numpy as np

import rlcli.api as api
from rlcli import models


def test_parallel_matvec_is_bit_identical_to_scipy() -> None:
    spec = {"problem": {"kind": "random", "states": 100_000, "actions": 4, "successors": 5}}
    P = api.build_model(api.load(spec)).P
    assert P.nnz >= models.PARALLEL_NNZ  # the parallel path is the one under test
    v = np.random.default_rng(3).normal(size=P.shape[1])
    expected = P.scipy() @ v
    assert np.array_equal(P.matvec(v), expected)
    blocks = P.row_blocks(3)
    assert blocks[0][0] == 0 and blocks[-1][1] == P.shape[0]
    assert len(blocks) == 3
    assert all(a1 == b0 for (_, b0, _), (a1, _, _) in itertools.pairwise(blocks))
    assert sum(view.nnz for _, _, view in blocks) == P.nnz


def test_small_matvec_without_scipy_matches_dense() -> None:
    rows, cols = np.array([0, 0, 2, 3]), np.array([1, 2, 0, 3])
    P = models.CSR.from_coo(rows, cols, np.array([0.5, 0.5, 1.0, 1.0]), (4, 4))
    v = np.array([1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(P.matvec(v), P.dense() @ v)
    np.testing.assert_array_equal(P.rmatvec(v), P.dense().T @ v)


def test_forest_builds_in_memory_linear_in_its_states() -> None:
    """Found by benchmarks/fuzz.py: p(x0) came from ``np.eye(S)[0]``, an S×S matrix — 75 GiB
    for S = 10^5, so a forest the memory check allowed failed with numpy's MemoryError."""
    import tracemalloc

    tracemalloc.start()
    try:
        model = api.build_model(api.load({"problem": {"kind": "forest", "states": 20_000}}))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert model.initial[0] == 1.0 and model.initial.sum() == 1.0
    assert peak < 50 * 2**20, f"peak {peak / 2**20:.0f} MiB"  # np.eye(20000) alone is 3 GiB
