"""Parameter studies: specs, samples, keys, the table against single runs, the cache, an
interrupted sweep, the local pool and a Dask cluster, plots, and bad input.

Studies here vary the paper's incompressible case (Theodorsen, p method: about 10 ms a
variant), so every sweep of a few variants costs well under a second.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import aeroscale.study.evaluate as evaluate_module
from aeroscale.case.study_spec import (
    Axis,
    Sample,
    SpecError,
    parse_sample,
    parse_spec,
    resolve_axis,
)
from aeroscale.cli import main
from aeroscale.errors import AnalysisError, UsageError
from aeroscale.study.plan import VaryEntry, plan_study, sample_points
from tests.conftest import CASES, ROOT

BASE = CASES / "presente2001" / "incompressible.toml"
#: The same case written out in full (no extends): single runs edit its text, independently of
#: the modifiers a study applies.
FULL = ROOT / "tests" / "fixtures" / "presente2001_full" / "incompressible.toml"


def _cli(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    out, err = capsys.readouterr()
    code = exit_info.value.code
    return (code if isinstance(code, int) else 1), out, err


def _rows(folder: Path) -> list[dict[str, str]]:
    with (folder / "study.csv").open() as stream:
        return list(csv.DictReader(stream))


def _sweep(folder: Path, *args: str, case: Path = BASE) -> list[str]:
    return ["sweep", str(case), "-o", str(folder), "--no-record", "-j", "1", *args]


@pytest.fixture
def count_engine(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Counts evaluations (in-process executor, ``-j 1``)."""
    calls = [0]
    real = evaluate_module.evaluate

    def counted(case):  # type: ignore[no-untyped-def]
        calls[0] += 1
        return real(case)

    monkeypatch.setattr(evaluate_module, "evaluate", counted)
    return calls


# --- specs -----------------------------------------------------------------------------------


def _values(text: str, convert=float, sampled: bool = False) -> tuple[float, ...]:  # type: ignore[no-untyped-def]
    return resolve_axis("k", parse_spec(text, sampled=sampled), convert, "--vary k").values


def test_linear_log_and_list_specs():
    assert _values("10:50:5") == (10.0, 20.0, 30.0, 40.0, 50.0)
    assert _values("50:10:3") == (50.0, 30.0, 10.0)  # a descending range keeps its order
    assert _values("log:1:1000:4") == pytest.approx((1.0, 10.0, 100.0, 1000.0), rel=1e-12)
    assert _values("5, 1,2.5") == (5.0, 1.0, 2.5)
    assert _values("7") == (7.0,)
    assert _values("3:3:1") == (3.0,)


def test_spec_values_with_units_become_the_documented_unit(incompressible_case):
    from aeroscale.study.keys import varied_key

    semichord = varied_key("section.semichord", incompressible_case)
    assert semichord.unit == "m"
    values = _values("10 in:20 in:3", semichord.converter())
    assert values == pytest.approx((0.254, 0.381, 0.508), rel=1e-12)  # 1 in = 0.0254 m exactly
    frequency = varied_key("section.pitch.frequency", incompressible_case)
    assert _values("10 Hz,100", frequency.converter()) == pytest.approx((20 * np.pi, 100.0))
    with pytest.raises(SpecError, match="expected"):
        _values("3 kg:4 kg:2", semichord.converter())


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("10:50:0", "a count of 0 gives no values"),
        ("10:50:-3", "a count of -3"),
        ("10:50:many", "not a whole number"),
        ("10:10:5", "empty range"),
        ("10:50", "expected start:stop:count"),
        ("1:2:3:4", "expected start:stop:count"),
        ("log:0:10:3", "positive"),
        ("", "empty SPEC"),
        ("1,,2", "an empty value"),
        ("ten:20:2", "expected a plain number"),
    ],
)
def test_bad_specs(text, message):
    def convert(item: str) -> float:
        try:
            return float(item)
        except ValueError:
            raise ValueError(f"expected a plain number, got {item!r}") from None

    with pytest.raises(SpecError, match=message):
        _values(text, convert)


def test_bad_samples():
    assert parse_sample("LHS:8") == Sample("lhs", 8)
    for text in ("lhs", "grid:10", "sobol:0", "sobol:x", "lhs:-1"):
        with pytest.raises(SpecError):
            parse_sample(text)


# --- samples ---------------------------------------------------------------------------------


