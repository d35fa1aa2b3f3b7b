"""Craig–Bampton reduction (seed 001 §3.1, eqs 1–7; seed-errata 16).

Partition ``u = (u_B, u_I)`` into interface (boundary) and interior DOF.

- Constraint modes (static condensation): ``Φ_IC = −K_II⁻¹ K_IB``.
- Fixed-interface normal modes: ``K_II φ = ω² M_II φ``, mass-normalised, the lowest
  ``n_modes`` or all below a cut-off, by sparse shift-invert (ARPACK Lanczos, or a block
  Krylov method on large models) with the same factor of ``K_II`` (σ = 0).
- Basis (eq 2) ``Φ = [[I, 0], [Φ_IC, Φ_IN]]``; generalised matrices (eqs 3–4)
  ``K_GEN = ΦᵀKΦ = diag(K_CC, K_NN)`` with ``K_CC = K_BB + K_BI Φ_IC``, ``K_NN = Ω²``;
  ``M_GEN = ΦᵀMΦ`` with ``M_CC = M_BB + M_BI Φ_IC + Φ_ICᵀ M_IB + Φ_ICᵀ M_II Φ_IC``,
  ``M_CN = (M_BI + Φ_ICᵀ M_II) Φ_IN``, ``M_NN = I``.
- Orthogonalisation (eqs 5–7): ``K_GEN q = λ M_GEN q``, ``q = N q*``, ``Φ* = Φ N``.
- Rigid-body modes (errata 16): in a free body the constraint modes contain rigid motion
  exactly, ``q_R = (R_B, 0)`` with ``R_B`` the rigid-body vectors at the interface DOF
  and ``K_GEN q_R = 0``. They are separated by solving eq 5 in the ``M_GEN``-orthogonal
  complement of ``q_R``, so the six rigid modes come out as exact zeros and can be
  dropped when the reference frame carries the large motion.
- Rotating frame (:class:`vengine.flex.body.RotationIntegrals`): the mass-distribution
  integrals ``Φ*ᵀ M r_x``, ``Φ*ᵀ Ãᵀ M r_x``, ``Φ*ᵀ M Ã Φ*``, ``Φ*ᵀ Ãᵀ M Ã Φ*`` of a spin
  about the model x axis, from the full ``M``, the full basis ``Φ* = Φ N`` and the node
  coordinates (:func:`rotation_integrals`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from vengine import __version__
from vengine.errors import VengineInputError
from vengine.flex.body import Recovery, ReducedBody, RotationIntegrals
from vengine.flex.linalg import SOLVERS, eigs_shift_invert, factorize
from vengine.flex.model import FEModel, model_rigid_modes, node_index, rigid_body_modes

_FREE_TOL = 1e-7  # relative residual ‖K_GEN q_R‖ of a free body


@dataclass(frozen=True)
class CBSettings:
    """Solver settings of a reduction: ``n_modes`` normal modes, or a ``cutoff_hz`` up to
    which the reduced body must be accurate (modes kept to ``mode_margin`` × cut-off).

    ``solver``: sparse factorisation of ``K_II`` — ``"auto"`` (PARDISO where the optional
    package pypardiso loads, else SuperLU), ``"pardiso"`` or ``"superlu"``
    (:mod:`vengine.flex.linalg`).
    """

    n_modes: int | None = None
    cutoff_hz: float | None = None
    # with a cut-off: fixed-interface modes are kept up to mode_margin × cutoff_hz, so that
    # the reduced body's own frequencies are within 0.5 % of the full model's up to the
    # cut-off (measured on the inline-6 crank: a margin of 2 gave 3.5 %, 4 gave < 0.3 %)
    mode_margin: float = 4.0
    remove_rigid: bool = True
    damping_ratio: float = 0.0
    solver: str = "auto"

    def check(self, part: str) -> CBSettings:
        if (self.n_modes is None) == (self.cutoff_hz is None):
            raise VengineInputError(f"{part}: give exactly one of modes (N) or cutoff (Hz)")
        if self.n_modes is not None and self.n_modes < 0:
            raise VengineInputError(f"{part}: modes = {self.n_modes} must not be negative")
        if self.cutoff_hz is not None and not self.cutoff_hz > 0:
            raise VengineInputError(f"{part}: cutoff = {self.cutoff_hz:g} Hz must be positive")
        if not self.mode_margin >= 1.0:
            raise VengineInputError(f"{part}: mode_margin = {self.mode_margin:g} is outside "
                                    "the allowed range [1, inf)")
        if not 0 <= self.damping_ratio < 1:
            raise VengineInputError(
                f"{part}: damping ratio = {self.damping_ratio:g} must be in [0, 1)")
        if self.solver not in SOLVERS:
            raise VengineInputError(f"{part}: solver = {self.solver!r} is not one of "
                                    f"{', '.join(SOLVERS)}")
        return self


def interface_dofs(model: FEModel, nodes: np.ndarray) -> np.ndarray:
    """Rows of all DOF of the interface nodes; a node without stiffness is rejected."""
    nodes = np.asarray(nodes, dtype=np.int64)
    node_index(model, nodes)
    rows = model.dofs_of_nodes(nodes)
    diag = np.abs(model.K.diagonal())
    scale = diag.max() if diag.size else 1.0
    for n in nodes:
        r = model.dofs_of_nodes(np.array([n]))
        if np.all(diag[r] <= 1e-14 * scale):
            raise VengineInputError(
                f"{model.name}: interface node {int(n)} is not attached to the mesh "
                f"(no stiffness at its DOF)")
    if len(np.unique(rows)) != len(rows):
        raise VengineInputError(f"{model.name}: an interface node is listed twice")
    return rows


def fixed_interface_modes(model: FEModel, B: np.ndarray, settings: CBSettings,
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Constraint modes ``Φ_IC``, normal modes ``Φ_IN``, ``λ`` and interior rows ``I``."""
    n = model.n_dof
    I = np.setdiff1d(np.arange(n), B)
    K, M = model.K.tocsr(), model.M.tocsr()
    KII = K[I][:, I].tocsc()
    labels = np.array([f"node {a} dof {c}" for a, c in
                       zip(model.dof_node[I], model.dof_comp[I], strict=True)])
    fac = factorize(KII, model.name, "the stiffness with the interface fixed", labels,
                    solver=settings.solver)
    KIB = K[I][:, B].toarray()
    Psi = -fac.solve(KIB)
    MII = M[I][:, I]
    k = settings.n_modes
    if settings.cutoff_hz is None:
        lam, phi = (eigs_shift_invert(KII, MII, k, fac) if k else
                    (np.zeros(0), np.zeros((len(I), 0))))
    else:
        cut = (2 * np.pi * settings.cutoff_hz * settings.mode_margin) ** 2
        k = 12
        while True:
            lam, phi = eigs_shift_invert(KII, MII, k, fac)
            if lam[-1] > cut or k >= len(I) - 1:
                break
            k = min(2 * k, len(I) - 1)
        keep = lam <= cut
        lam, phi = lam[keep], phi[:, keep]
    return Psi, phi, lam, I


