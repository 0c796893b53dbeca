"""Gradient ascent on a flat parameter vector: plain steps θ ← θ + αg (3.133), Adam (Kingma & Ba
2015), or the natural gradient F⁻¹g (Kakade 2001) in steps of a fixed KL divergence, after
clipping g by its norm (Pascanu et al. 2013). Shared by every policy-gradient solver, for the
actor and for critics trained by gradient steps.

A natural step is scale-free: with F the Fisher information of the policy over the batch's
states, the step c·F⁻¹g with c = √(2α / gᵀF⁻¹g) changes the policy by ½(cF⁻¹g)ᵀF(cF⁻¹g) = α in
KL divergence (to second order), whatever the units of the states and of the costs — the
normalized natural gradient of Peters & Schaal (2008) and Rajeswaran et al. (2017)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np


def clip_norm(g: np.ndarray, max_norm: float | None) -> np.ndarray:
    """g scaled down to norm ``max_norm`` if it is longer."""
    if max_norm is None:
        return g
    norm = float(np.linalg.norm(g))
    return g * (max_norm / norm) if norm > max_norm else g


class Metric(Protocol):
    """A Fisher information F, applied as F⁻¹g."""

    def solve(self, g: np.ndarray) -> np.ndarray: ...


@dataclass
class Ascent:
    """One optimizer's state. ``step(θ, g, α)`` returns the new θ for the ascent direction g."""

    kind: str  # "sgd" | "adam" | "natural"
    beta1: float = 0.9
    beta2: float = 0.999
    epsilon: float = 1e-8
    max_norm: float | None = None
    m: np.ndarray | None = field(default=None, repr=False)
    v: np.ndarray | None = field(default=None, repr=False)
    t: int = 0
    fisher: Metric | None = field(default=None, repr=False)  # natural: this update's F
    scale: float | None = None  # natural: this update's step length per unit of F⁻¹g
    share: int = 1  # natural: the ascent steps this update takes

    def begin(self, fisher: Metric) -> None:
        """A new update (natural gradient): its Fisher information."""
        self.fisher, self.scale, self.share = fisher, None, 1

    def plan(self, g: np.ndarray, alpha: float, steps: int) -> None:
        """The update takes ``steps`` steps (natural gradient): each a ``1/steps`` share of the
        step length that makes a step along g move the policy by KL α."""
        if self.kind == "natural":
            self.scale, self.share = self._length(clip_norm(g, self.max_norm), alpha), steps

    def _length(self, g: np.ndarray, alpha: float) -> float:
        """c with ½(cF⁻¹g)ᵀF(cF⁻¹g) = α: the step length of KL α along F⁻¹g."""
        assert self.fisher is not None, "a natural step needs begin(F) first"
        sq = float(g @ self.fisher.solve(g))
        return float(np.sqrt(2.0 * alpha / sq)) if sq > 0 else 0.0

    def step(self, theta: np.ndarray, g: np.ndarray, alpha: float) -> np.ndarray:
        g = clip_norm(g, self.max_norm)
        if self.kind == "sgd":
            return theta + alpha * g
        if self.kind == "natural":
            if self.scale is None:  # one step this update, of KL α
                self.scale = self._length(g, alpha)
            assert self.fisher is not None
            return theta + self.scale * self.fisher.solve(g) / self.share
        if self.m is None or self.v is None:
            self.m, self.v = np.zeros_like(theta), np.zeros_like(theta)
        self.t += 1
        self.m = self.beta1 * self.m + (1 - self.beta1) * g
        self.v = self.beta2 * self.v + (1 - self.beta2) * g * g
        m_hat = self.m / (1 - self.beta1**self.t)
        v_hat = self.v / (1 - self.beta2**self.t)
        return theta + alpha * m_hat / (np.sqrt(v_hat) + self.epsilon)