def test_lhs_points_are_stratified_inside_the_bounds_and_reproducible():
    axes = [Axis("a", (10.0, 50.0), False, "a"), Axis("b", (1.0, 100.0), True, "b")]
    points = np.array(sample_points(axes, Sample("lhs", 16), seed=3))
    assert points.shape == (16, 2)
    assert np.all((points[:, 0] >= 10.0) & (points[:, 0] <= 50.0))
    assert np.all((points[:, 1] >= 1.0) & (points[:, 1] <= 100.0))
    # A Latin hypercube has exactly one point in each of N equal slices of every axis (the log
    # axis in log10): this fails for a plain random sample almost surely.
    for column in (
        np.floor((points[:, 0] - 10.0) / 40.0 * 16),
        np.floor(np.log10(points[:, 1]) / 2 * 16),
    ):
        assert sorted(column.astype(int)) == list(range(16))
    again = np.array(sample_points(axes, Sample("lhs", 16), seed=3))
    other = np.array(sample_points(axes, Sample("lhs", 16), seed=4))
    assert np.array_equal(points, again)
    assert not np.allclose(points, other)


def test_sobol_points_fill_the_bounds_and_follow_the_seed():
    axes = [Axis("a", (-1.0, 1.0), False, "a"), Axis("b", (0.0, 2.0), False, "b")]
    points = np.array(sample_points(axes, Sample("sobol", 64), seed=0))
    assert np.all(points.min(axis=0) >= [-1.0, 0.0])
    assert np.all(points.max(axis=0) <= [1.0, 2.0])
    # 2^6 scrambled Sobol' points in base 2 form a (t, m, s)-net: every dyadic box of volume
    # 1/4 holds exactly 64/4 of them (a random sample would not, almost surely).
    quarters = (points[:, 0] > 0).astype(int) * 2 + (points[:, 1] > 1).astype(int)
    assert np.bincount(quarters).tolist() == [16, 16, 16, 16]
    assert np.array_equal(points, np.array(sample_points(axes, Sample("sobol", 64), seed=0)))
    # N not a power of two is allowed (SciPy's balance warning silenced; pytest turns warnings
    # into errors, so this would fail if it leaked).
    assert len(sample_points(axes, Sample("sobol", 10), seed=0)) == 10


# --- keys ------------------------------------------------------------------------------------


def _plan(case, *entries: tuple[str, str], sample=None):  # type: ignore[no-untyped-def]
    def fail(message: str, hint: str | None) -> UsageError:
        return UsageError(message + (f" ({hint})" if hint else ""))

    return plan_study(case, [VaryEntry(k, s, k, fail) for k, s in entries], sample, 0)


@pytest.mark.parametrize(
    ("key", "message"),
    [
        (
            "section.mass_ratoi",
            "unknown key 'mass_ratoi' in [section] (did you mean 'mass_ratio'?)",
        ),
        ("secton.mass_ratio", "unknown table [secton] (did you mean 'section'?)"),
        ("section.pitch.frequncy", "did you mean 'frequency'?"),
        ("section.pich.frequency", "[section] has no table 'pich' (did you mean 'pitch'?)"),
        ("stability.method", "stability.method is not a number"),
        ("aerodynamics.kind", "aerodynamics.kind is a name, not a number"),
        ("case.name", "[case] settings cannot be varied"),
        ("section.pitch", "is a table, not a setting"),
        ("controller.cost_ratio", "the case has no [controller] table"),
        ("simulation.duration", "[[simulation]] entries cannot be varied"),
    ],
)
def test_keys_a_study_cannot_vary(incompressible_case, key, message):
    with pytest.raises(UsageError) as error:
        _plan(incompressible_case, (key, "1:2:2"))
    assert message in str(error.value)


def test_grid_order_and_integer_and_provider_keys(incompressible_case):
    plan = _plan(
        incompressible_case,
        ("section.mass_ratio", "10,20"),
        ("stability.steps", "50:60:3"),
        ("approximation.max_reduced_frequency", "1.0,1.3"),
    )
    assert plan.names == (
        "section.mass_ratio",
        "stability.steps",
        "approximation.max_reduced_frequency",
    )
    assert len(plan.points) == 12
    # the first key varies slowest, the last fastest
    assert plan.points[:3] == [(10.0, 50.0, 1.0), (10.0, 50.0, 1.3), (10.0, 55.0, 1.0)]
    assert plan.values(plan.points[0]) == {
        "section.mass_ratio": 10.0,
        "stability.steps": 50,
        "approximation.max_reduced_frequency": 1.0,
    }
    assert isinstance(plan.values(plan.points[0])["stability.steps"], int)


def test_the_variant_limit_is_checked_before_any_value_is_made(incompressible_case):
    with pytest.raises(
        UsageError, match=r"150,000 variants, more than the limit of 100,000; .*--yes"
    ):
        _plan(  # 150 000 variants of about 11 kB fit in 2 GiB: only --yes is missing
            incompressible_case,
            ("section.mass_ratio", "1:2:300"),
            ("section.damping_ratio", "0:0.1:500"),
        )
    # a huge count alone is refused, not built, even with --yes (tests/test_limits.py)
    with pytest.raises(UsageError, match="in memory"):
        _plan(incompressible_case, ("section.mass_ratio", "1:2:1000000000000"))