def generalised(model: FEModel, B: np.ndarray, I: np.ndarray, Psi: np.ndarray,
                phi: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``K_GEN`` and ``M_GEN`` of eqs 3–4 (blocks in the module docstring)."""
    K, M = model.K.tocsr(), model.M.tocsr()
    KBB, KBI = K[B][:, B].toarray(), K[B][:, I]
    MBB, MBI, MII = M[B][:, B].toarray(), M[B][:, I], M[I][:, I]
    MII_Psi = MII @ Psi
    KCC = KBB + KBI @ Psi
    MCC = MBB + MBI @ Psi + (MBI @ Psi).T + Psi.T @ MII_Psi
    MCN = MBI @ phi + MII_Psi.T @ phi
    nB, nN = len(B), phi.shape[1]
    Kg = np.zeros((nB + nN, nB + nN))
    Mg = np.zeros_like(Kg)
    Kg[:nB, :nB] = 0.5 * (KCC + KCC.T)
    Kg[nB:, nB:] = np.diag(lam)
    Mg[:nB, :nB] = 0.5 * (MCC + MCC.T)
    Mg[:nB, nB:] = MCN
    Mg[nB:, :nB] = MCN.T
    Mg[nB:, nB:] = phi.T @ (MII @ phi)
    return Kg, Mg


def orthogonalise(Kg: np.ndarray, Mg: np.ndarray, qR: np.ndarray | None,
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Eq 5 with the rigid space ``qR`` split off first (exact zeros); ``(λ, N)``."""
    if qR is None:
        lam, N = sla.eigh(Kg, Mg)
        return lam, N
    G = qR.T @ Mg @ qR
    QR = qR @ np.linalg.inv(np.linalg.cholesky(G)).T  # M-orthonormal rigid basis
    Z = sla.null_space((Mg @ QR).T)
    lam_f, y = sla.eigh(Z.T @ Kg @ Z, Z.T @ Mg @ Z)
    return np.concatenate([np.zeros(6), lam_f]), np.hstack([QR, Z @ y])


def rigid_space(model: FEModel, B: np.ndarray, Kg: np.ndarray, nN: int,
                ) -> tuple[np.ndarray | None, float]:
    """``q_R = (R_B, 0)`` and its relative residual ``‖K_GEN q_R‖`` (small: free body)."""
    xyz = model.coords[node_index(model, model.dof_node[B])]
    RB = rigid_body_modes(xyz, model.dof_comp[B])
    if np.linalg.matrix_rank(RB, tol=1e-9 * max(1.0, np.abs(RB).max())) < 6:
        return None, np.inf
    qR = np.vstack([RB, np.zeros((nN, 6))])
    res = np.linalg.norm(Kg @ qR) / (np.linalg.norm(Kg) * np.linalg.norm(qR))
    return qR, float(res)


def craig_bampton(model: FEModel, interface_nodes: np.ndarray, settings: CBSettings,
                  output_nodes: np.ndarray | None = None,
                  provenance: dict[str, Any] | None = None) -> ReducedBody:
    """Reduce ``model`` to the interface nodes plus fixed-interface modes (module doc)."""
    settings.check(model.name)
    inodes = np.asarray(interface_nodes, dtype=np.int64)
    B = interface_dofs(model, inodes)
    Psi, phi, lam, I = fixed_interface_modes(model, B, settings)
    Kg, Mg = generalised(model, B, I, Psi, phi, lam)
    qR, res = rigid_space(model, B, Kg, phi.shape[1])
    free = qR is not None and res < _FREE_TOL
    if settings.remove_rigid and not free:
        raise VengineInputError(
            f"{model.name}: rigid-body modes cannot be removed: the body is not free "
            f"(relative residual of rigid motion {res:.3g}; interface DOF must fix rigid "
            f"motion and nothing may be grounded); use keep-rigid")
    all_lam, N = orthogonalise(Kg, Mg, qR if free else None)
    if free:
        all_lam[:6] = 0.0
    kept = np.arange(6 if (free and settings.remove_rigid) else 0, len(all_lam))
    Nk = N[:, kept]
    recovery = _recovery(model, B, I, Psi, phi, Nk, output_nodes)
    R = model_rigid_modes(model)
    prov = {"vengine_version": __version__, "source": model.source,
            "source_hash": model.source_hash, "settings": asdict(settings),
            "created": datetime.now(UTC).isoformat(timespec="seconds"),
            "full_dof": model.n_dof, **(provenance or {})}
    return ReducedBody(
        name=model.name, M=Nk.T @ Mg @ Nk, K=Nk.T @ Kg @ Nk,
        frequencies_hz=np.sqrt(np.clip(all_lam[kept], 0, None)) / (2 * np.pi),
        fixed_interface_hz=np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi),
        K_gen=Kg, M_gen=Mg, N=N, all_lambda=all_lam, kept=kept,
        rigid_removed=bool(free and settings.remove_rigid), interface_nodes=inodes,
        interface_coords=model.node_coords(inodes), interface_dof_node=model.dof_node[B],
        interface_dof_comp=model.dof_comp[B], interface_modes=Nk[:len(B)],
        rigid_mass=R.T @ (model.M @ R), recovery=recovery,
        damping={"type": "modal", "ratio": settings.damping_ratio}, provenance=prov,
        rotation=rotation_integrals(model, _phi_rows(np.arange(model.n_dof), B, I, Psi,
                                                     phi, model.n_dof) @ Nk))


