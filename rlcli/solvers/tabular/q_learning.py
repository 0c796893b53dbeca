"""Q-learning — off-policy temporal-difference control, (3.119)–(3.120) (Watkins 1989;
Sutton & Barto 2018 §6.5).

After every step (x, u, r, x'):  Q(x, u) ← Q(x, u) + α[r + γ max_w Q(x', w) − Q(x, u)], with the
inputs chosen by the exploration rule ((3.107)–(3.109)) on the current Q. The target uses the
greedy value whatever input is taken next, so Q approaches Q* itself (not the value of the
exploring policy) when every pair keeps being visited and α meets the Robbins–Monro conditions
(Watkins & Dayan 1992). Episodes end at terminal states (target r) or at ``max_steps``, a
truncation, whose last update still bootstraps from x'.
"""

from __future__ import annotations

from typing import Literal

from .driver import Rule, learner
from .settings import ControlConfig


class Config(ControlConfig):
    """Q-learning (3.120)."""

    algorithm: Literal["q_learning"]


ENTRY = learner(
    "q_learning",
    Config,
    Rule("td", "q_learning"),
    "off-policy TD control, Q += α[r + γ max Q(x',·) − Q] (3.120)",
)