# --- the table against single runs -----------------------------------------------------------


def test_sweep_table_equals_single_runs(tmp_path, capsys):
    folder = tmp_path / "study"
    code, out, _ = _cli(_sweep(folder, "--vary", "section.mass_ratio=10,25.6,40"), capsys)
    assert code == 0
    assert "3 variants (3 ok)" in out
    rows = _rows(folder)
    assert [float(r["section.mass_ratio"]) for r in rows] == [10.0, 25.6, 40.0]
    text = FULL.read_text()
    assert "mass_ratio = 25.6" in text
    for row in rows:
        single = tmp_path / f"mu{row['section.mass_ratio']}.toml"
        single.write_text(
            text.replace("mass_ratio = 25.6", f"mass_ratio = {row['section.mass_ratio']}")
        )
        code, out, _ = _cli(
            ["run", str(single), "--json", "--no-record", "-o", str(tmp_path / single.stem)], capsys
        )
        assert code == 0
        document = json.loads(out)["open_loop"]
        # The same resolved case through the same engine: equal to the last digit, which the
        # CSV keeps (repr of a float round-trips).
        assert float(row["flutter_speed"]) == document["flutter"]["speed"]
        assert float(row["flutter_frequency_ratio"]) == document["flutter"]["frequency_ratio"]
        assert float(row["flutter_mach"]) == document["flutter"]["mach"]
        assert float(row["divergence_speed"]) == document["divergence"]["speed"]
        assert row["status"] == "ok" and row["error"] == ""
    # μ = 25.6 is the paper's baseline: V̄_F of the incompressible case (test_cases pins it).
    assert 2.0 < float(rows[1]["flutter_speed"]) < 3.0


def test_parquet_holds_the_csv_table(tmp_path, capsys):
    import pyarrow.parquet as pq

    folder = tmp_path / "study"
    assert _cli(_sweep(folder, "--vary", "section.mass_ratio=10:40:3"), capsys)[0] == 0
    table = pq.read_table(folder / "study.parquet").to_pylist()
    rows = _rows(folder)
    assert [r["section.mass_ratio"] for r in table] == [10.0, 25.0, 40.0]
    for record, row in zip(table, rows, strict=True):
        assert record["flutter_speed"] == float(row["flutter_speed"])
        assert record["status"] == row["status"] == "ok"
        assert record["error"] is None
    assert list(table[0]) == list(rows[0])
    # Unix line endings (the csv module's default is "\r\n"): a header and a line per row.
    raw = (folder / "study.csv").read_bytes()
    assert b"\r" not in raw
    assert raw.endswith(b"\n") and raw.count(b"\n") == 1 + len(rows)


def test_json_prints_the_table_and_nothing_else(tmp_path, capsys):
    folder = tmp_path / "study"
    code, out, err = _cli(_sweep(folder, "--vary", "section.mass_ratio=10,20", "--json"), capsys)
    assert code == 0
    assert err == ""  # no progress bar
    document = json.loads(out)
    assert document["varied"] == ["section.mass_ratio"]
    assert document["counts"] == {"ok": 2}
    assert [r["flutter_speed"] for r in document["rows"]] == [
        float(r["flutter_speed"]) for r in _rows(folder)
    ]


# --- cache -----------------------------------------------------------------------------------


def test_cache_recomputes_only_what_changed(tmp_path, capsys, count_engine):
    folder = tmp_path / "study"
    assert _cli(_sweep(folder, "--vary", "section.mass_ratio=10:50:5"), capsys)[0] == 0
    assert count_engine[0] == 5
    first = _rows(folder)
    assert _cli(_sweep(folder, "--vary", "section.mass_ratio=10:50:5"), capsys)[0] == 0
    assert count_engine[0] == 5  # nothing computed again
    assert _rows(folder) == first
    code, out, _ = _cli(_sweep(folder, "--vary", "section.mass_ratio=10,20,30,35,40,50"), capsys)
    assert code == 0 and count_engine[0] == 6  # one point added, one computed
    assert "1 computed" in out
    rows = _rows(folder)
    assert [r["section.mass_ratio"] for r in rows] == [
        "10.0",
        "20.0",
        "30.0",
        "35.0",
        "40.0",
        "50.0",
    ]
    assert [rows[i] for i in (0, 1, 2, 4, 5)] == first
    # a value written with units that resolves to the same case is the same variant
    semichord = "section.semichord=35 in,0.889 m"  # 35 in = 0.889 m exactly
    assert _cli(_sweep(tmp_path / "b", "--vary", semichord), capsys)[0] == 0
    assert count_engine[0] == 7


