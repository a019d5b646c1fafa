"""The HTML report: every part present, self-contained, bad folders, and a real browser.

The run folders are built once per session (a dlm closed-loop run takes seconds): the two
Theodorsen cases and the full-scale closed-loop dlm case, each with ``run --report --arrays``
(the page from the run in memory, and the arrays a later ``aeroscale report`` reads).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from aeroscale.cli import main
from tests.conftest import CASES, share_fits
from tests.test_cli import _cli

FAST = {
    "hodges-pierce": CASES / "textbook" / "hodges_pierce.toml",
    "incompressible": CASES / "presente2001" / "incompressible.toml",
}
CONTROL = CASES / "presente2001" / "full_scale_control.toml"


def _run(case: Path, folder: Path) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(["run", str(case), "-o", str(folder), "--no-record", "--arrays", "--report"])
    assert exit_info.value.code == 0


class _Runs(dict[str, Path]):
    """Run folders with report.html, by name, each run when first asked for (the closed-loop
    one costs most of this file's time, and only slow-marked tests use it)."""

    def __init__(self, base: Path) -> None:
        super().__init__()
        self.base = base

    def __missing__(self, name: str) -> Path:
        with pytest.MonkeyPatch.context() as patch:
            share_fits(patch)  # tests/conftest.py: one table of fits per case a session
            _run({**FAST, "control": CONTROL}[name], self.base / name)
        self[name] = self.base / name
        return self[name]


@pytest.fixture(scope="session")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Run folders with report.html, by name."""
    return _Runs(tmp_path_factory.mktemp("report-runs"))


def _self_contained(page: str) -> None:
    """No reference to anything outside the page: no external src/href, no script files."""
    assert not re.search(r"""(src|href)\s*=\s*["'](?!#|data:)""", page), "external reference"
    assert "<link" not in page and "<script" not in page and "@import" not in page
    assert "url(http" not in page


@pytest.mark.slow  # the closed-loop dlm run with --report
def test_run_report_has_every_part(runs):
    page = (runs["control"] / "report.html").read_text()
    _self_contained(page)
    for text in (
        "presente2001-full-scale-control",
        "mass ratio m/(πρb²)",  # the inputs table, nondimensional and SI
        "77.86 kg/m",
        "[controller]",  # providers and settings
        "cases/presente2001/full_scale.toml",  # the file chain
        "kn EAS",
        "Stability margins at each speed ratio",
        "Kalman estimates",
        "presente2001/full_scale_control.toml -o ",  # the command that made the run
        "case.resolved.toml",
    ):
        assert text in page, text
    # figures: V-g/V-f, root locus, RFA fit, closed-loop locus, margins, Nyquist,
    # 3 simulations, 1 Kalman
    assert page.count("<svg") == 10
    assert "Not in this report" not in page  # nothing missing in a complete run
    assert "M = 0.000" not in page


def test_open_loop_report_says_what_is_missing(runs):
    page = (runs["incompressible"] / "report.html").read_text()
    assert page.count("<svg") == 3
    assert "No closed loop in this run" in page and "No simulations in this run" in page
    assert "Mach-independent aerodynamics" in page and "M = 0.000" not in page
    assert "A single case file" not in page  # incompressible.toml extends full_scale.toml
    two_dof = (runs["hodges-pierce"] / "report.html").read_text()
    assert "A single case file (no <code>extends</code>)" in two_dof
    assert "x_β" not in two_dof  # no flap rows for a pitch–plunge section


FIGURES = re.compile(r"<svg.*?</svg>", re.S)


@pytest.mark.slow  # ten figures drawn twice over a closed-loop run's arrays: ~20 s CPU
def test_report_from_the_stored_arrays_draws_the_run(runs, tmp_path, capsys, monkeypatch):
    """``aeroscale report`` on a folder with ``arrays.parquet`` runs no analysis and draws
    the figures ``run --report`` drew from the run in memory, byte for byte (SVG ids are
    salted by a fixed string): every figure family (loci, RFA, closed loop, simulations,
    Kalman estimates) is rebuilt from the file exactly."""
    import aeroscale.engine

    def no_run(*args, **kwargs):
        raise AssertionError("the report reran the case")

    monkeypatch.setattr(aeroscale.engine, "run", no_run)
    out = tmp_path / "again.html"
    code, stdout, err = _cli(["report", str(runs["control"]), "-o", str(out)], capsys)
    assert code == 0 and str(out) in stdout, err
    again, first = out.read_text(), (runs["control"] / "report.html").read_text()
    assert len(FIGURES.findall(first)) == 10
    assert FIGURES.findall(again) == FIGURES.findall(first)
    assert "recomputed" not in again
    # the margins and the Nyquist plot of each loop (its stored frequency responses)
    for name in ("margins", "nyquist"):
        assert f'id="fig-{name}"' in first and f'id="fig-{name}"' in again
    # the fit table is computed by run --report only; the folder's page says where it is
    assert "Approximations compared" in first and "is not stored in the folder" not in first
    assert "Approximations compared" not in again and "is not stored in the folder" in again


def test_report_command_recomputes_a_folder_without_arrays(runs, tmp_path, capsys):
    """A folder without ``arrays.parquet`` (an older aeroscale, ``--no-record``) is
    recomputed from its resolved case, says so, and gives the same figures."""
    folder = tmp_path / "old"
    shutil.copytree(runs["incompressible"], folder)
    (folder / "arrays.parquet").unlink()
    out = tmp_path / "again.html"
    code, stdout, _ = _cli(["report", str(folder), "-o", str(out)], capsys)
    assert code == 0 and str(out) in stdout
    again, first = out.read_text(), (runs["incompressible"] / "report.html").read_text()
    assert "no arrays.parquet in the folder" in again
    assert FIGURES.findall(again) == FIGURES.findall(first)


# --- bad input -------------------------------------------------------------------------------


def test_not_a_folder_or_not_a_run(tmp_path, capsys):
    code, _, err = _cli(["report", str(tmp_path / "nowhere")], capsys)
    assert code == 4 and "no such folder" in err and "Traceback" not in err
    (tmp_path / "file.txt").write_text("x")
    code, _, err = _cli(["report", str(tmp_path / "file.txt")], capsys)
    assert code == 4 and "is a file" in err
    (tmp_path / "empty").mkdir()
    code, _, err = _cli(["report", str(tmp_path / "empty")], capsys)
    assert code == 4 and "not an aeroscale run, study or similarity folder" in err
    assert not (tmp_path / "empty" / "report.html").exists()


def test_output_is_a_folder(runs, tmp_path, capsys):
    code, _, err = _cli(["report", str(runs["incompressible"]), "-o", str(tmp_path)], capsys)
    assert code == 4 and "is a folder" in err


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{", "results.json:1: not valid JSON"),
        ("[1, 2]", "results.json: expected an object, got an array"),
        ('{"hello": 1}', "not an aeroscale results document"),
    ],
)
def test_unreadable_results(tmp_path, capsys, content, message):
    (tmp_path / "results.json").write_text(content)
    code, _, err = _cli(["report", str(tmp_path)], capsys)
    # exit 4: the folder named on the command line is not an aeroscale output (not a case)
    assert code == 4 and message in err and "Traceback" not in err
    assert not (tmp_path / "report.html").exists()


