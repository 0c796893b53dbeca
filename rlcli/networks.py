"""Neural-network policies as data: multilayer perceptrons as lists of weight arrays, written as
functions of an array namespace ``xp`` — numpy when a result runs in ``rlcli simulate`` (no JAX
needed), ``jax.numpy`` inside the deep-RL solvers' compiled training loops. The same forward
pass is the policy in both places.

What a network sees of a system's state (``features``): each periodic component (an angle) as
its cosine and sine — continuous across ±π, as Gymnasium's Pendulum-v1 and Acrobot-v1 observe —
and the others as they are.

A finite MDP's state (an index) is seen as a one-hot vector (``NetworkPolicy.one_hot``).

Initialization (``init_mlp``) is orthogonal (Saxe et al. 2014), with the gains of the PPO
implementations that work (Engstrom et al. 2020, "Implementation matters"; Huang et al. 2022,
"The 37 implementation details of PPO"): √2 for hidden layers, a small gain for a policy's
output layer, 1 for a value's; biases 0. It runs in numpy from the run's seeded Generator,
outside any compiled region (jaxlib 0.10.2 was seen to hang in vmapped batched QR).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import Any

import numpy as np

Layers = list[tuple[Any, Any]]  # [(W (in, out), b (out,)), ...] of some array library
ACTIVATIONS = ("tanh", "relu")
HIDDEN_GAIN = float(np.sqrt(2.0))


def feature_count(periodic: Sequence[bool]) -> int:
    """How many numbers ``features`` makes of a state: two per angle, one per other component."""
    return len(periodic) + sum(bool(p) for p in periodic)


def features(xp: Any, x: Any, periodic: Sequence[bool]) -> Any:
    """The network's input of states x (b, n): angles as (cos, sin), the rest as they are."""
    if not any(periodic):
        return x
    columns = []
    for i, is_angle in enumerate(periodic):
        if is_angle:
            columns += [xp.cos(x[:, i]), xp.sin(x[:, i])]
        else:
            columns.append(x[:, i])
    return xp.stack(columns, axis=1)


def activate(xp: Any, name: str, z: Any) -> Any:
    return xp.tanh(z) if name == "tanh" else xp.maximum(z, 0.0)


def mlp(xp: Any, layers: Layers, z: Any, activation: str) -> Any:
    """The perceptron's output: ``activation`` after every layer but the last (linear)."""
    for i, (w, b) in enumerate(layers):
        z = z @ w + b
        if i < len(layers) - 1:
            z = activate(xp, activation, z)
    return z


def orthogonal(rng: np.random.Generator, rows: int, cols: int, gain: float) -> np.ndarray:
    """A (rows, cols) matrix with orthonormal columns or rows, times ``gain`` (Saxe et al.
    2014: the QR of a Gaussian matrix, signs fixed by R's diagonal so it is Haar-distributed)."""
    a = rng.standard_normal((max(rows, cols), min(rows, cols)))
    q, r = np.linalg.qr(a)
    q *= np.sign(np.diag(r))
    return gain * (q if rows >= cols else q.T)


def init_mlp(rng: np.random.Generator, sizes: Sequence[int], output_gain: float) -> Layers:
    """Orthogonal weights for layer sizes [inputs, hidden..., outputs]; zero biases."""
    layers: Layers = []
    for i, (fan_in, fan_out) in enumerate(pairwise(sizes)):
        gain = output_gain if i == len(sizes) - 2 else HIDDEN_GAIN
        layers.append((orthogonal(rng, fan_in, fan_out, gain), np.zeros(fan_out)))
    return layers


def layers_json(layers: Layers) -> list[dict[str, Any]]:
    """Weights as plain nested lists (framework-neutral, exact in float64)."""
    return [{"weight": np.asarray(w, float).tolist(), "bias": np.asarray(b, float).tolist()}
            for w, b in layers]


def layers_from_json(data: Any) -> Layers:
    """Weights read back from ``layers_json``; shapes checked to chain."""
    layers: Layers = []
    for layer in data:
        w = np.asarray(layer["weight"], float)
        b = np.asarray(layer["bias"], float)
        if w.ndim != 2 or b.shape != (w.shape[1],):
            raise ValueError("a layer's weight is (inputs, outputs) and its bias (outputs,)")
        if layers and layers[-1][0].shape[1] != w.shape[0]:
            raise ValueError("the layers' sizes do not chain")
        layers.append((w, b))
    if not layers:
        raise ValueError("a network has at least one layer")
    return layers


@dataclass(frozen=True, eq=False)
class NetworkPolicy:
    """A trained network as a deterministic controller of a system.

    ``head`` says how the output becomes an input:
        ``logits`` / ``q``: an index into ``actions`` (k, m), the argmax (a categorical
            policy's mode, a Q-network's greedy action);
        ``mean``: u = the Gaussian's mean, clipped into [low, high] (PPO's clipped actions);
        ``tanh``: u = centre + half-width · tanh(output) (SAC's, TD3's and DDPG's squashing).
    """

    head: str
    layers: Layers
    activation: str
    periodic: tuple[bool, ...]
    low: np.ndarray
    high: np.ndarray
    actions: np.ndarray | None = None
    one_hot: int = 0  # a finite MDP's: the state index x (b, 1) seen as one of this many

    def output(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, float)
        seen = (np.eye(self.one_hot)[x[:, 0].astype(int)] if self.one_hot else
                features(np, x, self.periodic))
        return mlp(np, self.layers, seen, self.activation)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """The inputs (b, m) for states (b, n)."""
        z = self.output(x)
        if self.head in ("logits", "q"):
            assert self.actions is not None
            return self.actions[np.argmax(z, axis=1)]
        if self.head == "tanh":
            centre, half = (self.high + self.low) / 2, (self.high - self.low) / 2
            return centre + half * np.tanh(z)
        return np.clip(z, self.low, self.high)

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {
            "head": self.head, "activation": self.activation,
            "periodic": list(self.periodic), "input_low": self.low.tolist(),
            "input_high": self.high.tolist(), "layers": layers_json(self.layers)}
        if self.actions is not None:
            data["actions"] = self.actions.tolist()
        if self.one_hot:
            data["one_hot"] = self.one_hot
        return data


HEADS = ("logits", "q", "mean", "tanh")


def network_from_json(data: Any) -> NetworkPolicy:
    """A ``NetworkPolicy`` from a result's ``network`` mapping; ValueError says what is wrong."""
    if not isinstance(data, dict):
        raise ValueError("'network' is a mapping")
    head = data.get("head")
    if head not in HEADS:
        raise ValueError(f"network.head is one of {', '.join(HEADS)}, not {head!r}")
    activation = data.get("activation")
    if activation not in ACTIVATIONS:
        raise ValueError(f"network.activation is tanh or relu, not {activation!r}")
    layers = layers_from_json(data.get("layers") or [])
    periodic = tuple(bool(p) for p in data.get("periodic", []))
    one_hot = int(data.get("one_hot", 0))
    if layers[0][0].shape[0] != (one_hot or feature_count(periodic)):
        raise ValueError("the network's first layer does not take this state's features")
    actions = None if data.get("actions") is None else np.asarray(data["actions"], float)
    if head in ("logits", "q") and (actions is None or len(actions) != layers[-1][0].shape[1]):
        raise ValueError("a discrete network has one output per action")
    return NetworkPolicy(head, layers, activation, periodic,
                         np.asarray(data["input_low"], float),
                         np.asarray(data["input_high"], float), actions, one_hot)
