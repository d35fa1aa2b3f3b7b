"""HDF5 file of a reduced body: write atomically, read back without the source model.

Layout (format ``vengine-reduced-body`` version 2; all arrays SI):

    /                attrs: format, format_version, name, rigid_removed, provenance (JSON),
                            damping (JSON)
    /reduced         M, K (r×r), frequencies_hz (r), fixed_interface_hz
    /craig_bampton   K_gen, M_gen (eqs 3–4), N (eq 6, all modes), all_lambda, kept
    /interface       node_ids, coords, dof_node, dof_comp, modes (Φ* rows, n_B×r)
    /rigid           mass_matrix (6×6 about the model origin)
    /recovery        node_ids, coords, dof_node, dof_comp, displacement_modes,
                     velocity_modes (hard link to the same data: u̇ = Φ* q̇*),
                     stress_node, stress_component, stress_modes; attr stress_labels
    /rotation        (version 2) integrals of a spin about the model x axis, in q*:
                     J (scalar), b, c (r), A, K, A_polar, K_polar (r×r)
                     (:class:`vengine.flex.body.RotationIntegrals`)

Version-1 files (no ``/rotation``) are still read, with ``rotation = None``: a crankshaft
run then refuses the rotating-frame terms with a message saying to reduce again (the
full mass matrix they need is not in the file).

The file is written to a temporary file in the destination folder and moved into place
with ``os.replace`` so that readers never see a half-written body.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from vengine.errors import VengineFileError
from vengine.flex.body import Recovery, ReducedBody, RotationIntegrals
from vengine.io import atomic_path

FORMAT = "vengine-reduced-body"
VERSION = 2
_ROT = ("b", "c", "A", "K", "A_polar", "K_polar")


def write_body(body: ReducedBody, path: str | Path) -> Path:
    """Write ``body`` to ``path`` atomically; return the path."""
    path = Path(path)
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        _fill(f, body)
    return path


def _fill(f: h5py.File, b: ReducedBody) -> None:
    f.attrs.update({"format": FORMAT, "format_version": VERSION, "name": b.name,
                    "rigid_removed": b.rigid_removed,
                    "provenance": json.dumps(b.provenance), "damping": json.dumps(b.damping)})
    g = f.create_group("reduced")
    for k in ("M", "K", "frequencies_hz", "fixed_interface_hz"):
        g[k] = getattr(b, k)
    g = f.create_group("craig_bampton")
    for k in ("K_gen", "M_gen", "N", "all_lambda", "kept"):
        g[k] = getattr(b, k)
    g = f.create_group("interface")
    g["node_ids"], g["coords"] = b.interface_nodes, b.interface_coords
    g["dof_node"], g["dof_comp"] = b.interface_dof_node, b.interface_dof_comp
    g["modes"] = b.interface_modes
    f.create_group("rigid")["mass_matrix"] = b.rigid_mass
    r, g = b.recovery, f.create_group("recovery")
    g["node_ids"], g["coords"], g["dof_node"], g["dof_comp"] = (r.node_ids, r.coords,
                                                                r.dof_node, r.dof_comp)
    g["displacement_modes"] = r.displacement
    g["velocity_modes"] = g["displacement_modes"]
    g["stress_node"], g["stress_component"], g["stress_modes"] = (r.stress_node,
                                                                  r.stress_component, r.stress)
    g.attrs["stress_labels"] = json.dumps(list(r.stress_labels))
    if b.rotation is not None:
        g = f.create_group("rotation")
        g["J"] = b.rotation.J
        for k in _ROT:
            g[k] = getattr(b.rotation, k)


def read_body(path: str | Path) -> ReducedBody:
    """Read a reduced body written by :func:`write_body`."""
    path = Path(path)
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise VengineFileError(f"{path}: cannot open as a reduced body ({exc})") from None
    with f:
        if f.attrs.get("format") != FORMAT:
            raise VengineFileError(f"{path}: not a vengine reduced body (format attribute "
                                   f"{f.attrs.get('format')!r})")
        if int(f.attrs["format_version"]) > VERSION:
            raise VengineFileError(f"{path}: format_version {int(f.attrs['format_version'])} "
                                   f"is newer than this vengine reads ({VERSION})")
        try:
            return _parse(f)
        except KeyError as exc:
            raise VengineFileError(f"{path}: reduced body is missing {exc}") from None


def _parse(f: h5py.File) -> ReducedBody:
    a = {k: np.asarray(v) for k, v in f["reduced"].items()}
    c = {k: np.asarray(v) for k, v in f["craig_bampton"].items()}
    i = {k: np.asarray(v) for k, v in f["interface"].items()}
    r = f["recovery"]
    rec = Recovery(dof_node=r["dof_node"][()], dof_comp=r["dof_comp"][()],
                   node_ids=r["node_ids"][()], coords=r["coords"][()],
                   displacement=r["displacement_modes"][()], stress_node=r["stress_node"][()],
                   stress_component=r["stress_component"][()],
                   stress_labels=tuple(json.loads(r.attrs["stress_labels"])),
                   stress=r["stress_modes"][()])
    rot = None
    if "rotation" in f:
        g = f["rotation"]
        rot = RotationIntegrals(J=float(g["J"][()]), **{k: g[k][()] for k in _ROT})
    return ReducedBody(
        name=str(f.attrs["name"]), M=a["M"], K=a["K"], frequencies_hz=a["frequencies_hz"],
        fixed_interface_hz=a["fixed_interface_hz"], K_gen=c["K_gen"], M_gen=c["M_gen"],
        N=c["N"], all_lambda=c["all_lambda"], kept=c["kept"],
        rigid_removed=bool(f.attrs["rigid_removed"]), interface_nodes=i["node_ids"],
        interface_coords=i["coords"], interface_dof_node=i["dof_node"],
        interface_dof_comp=i["dof_comp"], interface_modes=i["modes"],
        rigid_mass=f["rigid"]["mass_matrix"][()], recovery=rec,
        damping=json.loads(f.attrs["damping"]), provenance=json.loads(f.attrs["provenance"]),
        rotation=rot)
