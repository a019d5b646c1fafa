"""``arrays.parquet`` (docs/arrays.md): written beside results.json, listed in the manifest,
read back exactly, refused when damaged; ``run --export`` writes the V-g-f table."""

from __future__ import annotations

import csv
import itertools
import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from aeroscale import arrays
from aeroscale.export import VGF_COLUMNS
from tests.conftest import CASES
from tests.test_cli import _cli

CASE = CASES / "presente2001" / "incompressible.toml"


@pytest.fixture(scope="module")
def folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """An incompressible run with its arrays and an exported V-g-f table."""
    base = tmp_path_factory.mktemp("arrays")
    from aeroscale.cli import main

    with pytest.raises(SystemExit) as exit_info:
        export = ["--export", str(base / "vgf.csv")]
        main(["run", str(CASE), "-o", str(base / "run"), "--no-record", "--arrays", *export])
    assert exit_info.value.code == 0
    return base


def test_arrays_are_listed_in_the_manifest(folder):
    manifest = json.loads((folder / "run" / ".aeroscale-manifest.json").read_text())
    assert "arrays.parquet" in manifest["files"]


def test_the_file_is_the_documented_layout(folder):
    import pyarrow.parquet as pq

    table = pq.read_table(folder / "run" / "arrays.parquet")
    assert table.schema.names == list(arrays.COLUMNS)
    meta = json.loads(table.schema.metadata[arrays.METADATA_KEY])
    assert meta["schema"] == arrays.SCHEMA and meta["method"] in ("p", "pk")
    families = set(table.column("table").to_pylist())
    assert {"locus", "critical", "rfa", "section"} <= families <= set(arrays.FAMILIES)


def test_arrays_round_trip_exactly(folder):
    """The rebuilt run equals the document it came with: the locus rows give back the
    flutter point's eigenvalue and the RFA evaluates to the stored fitted loads."""
    run = folder / "run"
    document = json.loads((run / "results.json").read_text())
    stored = arrays.read_arrays(run / "arrays.parquet")
    results = arrays.results_from_arrays(document, stored)
    flutter = results.open_loop.flutter
    assert flutter.speed == document["open_loop"]["flutter"]["speed"]  # float64 both ways
    assert flutter.flutter.frequency_ratio == document["open_loop"]["flutter"]["frequency_ratio"]
    rfa = results.open_loop.rfa
    fitted = stored.rows("rfa", "fitted")
    n = rfa.exact.shape[1]
    back = (stored.columns["real"][fitted] + 1j * stored.columns["imag"][fitted]).reshape(-1, n, n)
    np.testing.assert_array_equal(rfa.evaluate(1j * rfa.reduced_frequencies), back)
    assert results.section is not None and results.section.mass_ratio == pytest.approx(
        document["scales"]["mass_ratio"], rel=1e-12
    )


def test_rebuilt_points_carry_the_case_scales_and_record(folder, tmp_path):
    """A run rebuilt from its folder gives the SI values a live run gives (its points carry
    the case's scales and method), and the Rerun recorder accepts it: rebuilding a
    recording from a stored folder needs no rerun."""
    from aeroscale.api import _record

    run = folder / "run"
    document = json.loads((run / "results.json").read_text())
    results = arrays.results_from_arrays(document, arrays.read_arrays(run / "arrays.parquet"))
    for label in ("flutter", "divergence"):
        point, written = getattr(results.open_loop, label), document["open_loop"][label]
        assert point.speed_si == written["speed_si"]  # the same scales, the same arithmetic
        assert point.method == written["method"]
    assert (
        results.open_loop.flutter.frequency_hz == document["open_loop"]["flutter"]["frequency_hz"]
    )
    target = tmp_path / "rebuilt.rrd"
    _record(results, target)
    assert target.stat().st_size > 0