def test_cache_key_ignores_name_and_study_but_not_physics(incompressible_case):
    import dataclasses

    from aeroscale.study.cache import variant_hash

    key = variant_hash(incompressible_case)
    settings = dict(incompressible_case.settings)
    renamed = dataclasses.replace(
        incompressible_case, settings={**settings, "case": {"name": "other"}, "study": {"seed": 3}}
    )
    assert variant_hash(renamed) == key
    section = {**settings["section"], "damping_ratio": 0.003}
    changed = dataclasses.replace(incompressible_case, settings={**settings, "section": section})
    assert variant_hash(changed) != key


# --- interrupt -------------------------------------------------------------------------------


def test_an_interrupted_sweep_keeps_its_finished_rows(tmp_path, capsys, monkeypatch):
    real = evaluate_module.evaluate
    calls = [0]

    def interrupted_after_two(case):  # type: ignore[no-untyped-def]
        calls[0] += 1
        if calls[0] == 3:
            raise KeyboardInterrupt
        return real(case)

    monkeypatch.setattr(evaluate_module, "evaluate", interrupted_after_two)
    folder = tmp_path / "study"
    code, _, err = _cli(_sweep(folder, "--vary", "section.mass_ratio=10:50:5"), capsys)
    assert code == 130, err
    assert err.rstrip().endswith("aeroscale: interrupted")
    assert err.count("aeroscale: interrupted") == 1  # one message path: main's, whatever raised
    assert "2 of 5 variants finished" in err
    rows = _rows(folder)
    assert [r["section.mass_ratio"] for r in rows] == ["10.0", "20.0"]
    assert not list(folder.glob(".*.part")) and not list(folder.glob("*.part"))
    # the run again computes only the three that did not finish
    monkeypatch.setattr(evaluate_module, "evaluate", real)
    calls[0] = 0
    code, out, _ = _cli(_sweep(folder, "--vary", "section.mass_ratio=10:50:5"), capsys)
    assert code == 0 and "3 computed" in out
    assert len(_rows(folder)) == 5


# --- executors -------------------------------------------------------------------------------


#: A 2 × 2 grid: two variants for each of the pool's two workers, and for the cluster's two
#: threads, is what distributing rows exercises (the table's order, each row once); a larger
#: grid only repeats the same runs.
GRID = ["--vary", "section.mass_ratio=10:40:2", "--vary", "section.damping_ratio=0,0.01"]


@pytest.fixture(scope="module")
def in_process_table(tmp_path_factory: pytest.TempPathFactory) -> list[dict[str, str]]:
    """GRID's table swept in process (``-j 1``), once for the executors compared with it."""
    folder = tmp_path_factory.mktemp("in-process") / "one"
    with pytest.raises(SystemExit) as exit_info:
        main(_sweep(folder, *GRID))
    assert exit_info.value.code == 0
    return _rows(folder)


def test_local_pool_table_equals_in_process_table(tmp_path, capsys, in_process_table):
    argv = _sweep(tmp_path / "pool", *GRID)
    argv[argv.index("-j") + 1] = "2"
    assert _cli(argv, capsys)[0] == 0
    assert len(in_process_table) == 4
    assert _rows(tmp_path / "pool") == in_process_table


def test_dask_cluster_table_equals_local_table(tmp_path, capsys, in_process_table):
    distributed = pytest.importorskip("distributed")
    vary = GRID
    # Threads in this process (processes=False): the cheap way that needs no __main__ guard.
    with distributed.LocalCluster(
        n_workers=1,
        threads_per_worker=2,
        processes=False,
        protocol="tcp",  # a real TCP scheduler address, as --scheduler takes
        host="127.0.0.1",
        dashboard_address=None,
    ) as cluster:
        argv = ["sweep", str(BASE), "-o", str(tmp_path / "dask"), "--no-record", *vary]
        code, _, err = _cli([*argv, "--scheduler", cluster.scheduler_address], capsys)
    assert code == 0, err
    assert _rows(tmp_path / "dask") == in_process_table


def test_unreachable_scheduler_is_a_usage_error(tmp_path, capsys, monkeypatch):
    pytest.importorskip("distributed")
    import aeroscale.study.executors as executors

    monkeypatch.setattr(executors, "CONNECT_TIMEOUT", 0.5)
    folder = tmp_path / "study"
    args = _sweep(folder, "--vary", "section.mass_ratio=10,20")
    code, _, err = _cli([*args, "--scheduler", "tcp://127.0.0.1:9"], capsys)
    assert code == 4
    assert "--scheduler tcp://127.0.0.1:9: cannot reach the Dask scheduler" in err
    assert not folder.exists()
    code, _, err = _cli([*args, "--scheduler", "127.0.0.1:9"], capsys)
    assert code == 4 and "tcp://HOST:PORT" in err