def spin_operator(model: FEModel) -> sp.csr_matrix:
    """``Ã``: ``x̂ × (·)`` on every node's translation (1–3) and rotation (4–6) triplet,
    ``(Ã u)_y = −u_z``, ``(Ã u)_z = u_y`` (x rows zero); a triplet with a DOF missing
    from the model contributes nothing to the missing row."""
    key = {(int(n), int(c)): i for i, (n, c) in
           enumerate(zip(model.dof_node, model.dof_comp, strict=True))}
    rows, cols, vals = [], [], []
    for (n, c), i in key.items():
        if c in (2, 5) and (n, c + 1) in key:  # y row takes −z
            rows.append(i)
            cols.append(key[(n, c + 1)])
            vals.append(-1.0)
        if c in (3, 6) and (n, c - 1) in key:  # z row takes +y
            rows.append(i)
            cols.append(key[(n, c - 1)])
            vals.append(1.0)
    return sp.csr_matrix((vals, (rows, cols)), shape=(model.n_dof, model.n_dof))


def rotation_integrals(model: FEModel, Phi: np.ndarray) -> RotationIntegrals:
    """Integrals of :class:`~vengine.flex.body.RotationIntegrals` for the full-model basis
    ``Phi`` (n_dof × r, columns of ``q*``). The polar inertia ``h`` of a node is the x
    rotation row of ``M r_x`` (a disc: ``J_p``; a journal element: its polar inertia)."""
    M = model.M.tocsr()
    A = spin_operator(model)
    rx = model_rigid_modes(model)[:, 3]
    Mrx = M @ rx
    MPhi = M @ Phi
    APhi = A @ Phi
    n = model.n_dof
    key = {(int(a), int(c)): i for i, (a, c) in
           enumerate(zip(model.dof_node, model.dof_comp, strict=True))}
    Ap, Kp = sp.lil_matrix((n, n)), sp.lil_matrix((n, n))
    for (a, c), i in key.items():
        if c != 4 or (a, 5) not in key or (a, 6) not in key:
            continue
        h, iy, iz = float(Mrx[i]), key[(a, 5)], key[(a, 6)]
        # −½ Ω h (ψ_y ψ̇_z − ψ_z ψ̇_y) = Ω ψ̇ᵀ A_p ψ;  −½ Ω² h |ψ_⊥|² = ½ Ω² ψᵀ K_p ψ
        Ap[iz, iy], Ap[iy, iz] = -0.5 * h, 0.5 * h
        Kp[iy, iy], Kp[iz, iz] = -h, -h
    Ap, Kp = Ap.tocsr(), Kp.tocsr()
    K_om = APhi.T @ (M @ APhi)
    return RotationIntegrals(
        J=float(rx @ Mrx), b=Phi.T @ Mrx, c=APhi.T @ Mrx, A=MPhi.T @ APhi,
        K=0.5 * (K_om + K_om.T), A_polar=Phi.T @ (Ap @ Phi),
        K_polar=Phi.T @ (Kp @ Phi))


