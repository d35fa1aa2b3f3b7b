"""The reduced flexible body: plain frozen data produced by Craig–Bampton.

Coordinates ``q*`` of the orthogonalised Craig–Bampton basis (seed 001 eqs 5–7): the
physical displacement of every recovered DOF is ``u = Φ* q*``. ``M`` and ``K`` are
the reduced matrices in ``q*`` (``Φ*ᵀ M Φ* = I``, ``Φ*ᵀ K Φ* = diag(ω²)``), without the
six rigid-body modes when ``rigid_removed`` (the large motion is then carried by the
body's reference frame, whose 6×6 rigid mass matrix about the model origin is
``rigid_mass``). The raw Craig–Bampton matrices of eqs 3–4 (``K_gen``, ``M_gen``) and the
full transformation ``N`` of eq 6 are kept so that free–free and fixed-interface
frequencies can be recomputed from the file alone. ``rotation`` holds the
mass-distribution integrals of a reference frame spinning about the model x axis
(:class:`RotationIntegrals`); ``None`` for bodies read from format-1 files.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Recovery:
    """Rows of ``Φ*`` at output points: displacements (and velocities) and stresses."""

    dof_node: np.ndarray
    dof_comp: np.ndarray
    node_ids: np.ndarray
    coords: np.ndarray
    displacement: np.ndarray  # (n_out_dof, r); velocity modes are the same rows
    stress_node: np.ndarray
    stress_component: np.ndarray
    stress_labels: tuple[str, ...]
    stress: np.ndarray  # (n_stress_rows, r)


@dataclass(frozen=True)
class RotationIntegrals:
    """Time-invariant integrals of a body whose frame spins at Ω about the model x axis.

    Floating frame of reference (Shabana, *Dynamics of Multibody Systems*, 3rd ed., §5.3,
    eqs 5.66–5.83, specialised to a fixed rotation axis): the nodal velocity of the FE
    field in frame components is ``V = Ω (r_x + Ã u) + u̇`` with ``r_x`` the rigid rotation
    about x (``x̂ × x`` on translations, ``x̂`` on rotations) and ``Ã`` the rotation
    generator ``x̂ × (·)`` applied to every node's translation and rotation triplet (the
    rotation of a small rigid element: body angular velocity ``Ω x̂ + ψ̇ + Ω x̂ × ψ``).
    With ``u = Φ* q`` and the FE mass ``M`` the kinetic energy ``T = ½ VᵀMV + T_p`` is::

        T = ½ J Ω² + Ω² cᵀq + ½ Ω² qᵀ K_Ω q + Ω bᵀq̇ + Ω q̇ᵀ A q + ½ q̇ᵀ M* q̇

    ``J = r_xᵀ M r_x``, ``b = Φ*ᵀ M r_x``, ``c = Φ*ᵀ Ãᵀ M r_x`` (centrifugal load of the
    undeformed mass), ``A = Φ*ᵀ M Ã Φ* + A_p``, ``K_Ω = Φ*ᵀ Ãᵀ M Ã Φ* + K_p``. ``T_p``:
    the second-order spin terms of the nodal polar inertia ``h = (M r_x)`` at the x
    rotation DOF (Genta, *Dynamics of Rotating Systems*, 2005, §4.4: a disc's polar
    gyroscopic term ``Ω J_p``), ``T_p = −½ Ω² Σ h (ψ_y² + ψ_z²) − ½ Ω Σ h (ψ_y ψ̇_z −
    ψ_z ψ̇_y)`` — stored as ``A_p``, ``K_p``.
    """

    J: float
    b: np.ndarray  # (r,)
    c: np.ndarray  # (r,)
    A: np.ndarray  # (r, r) Φ*ᵀ M Ã Φ*
    K: np.ndarray  # (r, r) Φ*ᵀ Ãᵀ M Ã Φ*
    A_polar: np.ndarray  # (r, r)
    K_polar: np.ndarray  # (r, r)


@dataclass(frozen=True)
class ReducedBody:
    """A Craig–Bampton reduced body (see module docstring)."""

    name: str
    M: np.ndarray
    K: np.ndarray
    frequencies_hz: np.ndarray
    fixed_interface_hz: np.ndarray
    K_gen: np.ndarray
    M_gen: np.ndarray
    N: np.ndarray  # (n_cb, n_cb): columns = all orthogonalised modes, rigid first
    all_lambda: np.ndarray  # eigenvalues of eq 5 for the columns of N (rigid ones = 0)
    kept: np.ndarray  # indices into the columns of N kept in q*
    rigid_removed: bool
    interface_nodes: np.ndarray
    interface_coords: np.ndarray
    interface_dof_node: np.ndarray
    interface_dof_comp: np.ndarray
    interface_modes: np.ndarray  # Φ* rows of the interface DOF, (n_B, r)
    rigid_mass: np.ndarray  # 6×6
    recovery: Recovery
    damping: dict[str, Any] = field(default_factory=dict)
    provenance: dict[str, Any] = field(default_factory=dict)
    rotation: RotationIntegrals | None = None

    @property
    def n_modes(self) -> int:
        return int(self.M.shape[0])

    def free_frequencies_hz(self) -> np.ndarray:
        """Free–free frequencies of the reduced model, rigid-body modes as zeros."""
        return np.sqrt(np.clip(self.all_lambda, 0.0, None)) / (2 * np.pi)
