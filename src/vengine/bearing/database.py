"""Force/moment databases: tabulate, store (HDF5), load, verify.

For each width ratio B/D the dimensionless integrals ``(Φ1, Φ2, Θ1, Θ2)`` of the rotation
problem ("D") and of the squeeze problem for approach ("Vp") and separation ("Vm") are
tabulated on a grid ε × γ × δ, with the ε points uniform in ``u = −ln(1−ε)`` (denser as
ε → 1). Seed 000 §2.4: "the computed pressure distributions have to be transferred to
equivalent force systems"; the tables are looked up during the time run.

Symmetries used to save work (and checked by tests against direct solves):

* ``Z → −Z``: ``H(φ, −Z; γ, δ) = H(φ, Z; −γ, −δ)`` (both gap forms), so
  Φ(−γ, −δ) = Φ(γ, δ) and Θ(−γ, −δ) = −Θ(γ, δ) — for every problem.
* The squeeze right-hand side ``cos φ`` is even in φ, and ``H(−φ, Z; γ, δ) =
  H(φ, Z; γ, −δ)``: for "Vp"/"Vm", Φ2, Θ2 are odd and Φ1, Θ1 even in δ.

Tables are built in parallel on all cores (a process pool) and written atomically, with
the grid, conventions, solver settings, a format version and a SHA-256 checksum.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vengine import __version__
from vengine.bearing.reynolds import ReynoldsSettings, solve
from vengine.bearing.tables import PROBLEMS, SCALE_EXPONENT, BearingTables
from vengine.errors import VengineFileError, VengineInputError, check_range
from vengine.io import atomic_path

FORMAT = "vengine-bearing-database"
FORMAT_VERSION = 1
CONVENTIONS = (
    "docs/bearing-conventions.md: phi from max film in the direction of effective rotation; "
    "Z=2z/B; H=(1+eps cos phi)(1-gamma Z cos phi-delta Z sin phi) (film='papers'); "
    "tables (eps,gamma,delta,4) = (Phi1,Phi2,Theta1,Theta2)*(1-eps^2)^k, k=2 (D), 2.5 (Vp,Vm); "
    "Phi=-int int Pi (cos,sin) dphi dZ, Theta=-int int Pi Z (cos,sin) dphi dZ; "
    "F=eta*w/psi^2*D*B/4*Phi, M=eta*w/psi^2*D*B/4*(B/2)*Theta; Reynolds cavitation, cyclic"
)
_PROBLEM_OF = {"D": "rotation", "Vp": "squeeze+", "Vm": "squeeze-"}


@dataclass(frozen=True)
class DatabaseGrid:
    """Tabulation grid; ε uniform in −ln(1−ε) from 0 to ``eps_max``."""

    eps: tuple[float, ...]
    gamma: tuple[float, ...]
    delta: tuple[float, ...]

    @classmethod
    def default(
        cls, n_eps: int = 30, eps_max: float = 0.97, n_gamma: int = 9, n_delta: int = 9,
        tilt_max: float = 0.6, gamma_max: float | None = None, delta_max: float | None = None,
    ) -> DatabaseGrid:
        """Uniform tilt grids on ``[−gamma_max, gamma_max]``, ``[−delta_max, delta_max]``
        (both ``tilt_max`` unless given); the film stays open on the whole grid if
        ``gamma_max² + delta_max² < 1`` (``|γ cos φ + δ sin φ| < 1``)."""
        check_range("eps_max", eps_max, 0.0, 0.995, low_open=True)
        gm = tilt_max if gamma_max is None else gamma_max
        dm = tilt_max if delta_max is None else delta_max
        if gamma_max is None and delta_max is None:
            check_range("tilt_max", tilt_max, 0.0, 1.0 / np.sqrt(2.0), high_open=True)
        check_range("gamma_max", gm, 0.0, 1.0, high_open=True)
        check_range("delta_max", dm, 0.0, 1.0, high_open=True)
        if gm**2 + dm**2 >= 1.0:
            raise VengineInputError(f"gamma_max = {gm:g}, delta_max = {dm:g}: need "
                                    "gamma_max² + delta_max² < 1 (the film closes)")
        if n_eps < 4:
            raise VengineInputError(f"n_eps = {n_eps}: need at least 4 points")
        for name, n in (("n_gamma", n_gamma), ("n_delta", n_delta)):
            if n < 1 or n % 2 == 0:
                raise VengineInputError(
                    f"{name} = {n}: must be odd (1, or 3 and more) so that 0 is a grid point"
                )
        u = np.linspace(0.0, -np.log1p(-eps_max), n_eps)
        eps = -np.expm1(-u)
        g = np.linspace(-gm, gm, n_gamma) if n_gamma > 1 else np.zeros(1)
        d = np.linspace(-dm, dm, n_delta) if n_delta > 1 else np.zeros(1)
        return cls(tuple(eps), tuple(g), tuple(d))

    @classmethod
    def engine(cls) -> DatabaseGrid:
        """Grid of the databases built on demand for engine runs (main and big-end
        bearings, :func:`vengine.components.journal_bearing.cached_database`).

        Crank bending tilts journals and pins by up to ~1 mrad (examples/inline6/
        NOTES.md), mostly in the plane of the load, i.e. in γ, which carries the factor
        1/(1−ε): at firing γ reaches 0.6–1 (γ = 1 is a closed edge film). So γ is
        tabulated to 0.9 — the old ±0.15 steps up to 0.6, then 0.72, 0.82, 0.9 (the
        tables steepen towards γ = 1; cubic interpolation error along γ ≤ 0.25 % of |Φ|
        at ε = 0.5–0.93, B/D = 0.37, against direct solves) — and δ (no 1/(1−ε); seen
        ≤ 0.3) to 0.4: 0.9² + 0.4² = 0.97 < 1, the film stays open on the whole grid.
        ε: 30 points to 0.97 as :meth:`default`."""
        base = cls.default()
        half = (0.15, 0.30, 0.45, 0.60, 0.72, 0.82, 0.90)
        g = tuple(-x for x in reversed(half)) + (0.0,) + half
        d = tuple(np.linspace(-0.4, 0.4, 7))
        return cls(base.eps, g, d)

    @property
    def shape(self) -> tuple[int, int, int]:
        return (len(self.eps), len(self.gamma), len(self.delta))


def _solve_point(args: tuple[float, float, float, float, str, ReynoldsSettings]) -> np.ndarray:
    eps, gamma, delta, ratio, problem, settings = args
    sol = solve(eps, gamma, delta, ratio, _PROBLEM_OF[problem], "reynolds", settings)
    return sol.integrals() * (1.0 - eps**2) ** SCALE_EXPONENT[problem]


def _tasks(grid: DatabaseGrid, ratio: float, s: ReynoldsSettings):
    """Independent solves: γ ≥ 0 half for D; γ ≥ 0, δ ≥ 0 quarter for Vp/Vm."""
    g, d = np.asarray(grid.gamma), np.asarray(grid.delta)
    ng, nd = g.size, d.size
    tasks, where = [], []
    for prob in PROBLEMS:
        for ie, e in enumerate(grid.eps):
            for ig in range(ng // 2, ng):
                for idl in range(0 if prob == "D" else nd // 2, nd):
                    tasks.append((float(e), float(g[ig]), float(d[idl]), ratio, prob, s))
                    where.append((prob, ie, ig, idl))
    return tasks, where


def _fill_symmetric(t: np.ndarray, problem: str) -> None:
    """Complete a table from its computed part by the symmetries of the module docstring."""
    ng, nd = t.shape[1], t.shape[2]
    if problem != "D":
        for idl in range(nd // 2):
            src = t[:, :, nd - 1 - idl]
            t[:, :, idl, 0] = src[..., 0]
            t[:, :, idl, 1] = -src[..., 1]
            t[:, :, idl, 2] = src[..., 2]
            t[:, :, idl, 3] = -src[..., 3]
    for ig in range(ng // 2):
        src = t[:, ng - 1 - ig, ::-1]
        t[:, ig, :, :2] = src[..., :2]
        t[:, ig, :, 2:] = -src[..., 2:]


def build_tables(
    width_ratio: float, grid: DatabaseGrid, settings: ReynoldsSettings | None = None,
    workers: int | None = None, progress: Any = None,
) -> BearingTables:
    """Tabulate one width ratio (see :func:`build_database`)."""
    return build_database([width_ratio], grid, settings, workers, progress)[0]


def build_database(
    width_ratios: Sequence[float], grid: DatabaseGrid, settings: ReynoldsSettings | None = None,
    workers: int | None = None, progress: Any = None,
) -> list[BearingTables]:
    """Tabulate every width ratio on ``grid`` in a process pool (all cores by default).

    ``progress`` may be a ``rich.progress.Progress``; a task bar is added to it.
    """
    s = (settings or ReynoldsSettings()).validate()
    if s.boundary != "cyclic":
        raise VengineInputError("database tables use boundary = 'cyclic' (seed 000 eq 27)")
    for r in width_ratios:
        check_range("width_ratio B/D", r, 0.0, None, low_open=True)
    gm, dm = abs(np.asarray(grid.gamma)).max(), abs(np.asarray(grid.delta)).max()
    if gm**2 + dm**2 >= 1.0:
        raise VengineInputError(f"tilt grid |gamma| <= {gm:g}, |delta| <= {dm:g}: need "
                                "gamma_max² + delta_max² < 1 (the film closes)")
    all_tasks, all_where = [], []
    for k, r in enumerate(width_ratios):
        tasks, where = _tasks(grid, float(r), s)
        all_tasks += tasks
        all_where += [(k,) + w for w in where]
    n_workers = workers or os.cpu_count() or 1
    if multiprocessing.current_process().daemon:
        # a daemonic process (a Dask or multiprocessing worker) may not start children:
        # build serially there (a sweep builds its databases in the driver beforehand)
        n_workers = 1
    bar = progress.add_task("bearing database", total=len(all_tasks)) if progress else None
    out = [{p: np.full(grid.shape + (4,), np.nan) for p in PROBLEMS} for _ in width_ratios]
    chunk = max(1, len(all_tasks) // (n_workers * 16))
    if n_workers == 1:
        results = map(_solve_point, all_tasks)
        _collect(results, all_where, out, progress, bar)
    else:
        with ProcessPoolExecutor(max_workers=n_workers) as pool:
            results = pool.map(_solve_point, all_tasks, chunksize=chunk)
            _collect(results, all_where, out, progress, bar)
    tables = []
    for k, r in enumerate(width_ratios):
        for p in PROBLEMS:
            _fill_symmetric(out[k][p], p)
        tables.append(BearingTables(
            width_ratio=float(r), eps=np.asarray(grid.eps), gamma=np.asarray(grid.gamma),
            delta=np.asarray(grid.delta), tables=out[k], film=s.film, settings=asdict(s),
        ))
    return tables


def _collect(results, where, out, progress, bar) -> None:
    for (k, prob, ie, ig, idl), val in zip(where, results, strict=True):
        out[k][prob][ie, ig, idl] = val
        if progress is not None:
            progress.advance(bar)


# --------------------------------------------------------------------------- storage
def _checksum(t: BearingTables) -> str:
    h = hashlib.sha256()
    for a in (t.eps, t.gamma, t.delta, *(t.tables[p] for p in PROBLEMS)):
        h.update(np.ascontiguousarray(a, dtype="<f8").tobytes())
    h.update(f"{t.width_ratio:.17g}|{t.film}".encode())
    return h.hexdigest()


def save_database(path: str | os.PathLike[str], tables: Sequence[BearingTables]) -> None:
    """Write tables to one HDF5 file, atomically (temporary file, then rename)."""
    import h5py

    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        f.attrs["format"] = FORMAT
        f.attrs["format_version"] = FORMAT_VERSION
        f.attrs["vengine_version"] = __version__
        f.attrs["conventions"] = CONVENTIONS
        for k, t in enumerate(sorted(tables, key=lambda t: t.width_ratio)):
            grp = f.create_group(f"width_ratio_{k}")
            grp.attrs["width_ratio"] = t.width_ratio
            grp.attrs["film"] = t.film
            grp.attrs["settings"] = json.dumps(t.settings)
            grp.attrs["checksum"] = _checksum(t)
            for name in ("eps", "gamma", "delta"):
                grp.create_dataset(name, data=getattr(t, name))
            for p in PROBLEMS:
                grp.create_dataset(p, data=t.tables[p])


def load_database(path: str | os.PathLike[str]) -> list[BearingTables]:
    """Read and verify a database file (format, version, checksum); no code is executed."""
    import h5py

    p = Path(path)
    if not p.is_file():
        raise VengineFileError(f"bearing database {p}: file not found")
    try:
        f = h5py.File(p, "r")
    except OSError as exc:
        raise VengineFileError(f"bearing database {p}: not a readable HDF5 file ({exc})") from None
    with f:
        if f.attrs.get("format") != FORMAT:
            raise VengineFileError(
                f"bearing database {p}: format {f.attrs.get('format')!r}, expected {FORMAT!r}"
            )
        ver = int(f.attrs.get("format_version", -1))
        if ver != FORMAT_VERSION:
            raise VengineFileError(
                f"bearing database {p}: format_version = {ver}, this vengine reads "
                f"version {FORMAT_VERSION}; rebuild it with 'vengine bearing database'"
            )
        out = []
        for name in sorted(f.keys()):
            grp = f[name]
            try:
                t = BearingTables(
                    width_ratio=float(grp.attrs["width_ratio"]),
                    eps=grp["eps"][()], gamma=grp["gamma"][()], delta=grp["delta"][()],
                    tables={q: grp[q][()] for q in PROBLEMS}, film=str(grp.attrs["film"]),
                    settings=json.loads(grp.attrs["settings"]),
                )
                stored = str(grp.attrs["checksum"])
            except (KeyError, ValueError, OSError) as exc:
                raise VengineFileError(f"bearing database {p}, group {name}: {exc}") from None
            if _checksum(t) != stored:
                raise VengineFileError(
                    f"bearing database {p}, group {name}: checksum mismatch (file corrupted "
                    "or edited); rebuild it"
                )
            out.append(t)
    if not out:
        raise VengineFileError(f"bearing database {p}: holds no tables")
    return out


def tables_for(tables: Sequence[BearingTables], width_ratio: float, rtol: float = 1e-6
               ) -> BearingTables:
    """The tables of ``width_ratio``: an exact match, or linear interpolation in B/D
    between the two neighbouring tables (same grid). Outside the covered B/D range:
    an error naming the range."""
    ts = sorted(tables, key=lambda t: t.width_ratio)
    ratios = np.array([t.width_ratio for t in ts])
    hit = np.flatnonzero(np.isclose(ratios, width_ratio, rtol=rtol, atol=0.0))
    if hit.size:
        return ts[int(hit[0])]
    if not (ratios[0] < width_ratio < ratios[-1]):
        raise VengineInputError(
            f"bearing width ratio B/D = {width_ratio:g} is not covered by the database "
            f"(B/D from {ratios[0]:g} to {ratios[-1]:g})"
        )
    k = int(np.searchsorted(ratios, width_ratio))
    a, b = ts[k - 1], ts[k]
    if a.eps.shape != b.eps.shape or not (np.allclose(a.eps, b.eps)
                                          and np.allclose(a.gamma, b.gamma)
                                          and np.allclose(a.delta, b.delta)):
        raise VengineInputError("database tables of neighbouring B/D use different grids")
    w = (width_ratio - a.width_ratio) / (b.width_ratio - a.width_ratio)
    mixed = {p: (1 - w) * a.tables[p] + w * b.tables[p] for p in PROBLEMS}
    return BearingTables(width_ratio, a.eps, a.gamma, a.delta, mixed, a.film, a.settings)