def test_loop_responses_round_trip_exactly(folder, tmp_path):
    """The ``loop`` family (docs/arrays.md) gives back each loop's L(jω̄), its ω̄ grid, speed,
    speed ratio, loop and law bit for bit, in order (the Nyquist plot of a folder report)."""
    import dataclasses

    from aeroscale.model.margins import LoopResponse

    run = folder / "run"
    document = json.loads((run / "results.json").read_text())
    results = arrays.results_from_arrays(document, arrays.read_arrays(run / "arrays.parquet"))
    omega = np.geomspace(1e-3, 30.0, 7)
    responses = [
        LoopResponse(2.1, 0.9, law, loop, omega * (i + 1), (0.3 - 1j) * omega**-i)
        for i, (law, loop) in enumerate([("full-state", "flap"), ("observer", "flap")])
    ]
    arrays.write_arrays(
        tmp_path / "a.parquet", dataclasses.replace(results, loop_responses=responses)
    )
    back = arrays.results_from_arrays(document, arrays.read_arrays(tmp_path / "a.parquet"))
    assert len(back.loop_responses) == 2
    for got, want in zip(back.loop_responses, responses, strict=True):
        assert (got.speed, got.speed_ratio, got.law, got.loop) == (
            want.speed, want.speed_ratio, want.law, want.loop,
        )  # fmt: skip
        np.testing.assert_array_equal(got.omega, want.omega)
        np.testing.assert_array_equal(got.response, want.response)


def test_loop_responses_not_numbered_in_order_are_refused(folder, tmp_path):
    """Untrusted input: loop responses numbered 1, 2 (none 0) are a clear error naming the file."""
    import dataclasses

    import pyarrow as pa
    import pyarrow.parquet as pq

    from aeroscale.model.margins import LoopResponse

    run = folder / "run"
    document = json.loads((run / "results.json").read_text())
    results = arrays.results_from_arrays(document, arrays.read_arrays(run / "arrays.parquet"))
    response = LoopResponse(2.0, 1.0, "full-state", "flap", np.ones(3), np.ones(3, complex))
    path = tmp_path / "a.parquet"
    arrays.write_arrays(path, dataclasses.replace(results, loop_responses=[response]))
    table = pq.read_table(path)
    loop = np.asarray([t == "loop" for t in table.column("table").to_pylist()])
    runs = np.asarray(table.column("run").to_numpy(zero_copy_only=False))
    shifted = pa.array(np.where(loop, 1, runs), type=pa.int32(), mask=~loop & np.isnan(runs))
    index = table.schema.get_field_index("run")
    table = table.set_column(index, table.schema.field("run"), shifted)
    pq.write_table(table, path)
    with pytest.raises(arrays.ArraysError, match="loop responses are not numbered"):
        arrays.results_from_arrays(document, arrays.read_arrays(path))


def test_a_file_of_the_first_layout_is_still_read(folder, tmp_path):
    """``aeroscale-arrays/1`` is ``/2`` without the ``loop`` family: still read (no Nyquist)."""
    import pyarrow.parquet as pq

    table = pq.read_table(folder / "run" / "arrays.parquet")
    meta = json.loads(table.schema.metadata[arrays.METADATA_KEY])
    meta["schema"] = "aeroscale-arrays/1"
    old = table.replace_schema_metadata({arrays.METADATA_KEY: json.dumps(meta).encode()})
    pq.write_table(old, tmp_path / "old.parquet")
    document = json.loads((folder / "run" / "results.json").read_text())
    back = arrays.results_from_arrays(document, arrays.read_arrays(tmp_path / "old.parquet"))
    assert back.loop_responses == []


def test_no_record_writes_no_arrays(tmp_path, capsys):
    code, _, err = _cli(["run", str(CASE), "-o", str(tmp_path / "r"), "--no-record"], capsys)
    assert code == 0, err
    assert not (tmp_path / "r" / "arrays.parquet").exists()


