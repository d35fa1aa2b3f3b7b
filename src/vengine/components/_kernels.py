"""Compiled kernels shared by the crankshaft ports and connectors (hot loop of a run).

Each has a plain-NumPy twin in the calling module (``CrankNode.pose``/``kinematics`` and
the matrix expressions of ``apply_*``); ``tests/unit/components/test_kernels.py`` checks
they agree.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def scatter_generalised(F, Jy, Jyd, iq, iw, G, f, Jq, Jw, Jwd):
    """F[iw] −= G f;  Jy[iw, iq] −= G Jq;  Jy[iw, iw] −= G Jw;  Jyd[iw, iw] −= G Jwd.

    G: (n, m) transposed port map; f: (m,); Jq, Jw, Jwd: (m, n).
    """
    n, m = G.shape
    for a in range(n):
        ra = iw[a]
        acc = 0.0
        for k in range(m):
            acc += G[a, k] * f[k]
        F[ra] -= acc
        for b in range(n):
            s_q = 0.0
            s_w = 0.0
            s_d = 0.0
            for k in range(m):
                g = G[a, k]
                s_q += g * Jq[k, b]
                s_w += g * Jw[k, b]
                s_d += g * Jwd[k, b]
            Jy[ra, iq[b]] -= s_q
            Jy[ra, iw[b]] -= s_w
            Jyd[ra, iw[b]] -= s_d


@njit(cache=True)
def rod_force_c(bore, l, a, m_r, J_r, m_p, d, s, w, sd, wd, sdd, wdd, p_gas):
    """Complex-safe force of con-rod + piston on the crank pin (see crank_slider)."""
    u = w - d
    ud = wd
    udd = wdd
    r = np.sqrt(l * l - u * u)
    sPdd = sdd - (u / r) * udd - l * l * ud * ud / r**3
    rdd = -(u * udd + ud * ud) / r - u * u * ud * ud / r**3
    psidd = udd / r + u * ud * ud / r**3
    Gc = sdd + (a / l) * rdd
    Gn = wdd - (a / l) * udd
    area = 0.25 * np.pi * bore * bore
    Fc = m_p * sPdd + p_gas * area
    Qs = -Fc - m_r * Gc
    Qw = Fc * u / r + m_r * Gc * (a / l) * u / r - m_r * Gn * (1.0 - a / l) - J_r * psidd / r
    return Qs, Qw


@njit(cache=True)
def rod_force_and_derivatives(par, x, p_gas, out_q, out_d):
    """(Q_s, Q_w) into out_q (2,) and ∂(Q_s, Q_w)/∂x (2×6) into out_d by complex step.

    par = (bore, l, a, m_r, J_r, m_p, d); x = (s, w, ṡ, ẇ, s̈, ẅ).
    """
    h = 1e-30
    z = np.empty(6, dtype=np.complex128)
    for k in range(6):
        z[k] = x[k]
    qs, qw = rod_force_c(par[0], par[1], par[2], par[3], par[4], par[5], par[6],
                         z[0], z[1], z[2], z[3], z[4], z[5], p_gas)
    out_q[0] = qs.real
    out_q[1] = qw.real
    for k in range(6):
        z[k] = x[k] + 1j * h
        qs, qw = rod_force_c(par[0], par[1], par[2], par[3], par[4], par[5], par[6],
                             z[0], z[1], z[2], z[3], z[4], z[5], p_gas)
        out_d[0, k] = qs.imag / h
        out_d[1, k] = qw.imag / h
        z[k] = x[k]


@njit(cache=True)
def node_kinematics(th, om, al, x0, T, q, w, wd):
    """Twin of ``CrankNode.kinematics``: p, ṗ, p̈ and the maps A = R T, ∂ṗ/∂q = Ω R S T,
    ∂p̈/∂w = 2Ω R S T, ∂p̈/∂q = (α R S + Ω² R S S) T for a rotation θ about x."""
    c, s = np.cos(th), np.sin(th)
    n = T.shape[1]
    r = x0.copy()
    Tw = np.zeros(3)
    Twd = np.zeros(3)
    for k in range(3):
        for j in range(n):
            r[k] += T[k, j] * q[j]
            Tw[k] += T[k, j] * w[j]
            Twd[k] += T[k, j] * wd[j]
    # R v = (v0, c v1 − s v2, s v1 + c v2); R S v = (0, −s v1 − c v2, c v1 − s v2)
    # R S S v = (0, −c v1 + s v2, −s v1 − c v2)
    p = np.array([r[0], c * r[1] - s * r[2], s * r[1] + c * r[2]])
    RSr = np.array([0.0, -s * r[1] - c * r[2], c * r[1] - s * r[2]])
    RSSr = np.array([0.0, -c * r[1] + s * r[2], -s * r[1] - c * r[2]])
    RTw = np.array([Tw[0], c * Tw[1] - s * Tw[2], s * Tw[1] + c * Tw[2]])
    RSTw = np.array([0.0, -s * Tw[1] - c * Tw[2], c * Tw[1] - s * Tw[2]])
    RTwd = np.array([Twd[0], c * Twd[1] - s * Twd[2], s * Twd[1] + c * Twd[2]])
    pd = RTw + om * RSr
    pdd = RTwd + 2.0 * om * RSTw + al * RSr + om * om * RSSr
    A = np.empty((3, n))
    B = np.empty((3, n))
    C = np.empty((3, n))
    for j in range(n):
        t0, t1, t2 = T[0, j], T[1, j], T[2, j]
        A[0, j] = t0
        A[1, j] = c * t1 - s * t2
        A[2, j] = s * t1 + c * t2
        B[0, j] = 0.0
        B[1, j] = -s * t1 - c * t2
        B[2, j] = c * t1 - s * t2
        C[0, j] = 0.0
        C[1, j] = al * B[1, j] + om * om * (-c * t1 + s * t2)
        C[2, j] = al * B[2, j] + om * om * (-s * t1 - c * t2)
    return p, pd, pdd, A, om * B, 2.0 * om * B, C


@njit(cache=True)
def node_pose(th, om, al, x0, T, Rot, q, w, wd):
    """Twin of ``CrankNode.pose``: translation (x0 + T q) and small rotation (Rot q), both
    turned by R(θ), stacked (6,), with rates, accelerations and the 6×n maps."""
    n = T.shape[1]
    p, pd, pdd, A, Bq, Bw, C = node_kinematics(th, om, al, x0, T, q, w, wd)
    r, rd, rdd, Ar, Brq, Brw, Cr = node_kinematics(th, om, al, np.zeros(3), Rot, q, w, wd)
    z = np.empty(6)
    zd = np.empty(6)
    zdd = np.empty(6)
    Zq = np.empty((6, n))
    Zd_q = np.empty((6, n))
    Zdd_q = np.empty((6, n))
    Zdd_w = np.empty((6, n))
    for k in range(3):
        z[k], z[k + 3] = p[k], r[k]
        zd[k], zd[k + 3] = pd[k], rd[k]
        zdd[k], zdd[k + 3] = pdd[k], rdd[k]
        for j in range(n):
            Zq[k, j], Zq[k + 3, j] = A[k, j], Ar[k, j]
            Zd_q[k, j], Zd_q[k + 3, j] = Bq[k, j], Brq[k, j]
            Zdd_w[k, j], Zdd_w[k + 3, j] = Bw[k, j], Brw[k, j]
            Zdd_q[k, j], Zdd_q[k + 3, j] = C[k, j], Cr[k, j]
    return z, zd, zdd, Zq, Zd_q, Zdd_q, Zdd_w


@njit(cache=True)
def subtract_product(J, rows, cols, G, M):
    """``J[rows, cols] −= G @ M`` without temporaries (G: r×k, M: k×c)."""
    r, k = G.shape
    c = M.shape[1]
    for a in range(r):
        ra = rows[a]
        for b in range(c):
            acc = 0.0
            for j in range(k):
                acc += G[a, j] * M[j, b]
            J[ra, cols[b]] -= acc


# --- batched connectors (one call for all instances of a type; see System) --------------
# Each is the compiled twin of a loop over the members' own ``residual`` (imposed frame):
# ``tests/unit/components/test_batched.py`` checks they agree. The crank–crank Jacobian
# blocks of all members are one product ``G J`` with ``G = [A_1ᵀ … A_Mᵀ]`` (n × 3M) and
# the members' force derivatives stacked (3M × n), scattered once.


@njit(cache=True)
def node_kinematics_into(th, om, al, x0, T, q, w, wd, p, pd, pdd, A, Bq, Bw, C):
    """:func:`node_kinematics` into given buffers (p, ṗ, p̈: (3,); the maps: 3×n)."""
    c, s = np.cos(th), np.sin(th)
    n = T.shape[1]
    r0, r1, r2 = x0[0], x0[1], x0[2]
    tw0 = tw1 = tw2 = 0.0
    td0 = td1 = td2 = 0.0
    for j in range(n):
        t0, t1, t2 = T[0, j], T[1, j], T[2, j]
        r0 += t0 * q[j]
        r1 += t1 * q[j]
        r2 += t2 * q[j]
        tw0 += t0 * w[j]
        tw1 += t1 * w[j]
        tw2 += t2 * w[j]
        td0 += t0 * wd[j]
        td1 += t1 * wd[j]
        td2 += t2 * wd[j]
        A[0, j] = t0
        A[1, j] = c * t1 - s * t2
        A[2, j] = s * t1 + c * t2
        b1 = -s * t1 - c * t2
        b2 = c * t1 - s * t2
        Bq[0, j] = 0.0
        Bq[1, j] = om * b1
        Bq[2, j] = om * b2
        Bw[0, j] = 0.0
        Bw[1, j] = 2.0 * om * b1
        Bw[2, j] = 2.0 * om * b2
        C[0, j] = 0.0
        C[1, j] = al * b1 + om * om * (-c * t1 + s * t2)
        C[2, j] = al * b2 + om * om * (-s * t1 - c * t2)
    p[0] = r0
    p[1] = c * r1 - s * r2
    p[2] = s * r1 + c * r2
    rs1, rs2 = -s * r1 - c * r2, c * r1 - s * r2  # R S r
    rss1, rss2 = -c * r1 + s * r2, -s * r1 - c * r2  # R S S r
    pd[0] = tw0
    pd[1] = (c * tw1 - s * tw2) + om * rs1
    pd[2] = (s * tw1 + c * tw2) + om * rs2
    pdd[0] = td0
    pdd[1] = (c * td1 - s * td2) + 2.0 * om * (-s * tw1 - c * tw2) + al * rs1 + om * om * rss1
    pdd[2] = (s * td1 + c * td2) + 2.0 * om * (c * tw1 - s * tw2) + al * rs2 + om * om * rss2


@njit(cache=True)
def _gather_crank(y, ydot, iq, iw):
    n = iq.shape[0]
    q = np.empty(n)
    w = np.empty(n)
    wd = np.empty(n)
    for j in range(n):
        q[j] = y[iq[j]]
        w[j] = y[iw[j]]
        wd[j] = ydot[iw[j]]
    return q, w, wd


@njit(cache=True)
def _extend_maps(th, om, al, x0, T, q, w, wd, A, Bq, Bw, C, Ae, Bqe, Bwe, Ce, o):
    """Maps over the generalised coordinates: with a free frame (``o = 1``) column 0 holds
    the frame's θ/Ω columns of ``CrankNode._frame_columns`` (``∂p/∂θ = ∂ṗ/∂Ω = ∂p̈/∂Ω̇ =
    RS r``, ``∂ṗ/∂θ``, ``∂p̈/∂θ``, ``∂p̈/∂Ω``), the crank's columns behind it."""
    n = A.shape[1]
    for a in range(3):
        for j in range(n):
            Ae[a, o + j] = A[a, j]
            Bqe[a, o + j] = Bq[a, j]
            Bwe[a, o + j] = Bw[a, j]
            Ce[a, o + j] = C[a, j]
    if o == 0:
        return
    c, s = np.cos(th), np.sin(th)
    r1, r2 = x0[1], x0[2]
    tw1 = tw2 = td1 = td2 = 0.0
    for j in range(n):
        r1 += T[1, j] * q[j]
        r2 += T[2, j] * q[j]
        tw1 += T[1, j] * w[j]
        tw2 += T[2, j] * w[j]
        td1 += T[1, j] * wd[j]
        td2 += T[2, j] * wd[j]
    # R S v = (0, −s v1 − c v2, c v1 − s v2), R S S v = (0, −c v1 + s v2, −s v1 − c v2)
    a1, a2 = -s * r1 - c * r2, c * r1 - s * r2
    ssr1, ssr2 = -c * r1 + s * r2, -s * r1 - c * r2
    stw1, stw2 = -s * tw1 - c * tw2, c * tw1 - s * tw2
    sstw1, sstw2 = -c * tw1 + s * tw2, -s * tw1 - c * tw2
    std1, std2 = -s * td1 - c * td2, c * td1 - s * td2
    Ae[0, 0] = Bqe[0, 0] = Bwe[0, 0] = Ce[0, 0] = 0.0
    Ae[1, 0], Ae[2, 0] = a1, a2
    Bqe[1, 0], Bqe[2, 0] = stw1 + om * ssr1, stw2 + om * ssr2
    Bwe[1, 0], Bwe[2, 0] = 2.0 * stw1 + 2.0 * om * ssr1, 2.0 * stw2 + 2.0 * om * ssr2
    Ce[1, 0] = std1 + 2.0 * om * sstw1 + al * ssr1 - om * om * a1
    Ce[2, 0] = std2 + 2.0 * om * sstw2 + al * ssr2 - om * om * a2