def test_missing_dask_extra_is_a_usage_error(tmp_path, capsys, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed → ImportError
    args = _sweep(tmp_path / "s", "--vary", "section.mass_ratio=10,20")
    code, _, err = _cli([*args, "--scheduler", "tcp://127.0.0.1:8786"], capsys)
    assert code == 4 and "pip install 'aeroscale[dask]'" in err


# --- the [study] table -----------------------------------------------------------------------


def _with_study(tmp_path: Path, study: str) -> Path:
    case = tmp_path / "studied.toml"
    case.write_text(FULL.read_text() + "\n[study]\n" + study)
    return case


def test_study_table_runs_and_the_command_line_extends_it(tmp_path, capsys, count_engine):
    case = _with_study(tmp_path, 'vary = { "section.mass_ratio" = [10, 20] }\n')  # an array
    code, _, _ = _cli(["run", str(case), "--no-record", "-o", str(tmp_path / "run")], capsys)
    assert code == 0  # run ignores [study]
    code, out, _ = _cli(["check", str(case)], capsys)
    assert code == 0 and '"section.mass_ratio" = [10.0, 20.0]' in out
    assert _cli(_sweep(tmp_path / "a", case=case), capsys)[0] == 0
    assert [r["section.mass_ratio"] for r in _rows(tmp_path / "a")] == ["10.0", "20.0"]
    # --vary replaces the file's key and adds another
    argv = _sweep(
        tmp_path / "b",
        "--vary",
        "section.mass_ratio=30",
        "--vary",
        "section.damping_ratio=0,0.01",
        case=case,
    )
    assert _cli(argv, capsys)[0] == 0
    rows = _rows(tmp_path / "b")
    assert [(r["section.mass_ratio"], r["section.damping_ratio"]) for r in rows] == [
        ("30.0", "0.0"),
        ("30.0", "0.01"),
    ]


def test_study_table_with_a_sample(tmp_path, capsys):
    case = _with_study(
        tmp_path,
        'vary = { "section.mass_ratio" = "10:50", "section.damping_ratio" = "0:0.02" }\n'
        'sample = "lhs:6"\nseed = 7\n',
    )
    assert _cli(_sweep(tmp_path / "a", case=case), capsys)[0] == 0
    rows = _rows(tmp_path / "a")
    assert len(rows) == 6
    assert all(10.0 <= float(r["section.mass_ratio"]) <= 50.0 for r in rows)
    assert _cli(_sweep(tmp_path / "b", "--seed", "8", case=case), capsys)[0] == 0
    assert _rows(tmp_path / "b") != rows


@pytest.mark.parametrize(
    ("study", "message"),
    [
        (
            'vary = { "section.mass_ratio" = "10:50:0" }\n',
            "[study] vary: section.mass_ratio: cannot read '10:50:0': a count of 0",  # its own line
        ),
        ('sample = "grid:3"\n', "[study] sample: "),
        ("seed = -1\n", "[study] seed:"),
    ],
)
def test_check_validates_the_study_table(tmp_path, capsys, study, message):
    case = _with_study(tmp_path, study)
    code, _, err = _cli(["check", str(case)], capsys)
    assert code == 2
    assert f"{case}:" in err and message in err


def test_an_unknown_key_in_the_study_table_names_its_line(tmp_path, capsys):
    case = _with_study(tmp_path, 'vary = { "section.mass_ratoi" = "10,20" }\n')
    line = case.read_text().splitlines().index('vary = { "section.mass_ratoi" = "10,20" }') + 1
    folder = tmp_path / "study"
    code, _, err = _cli(_sweep(folder, case=case), capsys)
    assert code == 2
    assert f"{case}:{line}: [study] vary: section.mass_ratoi: unknown key 'mass_ratoi'" in err
    assert "did you mean 'mass_ratio'?" in err
    assert not folder.exists()


# --- failures and bad input ------------------------------------------------------------------


def test_failing_variants_are_recorded_and_the_study_goes_on(tmp_path, capsys):
    folder = tmp_path / "study"
    code, _, err = _cli(_sweep(folder, "--vary", "section.mass_ratio=-5,20"), capsys)
    assert code == 0  # one variant is fine: the study succeeded, with a failed row
    invalid, ok = _rows(folder)
    assert invalid["status"] == "invalid" and ok["status"] == "ok"
    assert "[section] mass_ratio:" in invalid["error"] and "\n" not in invalid["error"]
    assert invalid["flutter_speed"] == ""
    assert "1 of 2 variants failed" in err


def test_a_study_whose_every_variant_is_invalid_exits_2(tmp_path, capsys):
    folder = tmp_path / "study"
    code, _, err = _cli(_sweep(folder, "--vary", "section.mass_ratio=-5,-1"), capsys)
    assert code == 2
    assert [r["status"] for r in _rows(folder)] == ["invalid", "invalid"]
    assert "2 of 2 variants failed" in err


def test_a_study_whose_every_analysis_fails_exits_1(tmp_path, capsys, monkeypatch):
    def failing(case):  # type: ignore[no-untyped-def]
        return evaluate_module.error_outcome(AnalysisError("no flutter", "widen the speeds"))

    monkeypatch.setattr(evaluate_module, "evaluate", failing)
    folder = tmp_path / "study"
    code, _, _ = _cli(_sweep(folder, "--vary", "section.mass_ratio=10,20"), capsys)
    assert code == 1
    assert {r["error"] for r in _rows(folder)} == {"analysis failed: no flutter (widen the speeds)"}


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--vary", "section.mass_ratio=10:50:0"],
            "--vary section.mass_ratio=10:50:0: cannot read '10:50:0': a count of 0",
        ),
        (["--vary", "section.mass_ratio=10:10:4"], "empty range '10:10:4'"),
        (["--vary", "section.mass_ratio"], "--vary section.mass_ratio: expected KEY=SPEC"),
        (["--vary", "stability.method=1,2"], "stability.method is not a number"),
        (["--vary", "section.mass_ratoi=1,2"], "did you mean 'mass_ratio'?"),
        (["--vary", "section.semichord=1 kg,2 kg"], "--vary section.semichord=1 kg,2 kg:"),
        (
            ["--vary", "section.mass_ratio=1:2:300", "--vary", "section.damping_ratio=0:0.1:500"],
            "more than the limit",
        ),
        (
            ["--vary", "section.mass_ratio=10:50", "--sample", "halton:4"],
            "--sample halton:4: cannot read",
        ),
        (
            ["--vary", "section.mass_ratio=10:50:3", "--vary", "section.mass_ratio=1,2"],
            "varied twice",
        ),
        ([], "nothing to vary"),
        (["--vary", "section.mass_ratio=1,2", "--jobs", "0"], "--jobs 0"),
    ],
)
def test_bad_command_lines_are_usage_errors_and_write_nothing(tmp_path, capsys, args, message):
    folder = tmp_path / "study"
    code, out, err = _cli(_sweep(folder, *args), capsys)
    assert code == 4, err
    assert message in err
    assert "Traceback" not in err and out == ""
    assert not folder.exists()


