"""Gradient ascent on a flat parameter vector: plain steps θ ← θ + αg (3.133) or Adam (Kingma &
Ba 2015), after clipping g by its norm (Pascanu et al. 2013). Shared by every policy-gradient
solver, for the actor and for critics trained by gradient steps."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def clip_norm(g: np.ndarray, max_norm: float | None) -> np.ndarray:
    """g scaled down to norm ``max_norm`` if it is longer."""
    if max_norm is None:
        return g
    norm = float(np.linalg.norm(g))
    return g * (max_norm / norm) if norm > max_norm else g


@dataclass
class Ascent:
    """One optimizer's state. ``step(θ, g, α)`` returns the new θ for the ascent direction g."""

    kind: str  # "sgd" | "adam"
    beta1: float = 0.9
    beta2: float = 0.999
    epsilon: float = 1e-8
    max_norm: float | None = None
    m: np.ndarray | None = field(default=None, repr=False)
    v: np.ndarray | None = field(default=None, repr=False)
    t: int = 0

    def step(self, theta: np.ndarray, g: np.ndarray, alpha: float) -> np.ndarray:
        g = clip_norm(g, self.max_norm)
        if self.kind == "sgd":
            return theta + alpha * g
        if self.m is None or self.v is None:
            self.m, self.v = np.zeros_like(theta), np.zeros_like(theta)
        self.t += 1
        self.m = self.beta1 * self.m + (1 - self.beta1) * g
        self.v = self.beta2 * self.v + (1 - self.beta2) * g * g
        m_hat = self.m / (1 - self.beta1**self.t)
        v_hat = self.v / (1 - self.beta2**self.t)
        return theta + alpha * m_hat / (np.sqrt(v_hat) + self.epsilon)