@njit(cache=True)
def _geometric_into(th, x0, T, q, f, g):
    """Free frame: the change of the port map with the state (``CrankNode._geometric``),
    added to ``g`` (n+1, n+1 over θ, q) as ``−(∂Aᵀ/∂g) f``: ``∂Q_θ/∂θ = (R S S r)·f``,
    ``∂Q_θ/∂q = ∂Q_q/∂θ = (R S T)ᵀ f``."""
    c, s = np.cos(th), np.sin(th)
    n = T.shape[1]
    r1, r2 = x0[1], x0[2]
    for j in range(n):
        t1, t2 = T[1, j], T[2, j]
        r1 += t1 * q[j]
        r2 += t2 * q[j]
        gj = (-s * t1 - c * t2) * f[1] + (c * t1 - s * t2) * f[2]
        g[0, 1 + j] += gj
        g[1 + j, 0] += gj
    g[0, 0] += (-c * r1 + s * r2) * f[1] + (-s * r1 - c * r2) * f[2]


@njit(cache=True)
def _scatter_sub(J, rows, cols, K):
    """``J[rows, cols] −= K``."""
    for a in range(rows.shape[0]):
        ra = rows[a]
        for b in range(cols.shape[0]):
            J[ra, cols[b]] -= K[a, b]