def test_a_foreign_folder_is_never_written_into(tmp_path, capsys):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "notes.txt").write_text("keep me")
    code, _, err = _cli(_sweep(folder, "--vary", "section.mass_ratio=10,20"), capsys)
    assert code == 4 and "not an aeroscale output folder" in err
    assert [p.name for p in folder.iterdir()] == ["notes.txt"]


def test_a_study_folder_keeps_a_users_file_and_lists_what_it_wrote(tmp_path, capsys):
    from aeroscale.output_folder import read_manifest

    folder = tmp_path / "study"
    args = _sweep(folder, "--vary", "section.mass_ratio=10,20")
    assert _cli(args, capsys)[0] == 0
    (folder / "notes.txt").write_text("keep me")
    code, out, err = _cli(args, capsys)
    assert code == 0, err
    assert "0 computed, 2 from the cache" in out
    assert (folder / "notes.txt").read_text() == "keep me"
    assert read_manifest(folder) == ["study.csv", "study.parquet"]
    assert not list(tmp_path.glob(".study.*"))  # no staging folder or lock left beside it


def test_a_second_sweep_into_a_locked_folder_fails_at_once(tmp_path, capsys):
    from aeroscale.output_folder import output_lock

    folder = tmp_path / "study"
    with output_lock(folder):  # as another sweep (or run) holding the folder would
        code, out, err = _cli(_sweep(folder, "--vary", "section.mass_ratio=10,20"), capsys)
    assert code == 4 and out == ""
    assert "another aeroscale run is writing to it (pid" in err
    assert not folder.exists()


def test_an_invalid_base_case_exits_2(tmp_path, capsys):
    case = tmp_path / "broken.toml"
    case.write_text(FULL.read_text().replace("mass_ratio = 25.6", "mass_ratio = -1"))
    code, _, err = _cli(
        _sweep(tmp_path / "s", "--vary", "section.damping_ratio=0,0.01", case=case), capsys
    )
    assert code == 2 and "[section] mass_ratio" in err


