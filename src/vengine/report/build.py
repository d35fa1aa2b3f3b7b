"""``build_report``: PNG figures and one self-contained HTML page from a results file.

Everything is checked and built before anything in ``out_dir`` changes: the results file
(format version), the model (``model_path``, or the ``model_file`` recorded in the
results if it still exists) and its hash against the results' ``model_hash``. The files
are written into a temporary folder beside ``out_dir`` and then moved in one by one
(each an atomic rename); files of a previous report listed in its ``report.json`` and not
written again are removed, anything else in ``out_dir`` is left alone.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vengine.errors import VengineFileError, VengineInputError
from vengine.report.sections import SECTIONS, Context, build_sections

MANIFEST = "report.json"
PAGE = "report.html"


@dataclass(frozen=True)
class Report:
    out_dir: Path
    html: Path
    pngs: tuple[Path, ...]
    sections: tuple[str, ...]
    skipped: dict[str, str]  # section id → why it shows no plots
    seconds: float


def _file_hash(path: Path) -> str:
    try:
        return hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError as exc:
        raise VengineFileError(f"{path}: cannot read the model file ({exc.strerror})") from None


def _load_model(ds, results: Path, model_path: Path | None, use_model: bool):
    """(model or None, note). Refuses a model whose hash differs from the results'."""
    from vengine.model.engine import load_engine

    want = str(ds.attrs.get("model_hash", ""))
    if not use_model:
        return None, "model data not shown (--no-model)"
    if model_path is None:
        rec = str(ds.attrs.get("model_file", ""))
        if not rec:
            return None, "the results record no model file; give --model to show its data"
        if not Path(rec).is_file():
            return None, (f"model file {rec} recorded in the results does not exist; give "
                          "--model to show its data")
        path, how = Path(rec), "recorded in the results"
    else:
        path, how = Path(model_path), "given with --model"
        if not path.is_file():
            raise VengineFileError(f"--model {str(path)!r}: model file does not exist")
    got = _file_hash(path)
    if got != want:
        raise VengineFileError(
            f"{results}: results belong to model hash {want[:16]}…, but the model file "
            f"{path} ({how}) has hash {got[:16]}… — it was changed after the run or is "
            "another model; rerun, pass the matching model with --model, or --no-model")
    return load_engine(path), f"model file {path} ({how}), hash matches"


def _trace_speed(ds, speed: float | None) -> float:
    speeds = np.asarray(ds.speed.values, dtype=float)
    if speeds.size == 0:
        raise VengineFileError("results hold no speeds")
    if speed is not None:
        i = np.flatnonzero(np.isclose(speeds, speed, rtol=0, atol=1e-6))
        if i.size == 0:
            raise VengineInputError(f"--speed = {speed:g} rpm is not in the results; allowed: "
                                    f"{', '.join(f'{s:g}' for s in speeds)} rpm")
        return float(speeds[i[0]])
    ok = [i for i in range(speeds.size)
          if "run_error" not in ds or not str(ds.run_error.values[i])]
    return float(speeds[ok[-1] if ok else -1])


def _modes(model, enabled: bool):
    if model is None or not enabled:
        return None, "" if model is None else "linear modes not computed (--no-modes)"
    from vengine.analysis.modes import linear_modes
    from vengine.build import build_engine

    try:
        return linear_modes(build_engine(model), max_frequency_hz=1000.0), ""
    except (VengineInputError, ValueError, RuntimeError) as exc:
        return None, f"linear modes not available: {exc}"


def _install(tmp: Path, out: Path, names: list[str]) -> None:
    """Move the built files into ``out``; drop files of the old report not rebuilt."""
    out.mkdir(parents=True, exist_ok=True)
    old: list[str] = []
    man = out / MANIFEST
    if man.is_file():
        with contextlib.suppress(OSError, ValueError, TypeError):
            old = [str(n) for n in json.loads(man.read_text()).get("files", [])]
    for n in names:
        os.replace(tmp / n, out / n)
    for n in set(old) - set(names) - {MANIFEST}:
        p = out / n
        if p.parent == out and p.is_file():  # only plain names of the old manifest
            p.unlink()


def build_report(results_path: str | os.PathLike[str], out_dir: str | os.PathLike[str],
                 *, model_path: str | os.PathLike[str] | None = None, use_model: bool = True,
                 speed_rpm: float | None = None, modes: bool = True, png: bool = True,
                 title: str | None = None) -> Report:
    """Write ``report.html`` (self-contained) and PNG figures of a results file.

    ``model_path``: the engine model the results came from (default: the ``model_file``
    recorded in the results, when it exists); its hash must match. ``speed_rpm``: the
    speed of the crank-angle plots (default: the highest speed without a run error).
    ``modes``: compute the model's linear modes for the model table and the Campbell
    diagram (needs building the engine, a few seconds).
    """
    from vengine.results.dataset import read_results

    t0 = time.perf_counter()
    results = Path(results_path)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise VengineInputError(f"--out {str(out)!r} exists and is not a folder")
    ds = read_results(results)
    model, note = _load_model(ds, results, None if model_path is None else Path(model_path),
                              use_model)
    ctx = Context(ds=ds, source=str(results), model=model, model_note=note,
                  speed=_trace_speed(ds, speed_rpm))
    ctx.modes, ctx.modes_note = _modes(model, modes)
    sections = build_sections(ctx, SECTIONS)

    from vengine.report.html import render_page

    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
    except OSError as exc:
        raise VengineFileError(f"--out {str(out)!r}: cannot write there ({exc})") from None
    try:
        names: list[str] = []
        png_names: dict[str, str] = {}
        if png:
            for s in sections:
                for f in s.figures:
                    fig = f.png()
                    fname = f"{f.name}.png"
                    fig.savefig(tmp / fname, dpi=110)
                    names.append(fname)
                    png_names[f.name] = fname
        head = title or f"vengine report: {ds.attrs.get('model', results.name)}"
        sub = (f"{results.name} — speeds {', '.join(f'{s:g}' for s in ctx.speeds)} rpm — "
               f"crank-angle plots at {ctx.speed:g} rpm")
        (tmp / PAGE).write_text(render_page(head, sub, sections, png_names), encoding="utf-8")
        names.append(PAGE)
        skipped = {s.id: s.error for s in sections if s.error}
        manifest = {"results": str(results), "model_hash": ds.attrs.get("model_hash", ""),
                    "sections": [s.id for s in sections], "skipped": skipped,
                    "files": [*names, MANIFEST]}
        (tmp / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")
        _install(tmp, out, [*names, MANIFEST])
    except OSError as exc:
        raise VengineFileError(f"--out {str(out)!r}: cannot write the report ({exc})") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return Report(out, out / PAGE, tuple(out / n for n in names if n.endswith(".png")),
                  tuple(s.id for s in sections), skipped, time.perf_counter() - t0)