@pytest.mark.parametrize(
    ("damage", "message"),
    [
        (lambda p: p.write_bytes(b"PAR1 not parquet"), "not a readable Parquet file"),
        (lambda p: p.write_bytes(b""), "arrays.parquet: "),
        ("other-layout", "no aeroscale metadata"),
        ("wrong-type", "column 'speed' is string, not double"),
    ],
    ids=["garbage", "empty", "other-layout", "wrong-type"],
)
def test_a_damaged_file_is_a_clear_error(folder, tmp_path, capsys, damage, message):
    """Untrusted input: a damaged ``arrays.parquet`` is exit 4 naming the file, no traceback,
    no page written."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    copy = tmp_path / "run"
    shutil.copytree(folder / "run", copy)
    path = copy / "arrays.parquet"
    if damage == "other-layout":
        pq.write_table(pa.table({"x": [1.0]}), path)
    elif damage == "wrong-type":
        table = pq.read_table(path)
        index = table.schema.get_field_index("speed")
        speed = pa.array([str(v) for v in table.column("speed").to_pylist()])
        table = table.set_column(index, pa.field("speed", pa.string()), speed)
        pq.write_table(table.replace_schema_metadata(table.schema.metadata), path)
    else:
        damage(path)
    code, _, err = _cli(["report", str(copy)], capsys)
    assert code == 4, err
    assert str(path) in err and message in err and "Traceback" not in err
    assert not (copy / "report.html").exists()


# --- run --export VGF.csv --------------------------------------------------------------------


def test_export_writes_the_vgf_table(folder):
    """One row per structural mode and speed, the documented columns; the damping crosses
    zero at the flutter speed of the document."""
    with (folder / "vgf.csv").open(newline="") as handle:
        assert handle.readline().endswith("\n") and "\r" not in handle.read()
    with (folder / "vgf.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert tuple(rows[0]) == VGF_COLUMNS
    document = json.loads((folder / "run" / "results.json").read_text())
    stored = arrays.read_arrays(folder / "run" / "arrays.parquet")
    n_speeds = int(np.unique(stored.columns["speed"][stored.rows("locus", "open_loop")]).size)
    modes = {r["mode"] for r in rows}
    assert modes == {"plunge", "pitch", "flap"}
    assert len(rows) == len(modes) * n_speeds
    flutter = document["open_loop"]["flutter"]
    assert all(r["aerodynamic_mach"] == "" for r in rows)  # Mach-independent aerodynamics
    # the flutter mode's g changes sign between the tabulated speeds around V̄_F
    by_mode = {m: [r for r in rows if r["mode"] == m] for m in modes}
    crossing = [
        m
        for m, rs in by_mode.items()
        for a, b in itertools.pairwise(rs)
        if float(a["speed"]) <= flutter["speed"] <= float(b["speed"])
        and float(a["damping_g"]) <= 0.0 < float(b["damping_g"])
    ]
    assert crossing, "no mode's damping crosses zero at V̄_F"
    row = rows[0]
    assert float(row["speed_si"]) == pytest.approx(
        float(row["speed"])
        * document["scales"]["semichord"]
        * document["scales"]["pitch_frequency"],
        rel=1e-12,
    )
    assert float(row["frequency_hz"]) == pytest.approx(
        float(row["frequency_ratio"]) * document["scales"]["pitch_frequency"] / (2 * np.pi),
        rel=1e-12,
    )


@pytest.mark.parametrize(
    ("target", "message"),
    [("case.toml", "give a name ending in .csv"), ("CASE", "is the case file")],
)
def test_export_never_overwrites_an_input(tmp_path, capsys, target, message):
    case = tmp_path / "case.csv" if target == "CASE" else tmp_path / "c.toml"
    shutil.copy(CASE, tmp_path / "c.toml")
    if target == "CASE":  # a case file that happens to end in .csv
        shutil.copy(CASE, case)
    else:
        case = tmp_path / "c.toml"
    before = case.read_bytes()
    export = case if target == "CASE" else tmp_path / target
    code, _, err = _cli(
        ["run", str(case), "-o", str(tmp_path / "r"), "--no-record", "--export", str(export)],
        capsys,
    )
    assert code == 4 and message in err and "Traceback" not in err
    assert case.read_bytes() == before and not (tmp_path / "r").exists()