# --- plots -----------------------------------------------------------------------------------


def test_study_recording_and_figure(tmp_path, capsys):
    from rerun.chunk import RrdReader

    folder = tmp_path / "study"
    argv = ["sweep", str(BASE), "-o", str(folder), "-j", "1", "--figures"]
    grid = ["--vary", "section.mass_ratio=10:40:3", "--vary", "section.damping_ratio=0,0.01"]
    assert _cli([*argv, *grid], capsys)[0] == 0
    assert (folder / "study.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    paths = {chunk.entity_path for chunk in RrdReader(folder / "study.rrd").stream().to_chunks()}
    assert {"/study/flutter_speed/map", "/study/flutter_speed/points", "/study/table"} <= paths
    assert "/study/flutter_speed/vs/section.mass_ratio" in paths
    code, _, _ = _cli([*argv, "--vary", "section.mass_ratio=10:40:3"], capsys)
    assert code == 0
    paths = {chunk.entity_path for chunk in RrdReader(folder / "study.rrd").stream().to_chunks()}
    assert "/study/flutter_speed" in paths and "/study/flutter_mach" in paths


CONTROL = """
[actuator]
kind = "flap"
max_deflection = "4 deg"
max_rate = "90 deg/s"
max_hinge_moment = "729.3 lbf*in/in"

[controller]
kind = "lqr"
cost_ratio = 100.0

[[simulation]]
name = "case-I"
disturbance = { kind = "pitch-rate", value = "10 deg/s" }
speed_ratios = [1.025]
duration = 60.0
"""


def test_closed_loop_and_simulation_columns(tmp_path, capsys):
    case = tmp_path / "control.toml"
    # 20 speeds in the loci (not 200): the closed-loop locus designs a gain at each speed.
    text = FULL.read_text().replace('method = "p"', 'method = "p"\nsteps = 20')
    case.write_text(text + CONTROL)
    folder = tmp_path / "study"
    code, _, err = _cli(_sweep(folder, "--vary", "controller.cost_ratio=10,100", case=case), capsys)
    assert code == 0, err
    rows = _rows(folder)
    columns = list(rows[0])
    simulated = [f"case-I@1.025.{name}" for name in evaluate_module.SIMULATION_FIGURES]
    assert columns == [
        "controller.cost_ratio",
        *evaluate_module.OPEN_LOOP_COLUMNS,
        "closed_loop@1.025.max_real_part",
        "closed_loop@1.025.stable",
        *simulated,
        "notes",
        "status",
        "error",
    ]
    code, out, _ = _cli(
        ["run", str(case), "--json", "--no-record", "-o", str(tmp_path / "r")], capsys
    )
    document = json.loads(out)
    for row, ratio in zip(rows, ("10.0", "100.0"), strict=True):
        assert row["controller.cost_ratio"] == ratio
    # the case file's own cost_ratio (100) is the second variant: the same figures
    (closed,) = document["closed_loop"]
    assert float(rows[1]["closed_loop@1.025.max_real_part"]) == closed["max_real_part"]
    assert rows[1]["closed_loop@1.025.stable"] == ("true" if closed["stable"] else "false")
    (simulation,) = document["simulations"]
    assert float(rows[1]["case-I@1.025.peak_pitch"]) == simulation["peak_pitch"]
    # a different weight is a different design: the figures differ
    assert rows[0]["case-I@1.025.peak_pitch"] != rows[1]["case-I@1.025.peak_pitch"]


def test_an_altitude_study_changes_only_the_air(tmp_path, capsys):
    """The wing fixed by its mass per span, the ICAO atmosphere at two altitudes.

    Theodorsen's loads do not depend on Mach, so V̄_F depends on μ alone: the variant at 3 km
    must equal a sea-level run with μ = 25.6 · ρ(0)/ρ(3 km), ρ from the ICAO table (1.2250 and
    0.90925 kg/m³, five digits: μ to 1e-5, so V̄_F to about that; tolerance 1e-4). Its Mach
    number is V_F over the table's a(3 km) = 328.584 m/s (six digits; tolerance 1e-5).
    """
    wing = FULL.read_text().replace("mass_ratio = 25.6", 'mass_per_span = "77.8627 kg/m"')
    wing = wing.replace('atmosphere = "sea-level"', 'atmosphere = "isa"\naltitude = "0 m"')
    case = tmp_path / "wing.toml"
    case.write_text(wing)
    folder = tmp_path / "study"
    code, _, err = _cli(_sweep(folder, "--vary", "flow.altitude=0 m,3 km", case=case), capsys)
    assert code == 0, err
    sea, high = _rows(folder)
    assert (sea["flow.altitude"], high["flow.altitude"]) == ("0.0", "3000.0")
    heavier = tmp_path / "heavier.toml"
    heavier.write_text(
        FULL.read_text().replace("mass_ratio = 25.6", f"mass_ratio = {25.6 * 1.225 / 0.90925}")
    )
    code, out, _ = _cli(
        ["run", str(heavier), "--json", "--no-record", "-o", str(tmp_path / "r")], capsys
    )
    flutter = json.loads(out)["open_loop"]["flutter"]
    assert float(high["flutter_speed"]) == pytest.approx(flutter["speed"], rel=1e-4)
    assert float(high["flutter_speed"]) > float(sea["flutter_speed"])  # lighter air, larger μ
    assert float(high["flutter_mach"]) == pytest.approx(
        float(high["flutter_speed_si"]) / 328.584, rel=1e-5
    )


def test_an_inherited_study_table_is_reported_at_the_base(tmp_path, capsys, count_engine):
    base = _with_study(tmp_path, 'vary = { "section.mass_ratoi" = "10,20" }\n')
    line = base.read_text().splitlines().index('vary = { "section.mass_ratoi" = "10,20" }') + 1
    derived = tmp_path / "derived.toml"
    derived.write_text(f'schema = 1\nextends = "{base.name}"\n\n[case]\nname = "derived"\n')
    code, _, err = _cli(_sweep(tmp_path / "s", case=derived), capsys)
    assert code == 2
    assert f"{base}:{line}: [study] vary: section.mass_ratoi: unknown key" in err
    assert "derived.toml" in err  # the file that pulled the table in
    # a --vary of the same key replaces the table's entry: its problem is then the option's
    code, _, _ = _cli(
        _sweep(tmp_path / "s", "--vary", "section.mass_ratoi=1", case=derived), capsys
    )
    assert code == 4
    assert count_engine[0] == 0


# --- properties ------------------------------------------------------------------------------

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)


