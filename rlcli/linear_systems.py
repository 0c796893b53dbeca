"""Facts about linear systems x_{k+1} = Ax_k + Bu_k that the lqr builder and the LQ solvers
both need: PBH tests of stabilizability and detectability, spectral radii and eigenvalue lists,
the discounted problem as an undiscounted one, and how complex modes are printed in messages.

numpy only at import; scipy is imported inside the functions that need it.
"""

from __future__ import annotations

import math

import numpy as np

from .models import LQModel

# PBH tests (Hautus 1969; Anderson & Moore 1990 App. C). A mode is screened by its eigenvector
# (|wᴴB| small relative to ‖w‖‖B‖) and confirmed by the rank test σ_min([A − λI, B]) ≤ tol·scale.
# An eigenvalue of a defective (Jordan) block is computed with an error ≈ √ε ≈ 1.5e-8 of ‖A‖,
# which perturbs σ_min by as much, so the confirmation threshold sits above that, at 1e-7.
PBH_SCREEN = 1e-4
PBH_RANK = 1e-7
# Modes with |λ| ≥ 1 − this count as not asymptotically stable (a mode exactly on the unit circle
# is computed with |λ| a few ulps either side of 1).
UNIT_CIRCLE = 1e-9

def scaled(model: LQModel) -> tuple[np.ndarray, np.ndarray]:
    """(Ã, B̃) = (√γA, √γB): the undiscounted problem equivalent to the discounted one."""
    g = math.sqrt(model.discount)
    return g * model.A, g * model.B


def fmt_complex(z: complex) -> str:
    z = complex(z)
    return f"{z.real:.6g}" if z.imag == 0 else f"{z.real:.6g}{z.imag:+.6g}j"


def fmt_vector(v: np.ndarray) -> str:
    v = np.asarray(v)
    if np.iscomplexobj(v) and not np.any(v.imag):
        v = v.real
    items = [fmt_complex(x) if np.iscomplexobj(v) else f"{x:.4g}" for x in v]
    return "[" + ", ".join(items) + "]"


def unit_phase(v: np.ndarray) -> np.ndarray:
    """v scaled to unit norm with its largest entry real and positive (a canonical direction)."""
    v = v / np.linalg.norm(v)
    big = v[int(np.argmax(np.abs(v)))]
    v = v * (abs(big) / big)
    return v.real if not np.any(np.abs(v.imag) > 1e-12) else v


def stabilizable_and_detectable(
    A: np.ndarray, B: np.ndarray, Q: np.ndarray
) -> tuple[tuple[complex, np.ndarray] | None, tuple[complex, np.ndarray] | None]:
    """Both PBH tests from one eigendecomposition of A: (uncontrollable mode, undetectable mode).

    Stabilizability: (A, B) is stabilizable iff rank [A − λI, B] = n for every eigenvalue
    |λ| ≥ 1 (Hautus 1969; Anderson & Moore 1990 App. C); a failing λ comes back with its left
    eigenvector w, wᴴ[A − λI, B] = 0. Detectability: (A, Q^½) is detectable iff
    rank [A − λI; Q] = n for every |λ| ≥ 1 (the dual test; for Q ⪰ 0, Q^½v = 0 ⟺ Qv = 0); a
    failing λ comes back with its eigenvector v, Qv = 0. With both, the DARE's stabilizing
    solution is the unique PSD one and the limit of the Riccati recursion from any P_N ⪰ 0
    (Bertsekas 2017 Vol. I §4.1, Prop. 4.1.1; Chan, Goodwin & Sin 1984, IEEE TAC 29(2)).
    Each is None when the test passes.
    """
    from scipy.linalg import eig

    with np.errstate(all="ignore"):
        lam, W, V = eig(A, left=True, right=True)
        return _pbh(A, B, lam, W, dual=False), _pbh(A.T, Q.T, lam, V, dual=True)


def _pbh(
    A: np.ndarray, B: np.ndarray, lam: np.ndarray, W: np.ndarray, *, dual: bool
) -> tuple[complex, np.ndarray] | None:
    """The first λ (largest |λ| first, |λ| ≥ 1) with rank [A − λI, B] < n, and its null direction.

    ``W[:, i]`` are left eigenvectors of A (columns w with wᴴA = λwᴴ) used to screen cheaply; for
    the dual test (A, B) = (Aᵀ, Qᵀ) they are right eigenvectors of the original A, and the
    direction returned is the original eigenvector v (the conjugate of the null vector found).
    """
    n = A.shape[0]
    # Frobenius norms: no SVD, and within a factor √n of the spectral norms
    normB = float(np.linalg.norm(B))
    scale = max(float(np.linalg.norm(np.hstack([A, B]))), 1.0)
    # Largest modulus first, so the reported mode is the most unstable one.
    for i in np.argsort(-np.abs(lam), kind="stable"):
        if abs(lam[i]) < 1.0 - UNIT_CIRCLE:
            break
        w = W[:, i]
        if normB > 0 and np.linalg.norm(w.conj() @ B) > PBH_SCREEN * np.linalg.norm(w) * normB:
            continue
        M = np.hstack([A - lam[i] * np.eye(n), B.astype(complex)])
        U, sigma, _ = np.linalg.svd(M)  # M is n×(n+m): n singular values, smallest last
        if sigma[-1] <= PBH_RANK * scale:
            w = U[:, -1]  # wᴴ[A − λI, B] = σ_min v_nᴴ ≈ 0
            return complex(lam[i]), unit_phase(w.conj() if dual else w)
    return None


def spectral_radius(M: np.ndarray) -> tuple[float, complex]:
    """(ρ(M), the eigenvalue of largest modulus)."""
    lam = np.linalg.eigvals(M)
    i = int(np.argmax(np.abs(lam)))
    return float(abs(lam[i])), complex(lam[i])


def eigen_pairs(M: np.ndarray) -> list[list[float]]:
    """Eigenvalues of M as [real, imag] pairs, largest modulus first (ties: real, then imag)."""
    lam = np.linalg.eigvals(M)
    order = sorted(range(len(lam)), key=lambda i: (-abs(lam[i]), -lam[i].real, -lam[i].imag))
    return [[float(lam[i].real), float(lam[i].imag)] for i in order]
