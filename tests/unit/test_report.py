"""``vengine report`` / ``build_report``: files, sections, run table, bad input.

Results files are synthetic (``from_samples``): known orders in the pulley speed, so the
report's numbers can be checked, and no engine needs to run.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from vengine.cli.main import app
from vengine.errors import VengineFileError, VengineInputError
from vengine.results.dataset import concat_speeds, from_samples, write_results

runner = CliRunner()
KINDS = {"crank": "crankshaft", "cyl_1": "crank_slider", "cyl_2": "crank_slider",
         "main_1": "journal_bearing", "main_2": "journal_bearing", "damper": "damper",
         "mount_1": "mount", "mount_2": "mount"}
HASH = "f" * 64
STEP = 4.0  # deg


def synthetic(rpm: float, model_hash: str = HASH, attrs: dict | None = None,
              crank_only: bool = False):
    """One speed: pulley speed with order 3 (largest, grows with speed) and order 1.5.
    ``crank_only``: just the crankshaft channels (fewer figures, a quicker report)."""
    a = np.arange(0.0, 720.0, STEP)
    th = np.radians(a)
    w = rpm * np.pi / 30
    amp3 = 2.0 * rpm / 1000.0
    ch = {
        "crank.pulley_angular_velocity": w + amp3 * np.cos(3 * th) + 0.5 * np.cos(1.5 * th),
        "crank.flywheel_angular_velocity": w + 0.1 * np.cos(3 * th),
        "crank.twist": 1e-3 * np.sin(3 * th),
        "cyl_1.pressure": 1e5 + 140e5 * np.exp(-((a - 5.0) / 25.0) ** 2),
        "cyl_2.pressure": 1e5 + 140e5 * np.exp(-((a - 365.0) / 25.0) ** 2),
        "cyl_1.gas_torque": 800 * np.sin(th) * np.exp(-((a - 20) / 40) ** 2),
        "cyl_2.gas_torque": 800 * np.sin(th) * np.exp(-((a - 380) / 40) ** 2),
        "main_1.force_y": 2e4 * np.cos(th), "main_1.force_z": 3e4 * np.sin(th),
        "main_2.force_y": 4e4 * np.cos(2 * th), "main_2.force_z": 1e4 * np.sin(th),
        "main_1.min_film_thickness": 2e-6 + 1e-6 * np.cos(th),
        "main_2.min_film_thickness": 3e-6 + 1e-6 * np.sin(th),
        "main_1.min_film_angle": a % 360, "main_2.min_film_angle": a % 360,
        "main_1.eccentricity_y": 3e-5 * np.cos(th), "main_1.eccentricity_z": 3e-5 * np.sin(th),
        "main_2.eccentricity_y": 2e-5 * np.cos(th), "main_2.eccentricity_z": 2e-5 * np.sin(th),
        "main_1.eccentricity": np.full(a.size, 0.75), "main_2.eccentricity": np.full(a.size, 0.5),
        "damper.dissipated_power": 150 + 50 * np.cos(3 * th),
        "damper.twist": 2e-3 * np.cos(3 * th),
        "mount_1.force_x": 10 * np.cos(th), "mount_1.force_y": 2000 + 300 * np.cos(3 * th),
        "mount_1.force_z": 50 * np.sin(3 * th),
        "mount_2.force_y": 2000 + 200 * np.cos(3 * th),
    }
    t = a / (6.0 * rpm)
    if crank_only:
        ch = {k: v for k, v in ch.items() if k.startswith("crank.")}
    return from_samples(a, t, ch, KINDS, rpm, model_hash=model_hash,
                        solver_settings={"step_deg": STEP, "rho_inf": 0.8},
                        wall_time_s=rpm / 100, converged=rpm < 2000, cycles=4,
                        attrs={"model": "synthetic twin", **(attrs or {})})


@pytest.fixture(scope="module")
def single(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("res") / "single.nc"
    write_results(synthetic(1800.0), p)
    return p


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> Path:
    p = tmp_path_factory.mktemp("res") / "sweep.nc"
    write_results(concat_speeds([synthetic(n, crank_only=True)
                                 for n in (1000.0, 1500.0, 2000.0, 2500.0)]), p)
    return p


def _png_ok(p: Path) -> bool:
    data = p.read_bytes()
    return data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


@pytest.fixture(scope="module")
def single_report(single, tmp_path_factory):
    from vengine.report import build_report

    return build_report(single, tmp_path_factory.mktemp("out") / "rep")


def test_single_speed_report(single_report):
    rep = single_report
    out = rep.out_dir
    page = rep.html.read_text(encoding="utf-8")
    for sid in ("run", "model", "speed", "twist", "orders", "cylinders", "bearings",
                "mounts", "damper"):
        assert f'id="{sid}"' in page, sid
    assert rep.sections[:2] == ("run", "model")
    assert "order-cuts" not in rep.sections and "campbell" not in rep.sections
    names = {p.name for p in rep.pngs}
    assert {"speed.png", "twist.png", "orders.png", "cylinder_pressure.png", "gas_torque.png",
            "bearing_loads.png", "min_film.png", "mount_forces.png",
            "damper_power.png"} <= names
    assert all(_png_ok(p) for p in rep.pngs)
    # run table: hash, speed, convergence, wall time, settings, version
    assert HASH in page and "synthetic twin" in page and "1800" in page
    assert "step_deg" in page and "rho_inf" in page and "0.1.0" in page
    assert "<td>18</td>" in page  # wall time of the one speed
    # order table: order 3 first, amplitude 2 * 1.8 = 3.6 rad/s; then 1.5 at 0.5 rad/s
    orders = page.split('class="grid orders-table"')[1].split("</table>")[0]
    rows = [r.split("<td>")[1:3] for r in orders.split("<tr>")[2:]]
    assert rows[0][0].startswith("3<") and rows[0][1].startswith("3.6<")
    assert rows[1][0].startswith("1.5<") and rows[1][1].startswith("0.5<")
    # self-contained: plotly.js inline, nothing loaded from elsewhere
    from plotly.offline import get_plotlyjs

    assert not re.search(r"<(script|img|iframe)[^>]*\bsrc=", page) and "<link" not in page
    assert get_plotlyjs()[:200] in page  # the bundle, inline
    assert page.count('class="figure"') == len(rep.pngs)
    assert "model file" in page and "give --model" in page  # no model recorded
    man = json.loads((out / "report.json").read_text())
    assert set(man["files"]) == names | {"report.html", "report.json"}


def test_sweep_report_has_order_cuts_and_campbell(sweep, tmp_path):
    from vengine.report import build_report
    from vengine.results.dataset import read_results

    ds = read_results(sweep)  # concat_speeds keeps the units (the dB reference needs them)
    assert ds.crankshaft_pulley_angular_velocity.attrs["units"] == "rad/s"
    assert ds.speed.attrs["units"] == "rpm"
    rep = build_report(sweep, tmp_path / "rep", png=True, speed_rpm=1500.0)
    assert "order-cuts" in rep.sections and "campbell" in rep.sections
    assert not rep.skipped
    page = rep.html.read_text(encoding="utf-8")
    assert "crank-angle plots at 1500 rpm" in page
    speeds = page.split('class="grid speed-table"')[1].split("</table>")[0]
    assert speeds.count("<tr>") == 5  # header + 4 speeds
    assert "converged</th><td>2 of 4" in page
    assert "<td>70</td>" in page  # total wall time 10 + 15 + 20 + 25 s
    assert _png_ok(tmp_path / "rep" / "order_cuts.png")
    assert _png_ok(tmp_path / "rep" / "campbell.png")


def test_run_up_report_has_its_campbell(tmp_path):
    """A run-up (one speed coordinate, the speed ramping 1000 → 2000 rpm in 1 s): a
    short-time Campbell diagram instead of a steady order spectrum."""
    from vengine.report import build_report

    t = np.linspace(0.0, 1.0, 2001)
    w = (1000.0 + 1000.0 * t) * np.pi / 30
    th = np.cumsum(np.r_[0.0, 0.5 * (w[1:] + w[:-1]) * np.diff(t)])
    ch = {"crank.pulley_angular_velocity": w + 3.0 * np.cos(3 * th),
          "crank.flywheel_angular_velocity": w}
    ds = from_samples(np.degrees(th), t, ch, {"crank": "crankshaft"}, 1500.0,
                      model_hash=HASH, converged=True, cycles=12)
    res = tmp_path / "runup.nc"
    write_results(ds, res)
    rep = build_report(res, tmp_path / "rep")
    assert "run-up" in rep.sections and "orders" not in rep.sections, rep.sections
    assert not rep.skipped
    assert _png_ok(tmp_path / "rep" / "campbell_run_up.png")


def test_unknown_speed_is_refused(single, tmp_path):
    from vengine.report import build_report

    with pytest.raises(VengineInputError, match=r"--speed = 900 rpm .* allowed: 1800 rpm"):
        build_report(single, tmp_path / "rep", speed_rpm=900.0)
    assert not (tmp_path / "rep").exists()


def test_section_that_refuses_data_shows_its_message():
    from vengine.report.sections import Context, build_sections, orders_section

    ds = synthetic(1800.0)
    ds = ds.assign_coords(crank_angle=ds.crank_angle.values ** 1.01)  # unequal steps
    ctx = Context(ds=ds, source="x.nc", speed=1800.0)
    (sec,) = build_sections(ctx, [orders_section])
    assert sec.id == "orders" and not sec.figures and "equal crank-angle steps" in sec.error


@pytest.fixture
def old_report(tmp_path) -> Path:
    out = tmp_path / "rep"
    out.mkdir()
    (out / "report.html").write_text("old page")
    (out / "notes.txt").write_text("mine")
    return out


def _unchanged(out: Path) -> None:
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "report.html"]
    assert (out / "report.html").read_text() == "old page"
    assert not any(p.name.startswith(".rep.") for p in out.parent.iterdir())


def test_missing_file_leaves_out_untouched(old_report, tmp_path):
    r = runner.invoke(app, ["report", str(tmp_path / "nope.nc"), "--out", str(old_report)])
    assert r.exit_code == 2
    assert "does not exist" in r.output and "Traceback" not in r.output
    _unchanged(old_report)


def test_other_format_version_is_refused(old_report, tmp_path):
    ds = synthetic(1800.0)
    ds.attrs["format_version"] = 99
    bad = tmp_path / "v99.nc"
    ds.to_netcdf(bad)  # write_results would refuse it
    r = runner.invoke(app, ["report", str(bad), "--out", str(old_report)])
    assert r.exit_code == 2, r.output
    assert "format_version = 99" in r.output and "reads version 1" in r.output
    _unchanged(old_report)


def test_model_hash_mismatch_is_refused(old_report, tmp_path):
    model = tmp_path / "engine.toml"
    model.write_text("name = 'edited after the run'\n")
    res = tmp_path / "res.nc"
    write_results(synthetic(1800.0, attrs={"model_file": str(model)}), res)
    r = runner.invoke(app, ["report", str(res), "--out", str(old_report)])
    assert r.exit_code == 2, r.output
    assert "model hash ffffffffffffffff" in r.output and "recorded in the results" in r.output
    _unchanged(old_report)
    other = tmp_path / "other.toml"
    other.write_text("name = 'another'\n")
    r = runner.invoke(app, ["report", str(res), "--out", str(old_report), "--model", str(other)])
    assert r.exit_code == 2 and "given with --model" in r.output
    _unchanged(old_report)
    r = runner.invoke(app, ["report", str(res), "--out", str(old_report), "--model",
                            str(tmp_path / "missing.toml")])
    assert r.exit_code == 2 and "missing.toml" in r.output and "does not exist" in r.output
    _unchanged(old_report)
    # --no-model: the report is written without model data
    r = runner.invoke(app, ["report", str(res), "--out", str(old_report), "--no-model",
                            "--no-png"])
    assert r.exit_code == 0, r.output
    assert "(--no-model)" in (old_report / "report.html").read_text()


def test_rebuild_replaces_own_files_keeps_others(single, old_report):
    """Files of the previous report (its report.json) not written again are removed;
    other files stay; names outside the folder in a manifest are never touched."""
    from vengine.report import build_report

    (old_report / "campbell.png").write_bytes(b"old figure")
    (old_report / "report.json").write_text(json.dumps(
        {"files": ["campbell.png", "report.html", "../outside.txt", "report.json"]}))
    (old_report.parent / "outside.txt").write_text("keep")
    build_report(single, old_report, png=False)
    assert not (old_report / "campbell.png").exists()
    assert (old_report / "notes.txt").read_text() == "mine"
    assert (old_report.parent / "outside.txt").read_text() == "keep"
    assert "old page" not in (old_report / "report.html").read_text()
    man = json.loads((old_report / "report.json").read_text())
    assert man["files"] == ["report.html", "report.json"]


def test_matching_model_adds_model_data_and_balancing(tmp_path):
    """The model recorded in the results, with the same hash: key data and balancing."""
    src = Path(__file__).resolve().parents[2] / "examples" / "inline6"
    for name in ("engine.toml", "crankshaft.toml"):
        shutil.copy(src / name, tmp_path / name)
    from vengine.model.engine import load_engine

    m = load_engine(tmp_path / "engine.toml")
    res = tmp_path / "res.nc"
    write_results(synthetic(1800.0, m.model_hash, {"model_file": m.source}), res)
    r = runner.invoke(app, ["report", str(res), "--out", str(tmp_path / "rep"), "--no-modes",
                            "--speed", "1800rpm", "--no-png"])
    assert r.exit_code == 0, r.output
    page = (tmp_path / "rep" / "report.html").read_text()
    model = page.split('class="kv model-table"')[1].split("</table>")[0]
    assert f"{m.cylinders.bore * 1e3:.4g} mm" in model
    assert "-".join(map(str, m.cylinders.firing_order)) in model
    assert f"{m.piston.mass:.4g} kg" in model
    bal = page.split('class="grid balancing-table"')[1].split("</table>")[0]
    rows = {r.split("<td>")[1].split("<")[0]: [c.split("<")[0] for c in r.split("<td>")[2:]]
            for r in bal.split("<tr>")[2:]}
    # an inline-6 has no free 1st/2nd-order forces or moments (round-off shows as 0) and
    # a 6th-order vertical force
    assert rows["1"] == ["0"] * 4 and rows["2"] == ["0"] * 4
    assert float(rows["6"][0]) > 0
    assert "(--no-modes)" in page


def test_run_report_option_helper(tmp_path):
    """``vengine run --report``: the report of the written results, beside them
    (``OUT``'s name + ``_report``) or in ``--report-dir``; nothing without the option."""
    from vengine.cli.run import _report
    from vengine.model.engine import load_engine

    src = Path(__file__).resolve().parents[2] / "examples" / "inline6"
    for name in ("engine.toml", "crankshaft.toml"):
        shutil.copy(src / name, tmp_path / name)
    m = load_engine(tmp_path / "engine.toml")
    res = tmp_path / "r.nc"
    write_results(synthetic(1800.0, m.model_hash, {"model_file": m.source}, crank_only=True),
                  res)
    _report(res, False, None, tmp_path / "engine.toml")
    assert not (tmp_path / "r_report").exists()
    _report(res, False, tmp_path / "elsewhere", tmp_path / "engine.toml")
    page = (tmp_path / "elsewhere" / "report.html").read_text()
    assert "model-table" in page and "modes-table" in page  # modes computed by default
    with pytest.raises(VengineFileError, match="unused.toml"):  # --model must exist
        _report(res, True, None, tmp_path / "unused.toml")
    assert not (tmp_path / "r_report").exists()


def test_unwritable_out_is_a_clear_message(single, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    r = runner.invoke(app, ["report", str(single), "--out", str(blocker / "rep"), "--no-png"])
    assert r.exit_code == 2 and "cannot write there" in r.output, r.output
    assert "Traceback" not in r.output


def test_out_that_is_a_file_is_refused(single, tmp_path):
    from vengine.report import build_report

    f = tmp_path / "rep"
    f.write_text("x")
    with pytest.raises(VengineInputError, match="not a folder"):
        build_report(single, f)
    assert f.read_text() == "x"


# -------------------------------------------------------------------------------------
# the page in a real headless Chromium
# -------------------------------------------------------------------------------------

CHROMIUM = next((p for p in (shutil.which(n) for n in ("chromium", "chromium-browser",
                                                        "google-chrome")) if p), None)
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason="chromium not installed (Debian: apt-get install chromium "
    "chromium-driver); the report page is not checked in a browser")
CONSOLE = re.compile(r":CONSOLE[(:]")


def _start(page: Path, tmp: Path, *args: str) -> subprocess.Popen:
    """Headless Chromium on ``page`` with a fresh profile and no network activity."""
    profile = Path(tempfile.mkdtemp(dir=tmp))
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update",
           "--disable-sync", f"--user-data-dir={profile}", "--enable-logging=stderr", "--v=0",
           "--virtual-time-budget=15000", *args, page.as_uri()]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait(proc: subprocess.Popen) -> subprocess.CompletedProcess:
    try:
        out, err = proc.communicate(timeout=90)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