@settings(derandomize=True, database=None, deadline=None, max_examples=60)
@given(start=finite, stop=finite, count=st.integers(min_value=2, max_value=200))
def test_a_range_has_its_count_and_both_ends(start, stop, count):
    if start == stop:
        with pytest.raises(SpecError, match="empty range"):
            _values(f"{start!r}:{stop!r}:{count}")
        return
    values = _values(f"{start!r}:{stop!r}:{count}")
    assert len(values) == count
    assert values[0] == start and values[-1] == stop  # linspace keeps both ends exactly
    steps = np.diff(values)
    assert np.all(steps > 0) if stop > start else np.all(steps < 0)


@pytest.mark.parametrize("keys", [("a", "b"), ("a", "b", "c")])
def test_study_plots_of_a_sample(tmp_path, keys):
    """Sampled (not grid) studies of two and three keys, straight through both recorders,
    with a variant that has no flutter (None) among them."""
    from aeroscale_figures.figures import FigureRecorder
    from aeroscale_rerun.recorder import RerunRecorder
    from rerun.chunk import RrdReader

    rng = np.random.default_rng(0)
    count = 12
    columns: dict[str, list] = {k: rng.uniform(0, 1, count).tolist() for k in keys}
    speed = [1.0 + sum(columns[k][i] for k in keys) for i in range(count)]
    speed[3] = None
    columns.update(
        {
            "flutter_speed": speed,
            "flutter_mach": [None if v is None else 0.3 * v for v in speed],
            "flutter_frequency_ratio": [0.5] * count,
            "divergence_speed": [None] * count,
            "closed_loop@1.stable": [True] * count,
            "status": ["ok"] * count,
            "error": [None] * count,
        }
    )
    study = {
        "name": "sampled",
        "keys": list(keys),
        "units": dict.fromkeys(keys, "m"),
        "grid": False,
        "axes": {k: columns[k] for k in keys},
        "outputs": [
            "flutter_speed",
            "flutter_mach",
            "flutter_frequency_ratio",
            "divergence_speed",
            "closed_loop@1.stable",
        ],
        "columns": columns,
    }
    RerunRecorder().record_study(study, tmp_path / "s.rrd")
    paths = {c.entity_path for c in RrdReader(tmp_path / "s.rrd").stream().to_chunks()}
    assert "/study/flutter_speed/vs/a" in paths
    assert ("/study/flutter_speed/points" in paths) == (len(keys) == 2)
    assert "/study/flutter_speed/map" not in paths  # a sample is no grid
    assert not any("divergence_speed" in p or "stable" in p for p in paths)  # nothing to draw
    FigureRecorder().record_study(study, tmp_path / "s.png")
    assert (tmp_path / "s.png").read_bytes()[:4] == b"\x89PNG"
