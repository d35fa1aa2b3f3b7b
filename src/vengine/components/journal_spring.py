"""Linear spring-damper between a crank journal node and the ground or a block point:
the stand-in for a main bearing (and the linear bearings of the energy test)."""

from __future__ import annotations

import numpy as np

from vengine.components._kernels import journal_springs_batch, subtract_product
from vengine.components.block import BlockPoint
from vengine.components.crankshaft import CrankNode
from vengine.system.component import Layout


class JournalSpring:
    """Linear spring-damper from a crank node to ground: isotropic in the y–z plane,
    optionally axial (a thrust bearing).

    Stand-in for a main bearing (and the linear bearings of the energy test): force on
    the journal ``f = −S (k (p − p0) + c ṗ)``, ``S = diag(k_axial/k, 1, 1)``, ``p0`` the
    node's undeformed position.

    ``shell``: a block port (:class:`~vengine.components.block.BlockPoint`, at the
    journal's rest position) instead of the ground: then the relative motion
    ``(p − p0) − (p_shell − r_shell)`` and its rate enter, and ``−f`` acts on the shell
    (with the cross Jacobians between crank and block states).
    """

    state_names: tuple[str, ...] = ()

    def __init__(self, name: str, node: CrankNode, stiffness: float, damping: float = 0.0,
                 axial_stiffness: float = 0.0, shell: BlockPoint | None = None):
        self.name, self.node, self.k, self.c = name, node, stiffness, damping
        self.shell = shell
        # radial y, z; the axial x stiffness (thrust bearing) relative to the radial one
        self.S = np.diag([axial_stiffness / stiffness, 1.0, 1.0])
        self._zero = np.zeros((3, 3))
        if shell is not None:  # translation rows of the shell point's map (constant)
            Zt = shell.Z[:3]
            self._ZtT = np.ascontiguousarray(Zt.T)
            self._kSZ = np.ascontiguousarray(stiffness * self.S @ Zt)
            self._cSZ = np.ascontiguousarray(damping * self.S @ Zt)

    def bind(self, layout: Layout) -> None:
        pass

    def initial_state(self) -> np.ndarray:
        return np.zeros(0)

    @property
    def batch_key(self):
        """Springs on the same crank (and block) are evaluated together
        (:class:`JournalSpringBatch`; :mod:`vengine.system.component`)."""
        return (id(self.node.crank), None if self.shell is None else id(self.shell.block))

    @classmethod
    def batch(cls, members):
        return JournalSpringBatch.build(members)

    def _relative(self, t, y, ydot, kin):
        d, dd = kin[0] - self.node.x0, kin[1]
        if self.shell is not None:
            ds, dds, _ = self.shell.displacement(t, y, ydot)
            d, dd = d - ds[:3], dd - dds[:3]
        return d, dd

    def residual(self, t, y, ydot, F, Jy, Jyd) -> None:
        kin = self.node.kinematics(t, y, ydot)
        d, dd = self._relative(t, y, ydot, kin)
        f = -self.S @ (self.k * d + self.c * dd)
        self.node.apply_force(t, y, ydot, f, -self.k * self.S, -self.c * self.S,
                              self._zero, F, Jy, Jyd, kin)
        if self.shell is not None:
            self._shell_terms(t, y, ydot, f, F, Jy, Jyd, kin)

    def _shell_terms(self, t, y, ydot, f, F, Jy, Jyd, kin) -> None:
        """−f on the shell point and the cross Jacobians between crank and block, written
        out for a translational spring: with ``d = p_j − p_s`` and ``p_s = x_s + Z_t q_b``
        (Z_t: translation rows of the block point's map), ``∂f/∂q_b = kS Z_t``,
        ``∂f/∂w_b = cS Z_t``, ``∂f/∂g_c = −kS A − cS B``, ``∂f/∂v_c = −cS A``. The
        block–block terms are constant (:meth:`constant_jacobian`)."""
        b = self.shell.block
        node, c = self.node, self.node.crank
        _, _, _, A, Bq, Bw, Cq = kin
        if c.free:
            A, Bq, _, _, _, _ = node._extend(t, y, ydot, A, Bq, Cq, Bw,
                                             [(node.x0, node.T)])
        rows, cols_q, cols_w = c.iw_ext, c.iq_ext, c.iw_ext
        F[b.iw] += self._ZtT @ f
        G = np.ascontiguousarray(A.T)
        subtract_product(Jy, rows, b.iq, G, self._kSZ)
        subtract_product(Jy, rows, b.iw, G, self._cSZ)
        subtract_product(Jy, b.iw, cols_q, self._ZtT, self.k * self.S @ A + self.c * self.S @ Bq)
        subtract_product(Jy, b.iw, cols_w, self._ZtT, self.c * self.S @ A)

    def constant_jacobian(self, Jy, Jyd) -> None:
        if self.shell is None:
            return
        b = self.shell.block
        Jy[np.ix_(b.iw, b.iq)] += self._ZtT @ self._kSZ
        Jy[np.ix_(b.iw, b.iw)] += self._ZtT @ self._cSZ

    def outputs(self, t, y, ydot) -> dict[str, float]:
        d, dd = self._relative(t, y, ydot, self.node.kinematics(t, y, ydot))
        f = -self.S @ (self.k * d + self.c * dd)
        return {"force_y": float(f[1]), "force_z": float(f[2])}

    def energy(self, t, y) -> float:
        z = np.zeros_like(y)
        d, _ = self._relative(t, y, z, self.node.kinematics(t, y, z))
        return 0.5 * self.k * float(d @ self.S @ d)


