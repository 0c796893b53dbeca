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
    """Weights read back from ``layers_json``: finite numbers whose shapes chain. A ValueError
    says what is wrong without echoing the data (a result file may come from a pull request)."""
    if not isinstance(data, list) or not data:
        raise ValueError("a network has a list of at least one layer")
    layers: Layers = []
    for layer in data:
        if not isinstance(layer, dict):
            raise ValueError("a layer is a mapping of 'weight' and 'bias'")
        w, b = _numbers(layer.get("weight"), "a weight"), _numbers(layer.get("bias"), "a bias")
        if w.ndim != 2 or b.shape != (w.shape[1],) or w.shape[1] == 0:
            raise ValueError("a layer's weight is (inputs, outputs) and its bias (outputs,), "
                             "with at least one output")
        if layers and layers[-1][0].shape[1] != w.shape[0]:
            raise ValueError("the layers' sizes do not chain")
        layers.append((w, b))
    return layers


def _numbers(value: Any, what: str, infinite: bool = False) -> np.ndarray:
    """``value`` as an array of finite floats (or ±inf too, with ``infinite``); a ValueError
    naming ``what`` otherwise."""
    try:
        array = np.asarray(value, float)
    except (TypeError, ValueError):
        array = np.array(np.nan)
    if np.isnan(array).any() or not (infinite or np.isfinite(array).all()):
        raise ValueError(f"{what} is not an array of {'' if infinite else 'finite '}numbers")
    return array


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
    """A ``NetworkPolicy`` from a result's ``network`` mapping, checked in itself (its fit to a
    system is the caller's); a ValueError says what is wrong, never echoing the data."""
    if not isinstance(data, dict):
        raise ValueError("'network' is a mapping")
    head = data.get("head")
    if head not in HEADS:
        raise ValueError(f"network.head is not one of {', '.join(HEADS)}")
    activation = data.get("activation")
    if activation not in ACTIVATIONS:
        raise ValueError("network.activation is not tanh or relu")
    layers = layers_from_json(data.get("layers"))
    periodic = data.get("periodic", [])
    one_hot = data.get("one_hot", 0)
    if not (isinstance(periodic, list) and all(isinstance(p, bool) for p in periodic)):
        raise ValueError("network.periodic is not a list of true and false")
    if isinstance(one_hot, bool) or not isinstance(one_hot, int) or one_hot < 0:
        raise ValueError("network.one_hot is not a count of states")
    if layers[0][0].shape[0] != (one_hot or feature_count(periodic)):
        raise ValueError("the network's first layer does not take this state's features")
    low = _numbers(_open_ended(data.get("input_low"), -np.inf), "network.input_low", True)
    high = _numbers(_open_ended(data.get("input_high"), np.inf), "network.input_high", True)
    if low.ndim != 1 or low.shape != high.shape or not (low <= high).all():
        raise ValueError("network.input_low and input_high are not the bounds of one input box")
    actions = None
    if head in ("logits", "q"):
        actions = _numbers(data.get("actions"), "network.actions")
        if actions.shape != (layers[-1][0].shape[1], len(low)):
            raise ValueError("a discrete network has one output per action, and each action "
                             "is one value per input")
    elif layers[-1][0].shape[1] != len(low):
        raise ValueError("a continuous network has one output per input")
    elif head == "tanh" and not (np.isfinite(low).all() and np.isfinite(high).all()):
        raise ValueError("a tanh network squashes into a bounded input box")
    return NetworkPolicy(head, layers, activation, tuple(periodic), low, high, actions, one_hot)


def _open_ended(bound: Any, end: float) -> Any:
    """A result's input bound with its nulls (an open end: JSON has no infinity) as ``end``."""
    return [end if v is None else v for v in bound] if isinstance(bound, list) else bound
