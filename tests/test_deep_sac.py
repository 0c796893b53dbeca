"""SAC (rlcli/solvers/deep/sac.py): its pieces against hand computations — the tanh-Gaussian
log-density against a numerical change of variables, the temperature loss's direction, the
Polyak step — and a statistical test that it balances the pendulum within the Zoo's budget."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("jax")

from learning import passing, required, solve_seeds

import rlcli
from rlcli.solvers.deep import runtime
from rlcli.solvers.deep.compiled import polyak
from rlcli.solvers.deep.offpolicy import schedule
from rlcli.solvers.deep.sac import (
    log_one_minus_tanh_squared,
    squashed_log_prob,
    temperature_loss,
)

SPECS = Path(__file__).resolve().parent.parent / "specs"
JAX, JNP, OPTAX = runtime.modules("sac")


def normal_cdf(z: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.vectorize(math.erf)(z / math.sqrt(2.0)))


def test_tanh_gaussian_density_is_the_numerical_change_of_variables() -> None:
    """p_A(a) for A = tanh(U), U ~ N(μ, σ²), by differentiating its CDF
    F_A(a) = Φ((atanh a − μ)/σ) with central differences, against exp(log π) from the formula.
    Central differences with h = 1e-5 are exact to O(h²·p''') ≈ 1e-9 relative here; 1e-6
    leaves room for the float64 rounding of the CDF differences (≈ 1e-16 / 1e-5)."""
    mean, log_std = 0.4, math.log(0.7)
    a = np.linspace(-0.95, 0.95, 39)
    h = 1e-5
    cdf = lambda x: normal_cdf((np.arctanh(x) - mean) / math.exp(log_std))  # noqa: E731
    numerical = (cdf(a + h) - cdf(a - h)) / (2 * h)
    u = np.arctanh(a)[:, None]
    formula = np.exp(squashed_log_prob(np, u, np.full_like(u, mean), np.full_like(u, log_std)))
    np.testing.assert_allclose(formula, numerical, rtol=1e-6)


def test_tanh_gaussian_density_matches_a_monte_carlo_histogram_in_two_dimensions() -> None:
    """200,000 samples of a = tanh(u), u ~ N(μ, diag σ²) in 2-D: the histogram on a 10×10
    grid of (−1, 1)² against the formula's density integrated over each cell (a 20×20 midpoint
    rule inside it). A cell holding p ≈ 2% of the samples has a relative standard error of
    √((1 − p)/(N p)) ≈ 1.6%; 10% relative (on cells with ≥ 1% of the mass) is over 6 standard
    errors, while dropping the log-det correction is off by factors of 2 to 10 at the edges."""
    rng = np.random.default_rng(0)
    mean, log_std = np.array([0.3, -0.5]), np.log(np.array([0.8, 1.2]))
    n = 200_000
    a = np.tanh(mean + np.exp(log_std) * rng.standard_normal((n, 2)))
    edges = np.linspace(-1, 1, 11)
    counts, _, _ = np.histogram2d(a[:, 0], a[:, 1], bins=[edges, edges])
    fine = np.linspace(-1, 1, 201)
    mid = (fine[:-1] + fine[1:]) / 2
    g0, g1 = np.meshgrid(mid, mid, indexing="ij")
    u = np.arctanh(np.stack([g0.ravel(), g1.ravel()], axis=1))
    density = np.exp(squashed_log_prob(np, u, mean[None], log_std[None])).reshape(200, 200)
    mass = density.reshape(10, 20, 10, 20).sum(axis=(1, 3)) * (2 / 200) ** 2
    frequency = counts / n
    big = mass > 0.01
    assert big.sum() > 20
    np.testing.assert_allclose(frequency[big], mass[big], rtol=0.10)
    assert abs(mass.sum() - 1) < 0.01  # the density integrates to 1 (midpoint rule)


def test_log_det_correction_is_stable_for_large_pre_squash_values() -> None:
    """log(1 − tanh(u)²) = log 4 − 2|u| − 2 log(1 + e^{−2|u|}): finite in float32 at |u| = 50,
    where the naive form is log(0) = −∞."""
    u = JNP.asarray([-50.0, -3.0, 0.0, 3.0, 50.0], JNP.float32)
    got = np.asarray(log_one_minus_tanh_squared(JNP, u), float)
    uu = np.abs(np.asarray(u, float))
    exact = math.log(4.0) - 2 * uu - 2 * np.log1p(np.exp(-2 * uu))
    np.testing.assert_allclose(got, exact, rtol=1e-5, atol=1e-5)
    assert np.all(np.isfinite(got))
    with np.errstate(divide="ignore"):
        naive = np.log(1 - np.tanh(np.float32(50.0)) ** 2)
    assert naive == -np.inf


def test_temperature_loss_raises_alpha_when_the_entropy_is_below_target() -> None:
    """J(α) = −E[log α (log π + H̄)]: with entropy −E[log π] = 0.5 below H̄ = 1, ∂J/∂log α =
    −(E[log π] + H̄) = −0.5 (hand computation), so a descent step raises α; above the target
    it lowers α."""
    grad = JAX.grad(lambda la, lp, h: temperature_loss(JNP, la, lp, h))
    low_entropy = JNP.asarray([-0.4, -0.6], JNP.float32)  # E[log π] = −0.5: entropy 0.5
    g = float(grad(JNP.float32(0.0), low_entropy, 1.0))
    assert g == pytest.approx(-0.5, abs=1e-6)
    high_entropy = JNP.asarray([-2.0, -3.0], JNP.float32)  # entropy 2.5 > 1
    assert float(grad(JNP.float32(0.0), high_entropy, 1.0)) == pytest.approx(1.5, abs=1e-6)


def test_polyak_update_by_hand() -> None:
    """θ' ← τθ + (1 − τ)θ' with τ = 0.1 on every leaf of a pytree."""
    online = [(JNP.asarray([[1.0, 2.0]]), JNP.asarray([3.0, -1.0]))]
    target = [(JNP.asarray([[0.0, 10.0]]), JNP.asarray([1.0, 1.0]))]
    (w, b), = polyak(JAX, 0.1, online, target)
    np.testing.assert_allclose(np.asarray(w), [[0.1, 9.2]], rtol=1e-6)
    np.testing.assert_allclose(np.asarray(b), [1.2, 0.8], rtol=1e-6)


def test_schedule_divides_the_budget_into_logging_points() -> None:
    assert schedule(20_000, 1) == (100, 200)
    assert schedule(5_000, 4) == (104, 12)  # 1,250 iterations of 4 envs, 12 per point
    assert schedule(50, 1) == (50, 1)


@pytest.mark.learning
def test_sac_swings_the_pendulum_up_within_the_zoo_budget(tmp_path: Path) -> None:
    """specs/pendulum_sac.yaml: SAC with the Zoo's Pendulum-v1 settings (lr 1e-3, the rest
    Stable-Baselines3's) but [64, 64] networks and 10,000 of the Zoo's 20,000 steps: seeds
    whose deterministic policy scores a mean undiscounted return ≥ −200 over the 100
    evaluation episodes (Gymnasium's Pendulum-v1 is 'solved' near −150 to −200 from random
    starts; an untrained or random policy scores about −1,200; a seed that misses the swing-up
    from some starts lands near −300 to −470). benchmarks/robustness.py: 15 of 16 seeds
    (median −148, the worst −302; at 5,000 steps 13 of 16 with the same networks under AVX-512
    and AVX2), so 1 failure in 16."""
    result = solve_seeds(SPECS / "pendulum_sac.yaml", tmp_path, 16)
    passed, returns = passing(result["seeds"]["runs"], "undiscounted_return", -200)
    assert passed >= required(16, failures=1, measured=16), returns
    assert result["network"]["head"] == "tanh"


def test_same_seed_same_policy_and_another_seed_another() -> None:
    """Everything random comes from the run's seed: two runs of a small spec give the same
    weights to the last bit; a different seed does not."""
    spec = {"problem": {"kind": "pendulum"},
            "solver": {"algorithm": "sac", "steps": 300, "learning_starts": 100,
                       "network": {"hidden": [16], "activation": "relu"}}}
    a, b, c = (rlcli.solve({**spec, "seed": s}).solution.extras["network"] for s in (3, 3, 4))
    assert a == b
    assert a != c


def test_a_given_key_that_conflicts_with_a_tuned_one_is_refused_by_validate(
        tmp_path: Path) -> None:
    """The Zoo's mountain-car entry fixes ent_coef; a spec's ent_coef_init (the start of a
    tuned temperature) does not go with it. The tuned settings are validated with the spec's,
    so this is a located exit 2 in validate (before: a pydantic error on the last-resort
    line, at solve time only)."""
    from typer.testing import CliRunner

    from rlcli.cli import app

    spec = tmp_path / "spec.yaml"
    spec.write_text("problem: {kind: mountain_car}\n"
                    "solver: {algorithm: sac, steps: 100, ent_coef_init: 0.5}\n")
    done = CliRunner().invoke(app, ["validate", str(spec)])
    assert done.exit_code == 2
    assert "solver: ent_coef_init is the start of a tuned temperature" in done.stderr
    assert "with the tuned settings for 'mountain_car'" in done.stderr