class JournalSpringBatch:
    """All journal springs of one crank (and block) in one compiled call
    (:func:`vengine.components._kernels.journal_springs_batch`): the same terms as the
    members' :meth:`JournalSpring.residual`, summed in a different order (equal to
    rounding). Imposed or free frame."""

    def __init__(self, members):
        self.members = tuple(members)
        s0 = self.members[0]
        self.crank = s0.node.crank
        self.X0 = np.ascontiguousarray([s.node.x0 for s in self.members], dtype=float)
        self.T = np.ascontiguousarray([s.node.T for s in self.members], dtype=float)
        self.K = np.array([s.k for s in self.members], dtype=float)
        self.C = np.array([s.c for s in self.members], dtype=float)
        self.S = np.ascontiguousarray([np.diag(s.S) for s in self.members], dtype=float)
        self.with_shell = s0.shell is not None
        if self.with_shell:
            self.ZT3 = np.ascontiguousarray([s._ZtT for s in self.members], dtype=float)
            b = s0.shell.block
            self.biq = np.asarray(b.iq, dtype=np.int64)
            self.biw = np.asarray(b.iw, dtype=np.int64)
        else:
            self.ZT3 = np.zeros((len(self.members), 6, 3))
            self.biq = self.biw = np.zeros(6, dtype=np.int64)
        # generalised coordinates and rates (a free frame's θ, Ω first)
        self.iq = np.asarray(self.crank.iq_ext, dtype=np.int64)
        self.iw = np.asarray(self.crank.iw_ext, dtype=np.int64)
        self.o = 1 if self.crank.free else 0

    @classmethod
    def build(cls, members):
        crank = members[0].node.crank
        if any(s.node.crank is not crank for s in members):
            return None
        if any(np.count_nonzero(s.S - np.diag(np.diag(s.S))) for s in members):
            return None  # the kernel takes a diagonal S
        if not _twinned(members):
            return None
        return cls(members)

    def residual(self, t, y, ydot, F, Jy, Jyd) -> None:
        if JournalSpring.residual is not _TWIN:  # replaced after the build (tests): the members
            for c in self.members:
                c.residual(t, y, ydot, F, Jy, Jyd)
            return
        th, om, al = self.crank.frame(t, y, ydot)
        journal_springs_batch(float(th), float(om), float(al), y, ydot, self.iq, self.iw, self.o,
                              self.X0, self.T, self.K, self.C, self.S, self.with_shell,
                              self.ZT3, self.biq, self.biw, F, Jy, Jyd)


_TWIN = JournalSpring.residual  # the residual that the group kernel reproduces


def _twinned(members) -> bool:
    """Every member is a plain :class:`JournalSpring` evaluating with its own
    :meth:`JournalSpring.residual` (not a subclass, nothing patched): only then may the group
    kernel stand in for them."""
    return all(type(c) is JournalSpring and "residual" not in vars(c) for c in members) \
        and JournalSpring.residual is _TWIN