def _phi_rows(rows: np.ndarray, B: np.ndarray, I: np.ndarray, Psi: np.ndarray,
              phi: np.ndarray, n: int) -> np.ndarray:
    """Rows of the Craig–Bampton basis ``Φ`` (eq 2) for model rows ``rows``."""
    nB = len(B)
    where = np.full(n, -1)
    where[B] = np.arange(nB)
    inner = np.full(n, -1)
    inner[I] = np.arange(len(I))
    out = np.zeros((len(rows), nB + phi.shape[1]))
    b = where[rows] >= 0
    out[np.nonzero(b)[0], where[rows[b]]] = 1.0
    ii = inner[rows[~b]]
    out[~b, :nB] = Psi[ii]
    out[~b, nB:] = phi[ii]
    return out


def _recovery(model: FEModel, B: np.ndarray, I: np.ndarray, Psi: np.ndarray,
              phi: np.ndarray, Nk: np.ndarray, output_nodes: np.ndarray | None) -> Recovery:
    nodes = np.zeros(0, dtype=np.int64) if output_nodes is None else np.asarray(
        output_nodes, dtype=np.int64)
    rows = model.dofs_of_nodes(nodes) if len(nodes) else np.zeros(0, dtype=np.int64)
    disp = _phi_rows(rows, B, I, Psi, phi, model.n_dof) @ Nk
    st = model.stress
    if st is not None and len(nodes):
        srows = np.nonzero(np.isin(st.node, nodes))[0]
        S = sp.csr_matrix(st.S[srows])
        cols = np.unique(S.indices)
        Phi_c = _phi_rows(cols, B, I, Psi, phi, model.n_dof) @ Nk
        stress = S[:, cols] @ Phi_c
        s_node, s_comp, labels = st.node[srows], st.component[srows], st.labels
    else:
        stress = np.zeros((0, Nk.shape[1]))
        s_node = s_comp = np.zeros(0, dtype=np.int64)
        labels = ()
    return Recovery(dof_node=model.dof_node[rows], dof_comp=model.dof_comp[rows],
                    node_ids=nodes, coords=model.node_coords(nodes) if len(nodes)
                    else np.zeros((0, 3)), displacement=disp, stress_node=s_node,
                    stress_component=s_comp, stress_labels=tuple(labels), stress=stress)