@pytest.mark.slow  # the closed-loop dlm run with --report
def test_older_results_without_resolved_case(runs, tmp_path, capsys):
    """An older document (no software version, no scales) and no resolved case: the tables
    that exist are shown, the rest is named."""
    folder = tmp_path / "old"
    folder.mkdir()
    document = json.loads((runs["control"] / "results.json").read_text())
    for key in ("software", "scales", "simulations"):
        del document[key]
    (folder / "results.json").write_text(json.dumps(document))
    code, _, err = _cli(["report", str(folder)], capsys)
    assert code == 0, err
    page = (folder / "report.html").read_text()
    assert "records no software version" in page
    assert "no case.resolved.toml: the case table and the figures cannot be shown" in page
    assert "no reference scales" in page and "no simulations" in page
    assert "Stability margins at each speed ratio" in page  # the closed loop still shown
    assert "<svg" not in page


def test_resolved_case_that_no_longer_runs(runs, tmp_path, capsys):
    folder = tmp_path / "broken"
    shutil.copytree(runs["incompressible"], folder)
    (folder / "arrays.parquet").unlink()
    resolved = folder / "case.resolved.toml"
    resolved.write_text(resolved.read_text().replace("schema = 1", "schema = 99"))
    code, _, err = _cli(["report", str(folder)], capsys)
    assert code == 0, err
    page = (folder / "report.html").read_text()
    assert "the figures need the resolved case to run again, and it failed" in page
    assert "flutter" in page and "<svg" not in page