@njit(cache=True)
def crank_sliders_batch(th, om, al, y, ydot, iq, iw, o, X0, T, E, PAR, PG, with_block,
                        ARMS, ZT, biw, F, Jy, Jyd):
    """All crank sliders on one crank (``CrankSlider.residual`` for each member k):
    rod force on the pin node (``X0[k]``, ``T[k]``: 3×n) with its Jacobian, and with
    ``with_block`` the liner and head wrench on the block port (``ARMS[k] = (a0×e_n,
    a0×e_c)``, ``ZT[k]``: the port's 6×6 ``Zᵀ``, block velocity rows ``biw``).

    ``E[k]``: rows ``e_c``, ``e_n``; ``PAR[k]`` as :func:`rod_force_and_derivatives`;
    ``PG[k]``: gas pressure. ``iq``, ``iw``: the generalised coordinates and rates, with
    a free frame (``o = 1``) θ and Ω first (the block rows see the crank's columns only,
    as :meth:`CrankSlider.block_wrench`)."""
    ne = iq.shape[0]
    n = ne - o
    M = X0.shape[0]
    iqc, iwc = iq[o:], iw[o:]
    q, w, wd = _gather_crank(y, ydot, iqc, iwc)
    p = np.empty(3)
    pd = np.empty(3)
    pdd = np.empty(3)
    A = np.empty((3, n))
    Bq = np.empty((3, n))
    Bw = np.empty((3, n))
    C = np.empty((3, n))
    Ae = np.empty((3, ne))  # the maps over the generalised coordinates
    Bqe = np.empty((3, ne))
    Bwe = np.empty((3, ne))
    Ce = np.empty((3, ne))
    G = np.empty((ne, 3 * M))  # [A_1ᵀ … A_Mᵀ]
    geo = np.zeros((ne, ne) if o == 1 else (0, 0))  # free frame: geometric terms
    Jq = np.empty((3 * M, ne))  # ∂f/∂p A + ∂f/∂ṗ Bq + ∂f/∂p̈ C, stacked
    Jw = np.empty((3 * M, ne))  # ∂f/∂ṗ A + ∂f/∂p̈ Bw
    Jwd = np.empty((3 * M, ne))  # ∂f/∂p̈ A
    x = np.empty(6)
    Q = np.empty(2)
    D = np.empty((2, 6))
    Df = np.empty((3, 3, 3))  # ∂f/∂(p, ṗ, p̈): Eᵀ D[:, 2i:2i+2] E
    f = np.empty(3)
    dW = np.empty((6, 6))
    Wx = np.empty((6, 6))  # Zᵀ dW: wrench on the block rows, per x
    Wk = np.empty((3, 6, 3))  # (Zᵀ dW)[:, 2i:2i+2] E
    wr = np.empty(6)
    Hq = np.zeros((6, n))  # block rows, summed over the members
    Hw = np.zeros((6, n))
    Hwd = np.zeros((6, n))
    for m in range(M):
        node_kinematics_into(th, om, al, X0[m], T[m], q, w, wd, p, pd, pdd, A, Bq, Bw, C)
        _extend_maps(th, om, al, X0[m], T[m], q, w, wd, A, Bq, Bw, C, Ae, Bqe, Bwe, Ce, o)
        Em = E[m]
        for i in range(2):
            x[i] = Em[i, 0] * p[0] + Em[i, 1] * p[1] + Em[i, 2] * p[2]
            x[2 + i] = Em[i, 0] * pd[0] + Em[i, 1] * pd[1] + Em[i, 2] * pd[2]
            x[4 + i] = Em[i, 0] * pdd[0] + Em[i, 1] * pdd[1] + Em[i, 2] * pdd[2]
        rod_force_and_derivatives(PAR[m], x, PG[m], Q, D)
        for a in range(3):
            f[a] = Q[0] * Em[0, a] + Q[1] * Em[1, a]
        for i in range(3):
            for a in range(3):
                for b in range(3):
                    acc = 0.0
                    for r in range(2):
                        acc += Em[r, a] * (D[r, 2 * i] * Em[0, b] + D[r, 2 * i + 1] * Em[1, b])
                    Df[i, a, b] = acc
        for a in range(3):
            ka = 3 * m + a
            for j in range(ne):
                sq = 0.0
                sw = 0.0
                sd = 0.0
                for b in range(3):
                    sq += Df[0, a, b] * Ae[b, j] + Df[1, a, b] * Bqe[b, j] \
                        + Df[2, a, b] * Ce[b, j]
                    sw += Df[1, a, b] * Ae[b, j] + Df[2, a, b] * Bwe[b, j]
                    sd += Df[2, a, b] * Ae[b, j]
                Jq[ka, j] = sq
                Jw[ka, j] = sw
                Jwd[ka, j] = sd
                G[j, ka] = Ae[a, j]
        # generalised force Q = Aᵀ f on the crank's w rows (and the free frame's Ω row)
        for j in range(ne):
            F[iw[j]] -= Ae[0, j] * f[0] + Ae[1, j] * f[1] + Ae[2, j] * f[2]
        if o == 1:
            _geometric_into(th, X0[m], T[m], q, f, geo)
        if not with_block:
            continue
        # liner reaction L (n-momentum of rod + piston) at the pin height s_P, gas on the head
        bore, l, ag, m_r, d = PAR[m, 0], PAR[m, 1], PAR[m, 2], PAR[m, 3], PAR[m, 6]
        share = m_r * (1.0 - ag / l)
        L = Q[1] + share * x[5]
        u = x[1] - d
        r = np.sqrt(l * l - u * u)
        sP = x[0] + r
        gas = PG[m] * 0.25 * np.pi * bore * bore
        a0n = ARMS[m, 0]
        a0c = ARMS[m, 1]
        for a in range(3):
            wr[a] = -L * Em[1, a] + gas * Em[0, a]
            wr[3 + a] = -L * a0n[a] + gas * a0c[a]
        wr[3] -= L * sP
        for j in range(6):
            dL = D[1, j] + (share if j == 5 else 0.0)
            dsP = 1.0 if j == 0 else (-u / r if j == 1 else 0.0)
            for a in range(3):
                dW[a, j] = -Em[1, a] * dL
                dW[3 + a, j] = -a0n[a] * dL
            dW[3, j] -= sP * dL + L * dsP
        Z = ZT[m]
        for a in range(6):
            acc = 0.0
            for b in range(6):
                acc += Z[a, b] * wr[b]
            F[biw[a]] -= acc
            for j in range(6):
                acc = 0.0
                for b in range(6):
                    acc += Z[a, b] * dW[b, j]
                Wx[a, j] = acc
        for i in range(3):
            for a in range(6):
                for b in range(3):
                    Wk[i, a, b] = Wx[a, 2 * i] * Em[0, b] + Wx[a, 2 * i + 1] * Em[1, b]
        for a in range(6):
            for j in range(n):
                sq = 0.0
                sw = 0.0
                sd = 0.0
                for b in range(3):
                    sq += Wk[0, a, b] * A[b, j] + Wk[1, a, b] * Bq[b, j] + Wk[2, a, b] * C[b, j]
                    sw += Wk[1, a, b] * A[b, j] + Wk[2, a, b] * Bw[b, j]
                    sd += Wk[2, a, b] * A[b, j]
                Hq[a, j] += sq
                Hw[a, j] += sw
                Hwd[a, j] += sd
    Kq = G @ Jq
    if o == 1:
        Kq += geo
    _scatter_sub(Jy, iw, iq, Kq)
    _scatter_sub(Jy, iw, iw, G @ Jw)
    _scatter_sub(Jyd, iw, iw, G @ Jwd)
    if with_block:
        _scatter_sub(Jy, biw, iqc, Hq)
        _scatter_sub(Jy, biw, iwc, Hw)
        _scatter_sub(Jyd, biw, iwc, Hwd)