def _chromium(page: Path, tmp: Path, *args: str) -> subprocess.CompletedProcess:
    return _wait(_start(page, tmp, *args))


@needs_chromium
def test_console_capture_sees_errors(tmp_path):
    """The check below is able to fail: a page with a script error is caught."""
    bad = tmp_path / "bad.html"
    bad.write_text("<html><body><script>no_such_function();</script></body></html>")
    r = _chromium(bad, tmp_path, "--dump-dom")
    assert [ln for ln in r.stderr.splitlines() if CONSOLE.search(ln)], r.stderr[-2000:]


@needs_chromium
def test_page_renders_in_chromium(single_report, tmp_path):
    from PIL import Image

    n_fig = len(single_report.pngs)
    shot = tmp_path / "shot.png"
    dump = _start(single_report.html, tmp_path, "--dump-dom")  # both at once
    snap = _start(single_report.html, tmp_path, "--window-size=1280,2600",
                  f"--screenshot={shot}", "--hide-scrollbars")
    r, r_shot = _wait(dump), _wait(snap)
    assert r.returncode == 0, r.stderr[-2000:]
    console = [ln for ln in r.stderr.splitlines() if CONSOLE.search(ln)]
    assert not console, "console messages:\n" + "\n".join(console)
    dom = r.stdout
    assert dom.count('class="plot-container plotly"') == n_fig
    assert dom.count('class="main-svg"') >= 2 * n_fig
    assert dom.count('class="trace ') >= n_fig  # plotly drew the traces (scatter, bars)
    assert dom.count('class="js-line"') >= n_fig - 1  # lines with their path
    assert shot.is_file(), r_shot.stderr[-2000:]
    img = np.asarray(Image.open(shot).convert("RGB"), dtype=int)
    assert img.shape[:2] == (2600, 1280)
    non_white = np.any(img < 235, axis=2).mean()
    colours = np.unique(img.reshape(-1, 3) // 8, axis=0).shape[0]
    assert non_white > 0.03 and colours > 50, (non_white, colours)
    # trace pixels of plotly's first colour (#636efa) where the speed plot is
    blue = np.all(np.abs(img - np.array([99, 110, 250])) < 40, axis=2)
    assert blue.sum() > 300, blue.sum()