# --- a real browser --------------------------------------------------------------------------

#: Appended to a copy of the page: marks each figure's rendered size and any script error.
PROBE = """<script>
window.__errors = [];
window.addEventListener('error', function (e) { window.__errors.push(String(e.message)); });
document.addEventListener('DOMContentLoaded', function () {
  var figs = document.querySelectorAll('figure svg, img');
  var sized = 0;
  figs.forEach(function (f) { var r = f.getBoundingClientRect();
    if (r.width > 50 && r.height > 50) { sized += 1; } });
  var p = document.createElement('pre'); p.id = 'probe';
  p.textContent = 'PROBE figures=' + figs.length + ' sized=' + sized +
    ' errors=' + window.__errors.length + ' ENDPROBE';
  document.body.appendChild(p);
});
</script>"""


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if found := shutil.which(name):
            return found
    return None


def _browser(binary: str, page: Path, tmp: Path, *extra: str) -> subprocess.CompletedProcess:
    flags = [
        "--headless",
        "--no-sandbox",  # as root (CI containers)
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--hide-scrollbars",
        f"--user-data-dir={tmp / 'profile'}",
        "--enable-logging=stderr",
        "--v=0",
    ]
    return subprocess.run(
        [binary, *flags, *extra, page.resolve().as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


@pytest.mark.slow  # the closed-loop dlm run with --report
def test_report_in_a_browser(runs, tmp_path):
    binary = _chromium()
    if binary is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed, and CI must run the browser test")
        pytest.skip("chromium is not installed (apt-get install chromium); not in CI")
    page = (runs["control"] / "report.html").read_text()
    probed = tmp_path / "probed.html"
    probed.write_text(page.replace("</body>", PROBE + "</body>"))
    dom = _browser(binary, probed, tmp_path, "--dump-dom")
    match = re.search(r"PROBE figures=(\d+) sized=(\d+) errors=(\d+) ENDPROBE", dom.stdout)
    assert match, dom.stderr[-2000:]
    figures, sized, errors = map(int, match.groups())
    # the closed-loop page's 10 figures: loci, RFA, closed loop, simulations, Kalman, and the
    # margins and Nyquist figures of the closed-loop points
    assert figures == 10 and sized == 10 and errors == 0
    assert "Uncaught" not in dom.stderr and "CONSOLE" not in dom.stderr
    shot = tmp_path / "shot.png"
    result = _browser(
        binary, runs["control"] / "report.html", tmp_path, f"--screenshot={shot}",
        "--window-size=1280,2000",
    )  # fmt: skip
    assert shot.is_file(), result.stderr[-2000:]
    import matplotlib.image

    pixels = matplotlib.image.imread(str(shot))[..., :3]
    ink = (pixels.min(axis=2) < 0.9).mean()
    # a page of text and tables: some ink, far from all (blank ≈ 0, broken render ≈ 1)
    assert 0.02 < ink < 0.6, ink


# --- every shipped case (slow: the dlm closed-loop cases take seconds each) ------------------

SHIPPED = sorted(p for p in CASES.rglob("*.toml") if p.parent.name != "facilities")


@pytest.mark.slow
@pytest.mark.parametrize("case", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_every_shipped_case_gets_a_report(case, tmp_path):
    """The default suite covers the two Theodorsen cases and the dlm closed loop (above)."""
    _run(case, tmp_path / case.stem)
    page = (tmp_path / case.stem / "report.html").read_text()
    _self_contained(page)
    assert page.count("<svg") >= 3  # V-g/V-f, root locus, RFA fit at least
    assert "the figures need" not in page and "M = 0.000" not in page


# --- study and similarity folders (fixtures in the documented formats) ----------------------

FIXTURES = Path(__file__).parent / "fixtures" / "report"


def test_study_report(tmp_path, capsys):
    out = tmp_path / "study.html"
    code, _, err = _cli(["report", str(FIXTURES / "study"), "-o", str(out)], capsys)
    assert code == 0, err
    page = out.read_text()
    _self_contained(page)
    assert "6 variants of flow.altitude" in page and "1 failed" in page
    assert page.count("<svg") == 1 and "Flutter boundary" in page
    assert "analysis failed: linear algebra failed" in page  # the failed variant's error
    assert "2.3076" in page  # numbers shown to 5 digits, not all 17


def test_similarity_report(tmp_path, capsys):
    out = tmp_path / "similarity.html"
    code, _, err = _cli(["report", str(FIXTURES / "similarity"), "-o", str(out)], capsys)
    assert code == 0, err
    page = out.read_text()
    _self_contained(page)
    for text in ("Ledger", "broken", "not-modelled", "model at full scale", "not held"):
        assert text in page, text
    assert page.count("<svg") == 2  # the outputs and the attribution charts
    assert "no overlaid time histories: similarity.json does not hold them" in page


def test_bad_study_and_similarity_files(tmp_path, capsys):
    study = tmp_path / "study"
    study.mkdir()
    (study / "study.csv").write_text("")
    code, _, err = _cli(["report", str(study)], capsys)
    assert code == 4 and "study.csv: empty" in err
    similarity = tmp_path / "similarity"
    similarity.mkdir()
    (similarity / "similarity.json").write_text('{"full": "a"}')
    code, _, err = _cli(["report", str(similarity)], capsys)
    assert code == 4 and "not a similarity document" in err


def test_report_of_a_real_sweep(tmp_path, capsys):
    """The page of what ``aeroscale sweep`` writes (a fast Theodorsen study of two keys)."""
    folder = tmp_path / "study"
    case = str(FAST["incompressible"])
    argv = ["sweep", case, "--vary", "section.mass_ratio=10:40:3", "--no-record"]
    argv += ["--vary", "section.pitch.static_moment=0.1:0.3:2", "-o", str(folder)]
    code, _, err = _cli(argv, capsys)
    assert code == 0, err
    code, _, err = _cli(["report", str(folder)], capsys)
    assert code == 0, err
    page = (folder / "report.html").read_text()
    _self_contained(page)
    assert "6 variants of section.mass_ratio, section.pitch.static_moment" in page
    assert page.count("<svg") == 1  # one boundary figure, a panel per key
    # the page names the base case (from study.parquet's metadata); axes: symbol and key
    assert "Study study of presente2001-incompressible" in page
    assert "μ (section.mass_ratio)" in page and "x_α (section.pitch.static_moment)" in page


def test_similarity_time_histories_from_the_recording(tmp_path, capsys):
    """The overlay is read back from the folder's recording, written here by the recorder
    ``aeroscale similarity`` uses, with known histories."""
    import numpy as np
    from aeroscale_rerun.recorder import RerunRecorder

    folder = tmp_path / "similarity"
    shutil.copytree(FIXTURES / "similarity", folder)
    t = np.linspace(0.0, 30.0, 301)
    series = {"t_bar": t, **{v: np.sin(t) for v in ("plunge", "pitch", "flap", "flap_rate")}}
    series["hinge_moment"] = np.cos(t)
    histories = {"full": {"case-I@1": series}, "model": {"case-I@1": {**series, "pitch": 0 * t}}}
    RerunRecorder().record_similarity("test", histories, {"Ledger": "x"}, folder / "s.rrd")
    from aeroscale.report.recording import similarity_histories

    read = similarity_histories(folder / "s.rrd")
    (run,) = read
    full_t, full_pitch = read[run]["pitch"]["full"]
    np.testing.assert_allclose(full_t, t, atol=1e-9)  # t̄ stored as a duration in ns
    np.testing.assert_allclose(full_pitch, np.sin(t), rtol=1e-12)
    np.testing.assert_array_equal(read[run]["pitch"]["model"][1], 0.0)
    code, _, err = _cli(["report", str(folder)], capsys)
    assert code == 0, err
    page = (folder / "report.html").read_text()
    assert page.count("<svg") == 3 and "Time histories, " in page
    assert "no overlaid time histories" not in page


def test_crossings_are_shown_when_the_document_has_them(runs, tmp_path, capsys):
    """``open_loop.crossings`` (docs/architecture.md §5): a table, and circles on V-g."""
    folder = tmp_path / "crossings"
    shutil.copytree(runs["incompressible"], folder)
    document = json.loads((folder / "results.json").read_text())
    flutter = document["open_loop"]["flutter"]
    document["open_loop"]["crossings"] = [
        {"speed": flutter["speed"], "frequency_ratio": 0.567, "mach": 0.705, "mode": 3,
         "dominant_dof": "pitch", "direction": "destabilising"},
        {"speed": 4.2, "frequency_ratio": 0.9, "mach": 1.2, "mode": 1, "direction": "stabilising"},
    ]  # fmt: skip
    (folder / "results.json").write_text(json.dumps(document))
    code, _, err = _cli(["report", str(folder)], capsys)
    assert code == 0, err
    page = (folder / "report.html").read_text()
    assert "All crossings of g = 0" in page and "stabilising" in page and "4.2000" in page
    # the mode is named by its dominant DOF; an older document without one, by its root
    crossings = page.split("All crossings of g = 0")[1].split("</table>")[0]
    assert "<td>pitch</td>" in crossings and "<td>root 1</td>" in crossings


@pytest.mark.usefixtures("figures_left_out", "fits_shared")  # tests/conftest.py: the page
def test_run_report_replaces_the_page_that_report_wrote(tmp_path, capsys):
    """``aeroscale report FOLDER`` writes ``report.html`` outside the folder's manifest; a later
    ``run --report`` into that folder recognises it by its generator marker and replaces it,
    while a ``report.html`` of the user's own (no marker) is still never touched."""
    folder = tmp_path / "run"
    case = str(FAST["hodges-pierce"])
    assert _cli(["run", case, "-o", str(folder), "--no-record"], capsys)[0] == 0
    assert _cli(["report", str(folder)], capsys)[0] == 0
    page = folder / "report.html"
    assert (
        "report.html" not in json.loads((folder / ".aeroscale-manifest.json").read_text())["files"]
    )
    page.write_text(page.read_text() + "<!-- the earlier page -->")
    code, _, err = _cli(["run", case, "-o", str(folder), "--no-record", "--report"], capsys)
    assert code == 0, err
    assert "<!-- the earlier page -->" not in page.read_text()
    assert "report.html" in json.loads((folder / ".aeroscale-manifest.json").read_text())["files"]
    mine = tmp_path / "mine"
    assert _cli(["run", case, "-o", str(mine), "--no-record"], capsys)[0] == 0
    (mine / "report.html").write_text("my notes")
    code, _, err = _cli(["run", case, "-o", str(mine), "--no-record", "--report"], capsys)
    assert code != 0 and "report.html" in err
    assert (mine / "report.html").read_text() == "my notes"


def test_terminal_crossings_name_the_mode_as_the_report_does():
    """The terminal summary names a crossing's mode by its dominant DOF, as the report's
    crossings table does ("root N" only without one)."""
    from aeroscale.run_output import _crossing_mode

    assert _crossing_mode({"mode": 3, "dominant_dof": "pitch"}) == "pitch"
    assert _crossing_mode({"mode": 3}) == "root 3"


@pytest.mark.slow  # the closed-loop dlm run
def test_every_uncropped_figure_fits_its_canvas(runs):
    """A figure drawn by the SVG writer (``Figure.plot``) has every panel's axes box, with
    the margins its tick labels and axis labels need, inside its canvas; a matplotlib figure
    saved without ``bbox_inches="tight"`` (``crop=False``, docs/report.md) must fit its canvas
    after its ``tight_layout``: nothing drawn outside it (it would be cut)."""
    from aeroscale.report import figures as fg
    from aeroscale.report import svg
    from aeroscale.report.load_folder import load_run

    data = load_run(runs["control"])
    assert data.results is not None
    fitted = 0
    for figure in fg.all_figures(data.results):
        if figure.plot is not None:
            fitted += 1
            plot = figure.plot
            boxes, head = svg.layout(plot)
            for x0, y0, x1, y1 in boxes:
                # the left margin holds the y tick labels and label (≥ 20 pt), the bottom
                # the x labels; a box of less than 40 pt would be an unreadable panel
                assert 20.0 <= x0 and x1 - x0 >= 40.0 and x1 <= plot.width, figure.name
                assert head <= y0 and y1 - y0 >= 40.0 and y1 <= plot.height, figure.name
        elif not figure.crop:
            fitted += 1
            box = figure.figure.get_tightbbox(figure.figure.canvas.get_renderer())
            width, height = figure.figure.get_size_inches()
            assert box.x0 >= 0 and box.y0 >= 0, figure.name
            assert box.x1 <= width and box.y1 <= height, figure.name
        figure.close()
    assert fitted >= 7  # the loci, the RFA fit, the simulations and the Kalman estimates