@njit(cache=True)
def journal_springs_batch(th, om, al, y, ydot, iq, iw, o, X0, T, K, C, S, with_shell, ZT3,
                          biq, biw, F, Jy, Jyd):
    """All linear journal springs on one crank (``JournalSpring.residual`` for each member
    k): ``f = −S (k d + c ḋ)`` on the node (``X0[k]``, ``T[k]``: 3×n), ``S[k]`` the
    diagonal of S; with ``with_shell`` the relative motion to the block point
    (``ZT3[k]``: 6×3, the transposed translation rows ``Z_t`` of its map; block rows
    ``biq``, ``biw``) and ``−f`` on the shell with the cross Jacobians (the block–block
    terms are constant). ``iq``, ``iw``: the generalised coordinates and rates, with a
    free frame (``o = 1``) θ and Ω first."""
    ne = iq.shape[0]
    n = ne - o
    M = X0.shape[0]
    q, w, wd = _gather_crank(y, ydot, iq[o:], iw[o:])
    p = np.empty(3)
    pd = np.empty(3)
    pdd = np.empty(3)
    A = np.empty((3, n))
    Bq = np.empty((3, n))
    Bw = np.empty((3, n))
    Cq = np.empty((3, n))
    Ae = np.empty((3, ne))  # the maps over the generalised coordinates
    Bqe = np.empty((3, ne))
    Bwe = np.empty((3, ne))
    Ce = np.empty((3, ne))
    G = np.empty((ne, 3 * M))  # [A_1ᵀ … A_Mᵀ]
    geo = np.zeros((ne, ne) if o == 1 else (0, 0))  # free frame: geometric terms
    H = np.zeros((6, 3 * M))  # [Z_t,1ᵀ … Z_t,Mᵀ]: the shells' rows
    Jq = np.empty((3 * M, ne))  # ∂f/∂q = −kS A − cS Bq, stacked
    Jw = np.empty((3 * M, ne))  # ∂f/∂w = −cS A
    Kb = np.zeros((3 * M, 6))  # ∂f/∂q_b = kS Z_t
    Cb = np.zeros((3 * M, 6))  # ∂f/∂w_b = cS Z_t
    f = np.empty(3)
    d = np.empty(3)
    dd = np.empty(3)
    for m in range(M):
        node_kinematics_into(th, om, al, X0[m], T[m], q, w, wd, p, pd, pdd, A, Bq, Bw, Cq)
        _extend_maps(th, om, al, X0[m], T[m], q, w, wd, A, Bq, Bw, Cq, Ae, Bqe, Bwe, Ce, o)
        k, c = K[m], C[m]
        for a in range(3):
            d[a] = p[a] - X0[m, a]
            dd[a] = pd[a]
        if with_shell:
            ZtT = ZT3[m]
            for a in range(3):
                for b in range(6):
                    d[a] -= ZtT[b, a] * y[biq[b]]
                    dd[a] -= ZtT[b, a] * y[biw[b]]
        for a in range(3):
            ka = 3 * m + a
            sa = S[m, a]
            f[a] = -sa * (k * d[a] + c * dd[a])
            for j in range(ne):
                Jq[ka, j] = -sa * (k * Ae[a, j] + c * Bqe[a, j])
                Jw[ka, j] = -sa * c * Ae[a, j]
                G[j, ka] = Ae[a, j]
        for j in range(ne):
            F[iw[j]] -= Ae[0, j] * f[0] + Ae[1, j] * f[1] + Ae[2, j] * f[2]
        if o == 1:
            _geometric_into(th, X0[m], T[m], q, f, geo)
        if not with_shell:
            continue
        ZtT = ZT3[m]
        for b in range(6):
            F[biw[b]] += ZtT[b, 0] * f[0] + ZtT[b, 1] * f[1] + ZtT[b, 2] * f[2]
            for a in range(3):
                H[b, 3 * m + a] = ZtT[b, a]
                Kb[3 * m + a, b] = k * S[m, a] * ZtT[b, a]
                Cb[3 * m + a, b] = c * S[m, a] * ZtT[b, a]
    Kq = G @ Jq
    if o == 1:
        Kq += geo
    _scatter_sub(Jy, iw, iq, Kq)
    _scatter_sub(Jy, iw, iw, G @ Jw)
    if with_shell:
        # crank rows through the shell (Aᵀ ∂f/∂(q_b, w_b)), shell rows through the crank
        # (−Z_tᵀ ∂f/∂(q, w))
        _scatter_sub(Jy, iw, biq, G @ Kb)
        _scatter_sub(Jy, iw, biw, G @ Cb)
        _scatter_sub(Jy, biw, iq, -(H @ Jq))
        _scatter_sub(Jy, biw, iw, -(H @ Jw))
