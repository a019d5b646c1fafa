"""``run`` and ``check`` with ``--set``, several case files, globs, and ``check --origins``."""

from __future__ import annotations

import json
import shutil
import tomllib

import pytest

from aeroscale.cli import main
from tests.conftest import CASES, FULL_CASES

PAPER = CASES / "presente2001"
GOOD = PAPER / "incompressible.toml"


def _cli(argv, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main([str(a) for a in argv])
    out, err = capsys.readouterr()
    code = exit_info.value.code
    return (code if isinstance(code, int) else 1), out, err


@pytest.fixture()
def family(tmp_path):
    """good.toml (extends the paper's baseline), bad.toml (an invalid value), other.toml."""
    shutil.copy(FULL_CASES / "incompressible.toml", tmp_path / "good.toml")
    text = (FULL_CASES / "incompressible.toml").read_text()
    (tmp_path / "bad.toml").write_text(text.replace("damping_ratio = 0.002", "damping_ratio = -1"))
    (tmp_path / "other.toml").write_text(
        'schema = 1\nextends = "good.toml"\n\n[case]\nname = "other"\n\n'
        "[section]\nmass_ratio = 40\n"
    )
    return tmp_path


def test_set_on_check_shows_the_modified_value(capsys):
    code, out, err = _cli(["check", GOOD, "--set", "section.mass_ratio=20"], capsys)
    assert code == 0, err
    assert tomllib.loads(out)["section"]["mass_ratio"] == 20.0


def test_set_with_units_on_run_changes_the_results(capsys, tmp_path):
    argv = ["run", GOOD, "--no-record", "--json", "-o"]
    _, plain, _ = _cli([*argv, tmp_path / "a"], capsys)
    code, out, err = _cli(
        [*argv, tmp_path / "b", "--set", 'section.semichord="0.5 m"', "--set", "flow.mach=0"],
        capsys,
    )
    assert code == 0, err
    before, after = json.loads(plain), json.loads(out)
    assert after["scales"]["semichord"] == 0.5
    # V̄ is nondimensional: the flutter speed in m/s scales with b (V = V̄ ω_α b)
    assert after["open_loop"]["flutter"]["speed_si"] == pytest.approx(
        after["open_loop"]["flutter"]["speed"] * 110.0 * 0.5, rel=1e-12
    )
    assert before["scales"]["semichord"] == pytest.approx(0.889)
    resolved = tomllib.loads((tmp_path / "b" / "case.resolved.toml").read_text())
    assert resolved["section"]["semichord"] == 0.5


def test_set_error_names_the_option_and_exits_2(capsys):
    code, out, err = _cli(["check", GOOD, "--set", "section.mas_ratio=20"], capsys)
    assert code == 2
    assert err.splitlines()[0] == (
        "--set section.mas_ratio=20: [section] mas_ratio: unknown key (did you mean 'mass_ratio'?)"
    )
    assert out == ""


def test_malformed_set_is_a_usage_error(capsys):
    code, _, err = _cli(["check", GOOD, "--set", "flow.atmosphere=isa"], capsys)
    assert code == 4
    assert err.splitlines() == [
        "aeroscale: --set flow.atmosphere=isa: the value is not TOML (a string goes in quotes: "
        "--set 'flow.atmosphere=\"isa\"')"
    ]


def test_several_cases_run_each_and_exit_with_the_worst_code(capsys, family):
    out_dir = family / "runs"
    (out_dir / "other").mkdir(parents=True)
    (out_dir / "other" / "mine.txt").write_text("not aeroscale's\n")  # refused: exit 4
    code, out, err = _cli(
        [
            *("run", family / "bad.toml", family / "good.toml", family / "other.toml"),
            *("-o", out_dir, "--no-record"),
        ],
        capsys,
    )
    assert code == 4  # the worst of 2 (bad), 0 (good) and 4 (other's folder)
    # the failing first case did not stop the second
    assert json.loads((out_dir / "good" / "results.json").read_text())["case"]
    assert not (out_dir / "bad").exists()
    assert (out_dir / "other" / "mine.txt").read_text() == "not aeroscale's\n"  # untouched
    lines = err.splitlines()
    assert lines[0].startswith(f"{family / 'bad.toml'}:")
    assert f"aeroscale: 1 problem in {family / 'bad.toml'}; nothing was run" in lines
    assert lines[-1] == (
        f"aeroscale: 2 of 3 cases failed: {family / 'bad.toml'} (exit 2), "
        f"{family / 'other.toml'} (exit 4)"
    )
    assert f"==> {family / 'good.toml'} <==" in out


def test_several_cases_json_is_an_array_one_entry_per_case(capsys, family):
    code, out, _ = _cli(
        [
            *("run", family / "good.toml", family / "bad.toml", "--json", "--no-record"),
            *("-o", family / "runs"),
        ],
        capsys,
    )
    assert code == 2
    documents = json.loads(out)
    assert [d.get("case") for d in documents] == ["presente2001-incompressible", None]
    error = documents[1]
    assert error["file"] == str(family / "bad.toml")
    assert error["error"]["exit_code"] == 2 and error["error"]["kind"] == "CaseError"
    assert "damping_ratio" in error["error"]["messages"][0]


def test_a_quoted_glob_is_expanded_and_each_case_gets_its_folder(capsys, family, monkeypatch):
    monkeypatch.chdir(family)
    (family / "bad.toml").unlink()
    code, out, err = _cli(["run", "*.toml", "--no-record", "--json"], capsys)
    assert code == 0, err
    assert [d["case"] for d in json.loads(out)] == ["presente2001-incompressible", "other"]
    assert sorted(p.name for p in (family / "runs").iterdir()) == ["good", "other"]


def test_a_glob_matching_nothing_is_a_usage_error(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = _cli(["check", "none*.toml"], capsys)
    assert code == 4
    assert err.splitlines() == ["aeroscale: none*.toml: no case file matches this pattern"]


def test_two_cases_with_one_stem_are_refused_before_anything_runs(capsys, family, monkeypatch):
    monkeypatch.chdir(family)
    (family / "sub").mkdir()
    shutil.copy(family / "good.toml", family / "sub" / "good.toml")
    code, _, err = _cli(["run", family / "good.toml", family / "sub" / "good.toml"], capsys)
    assert code == 4
    assert "would both write runs/good" in err
    assert not (family / "runs").exists()


def test_check_several_cases(capsys, family):
    code, out, err = _cli(["check", family / "good.toml", family / "other.toml"], capsys)
    assert code == 0, err
    assert out.count("# ==> ") == 2
    assert "mass_ratio = 40" in out.split(f"# ==> {family / 'other.toml'} <==")[1]


def test_check_origins(capsys, family):
    code, out, err = _cli(
        ["check", family / "other.toml", "--origins", "--set", "stability.steps=50"], capsys
    )
    assert code == 0, err
    lines = out.splitlines()
    good, other = family / "good.toml", family / "other.toml"
    assert f"mass_ratio = 40.0  # {other}:8" in lines
    assert f'name = "other"  # {other}:5' in lines
    semichord = (FULL_CASES / "incompressible.toml").read_text().splitlines()
    number = next(n for n, line in enumerate(semichord, 1) if line.startswith("semichord"))
    assert f"semichord = 0.889  # {good}:{number} (inherited via {other})" in lines
    assert "steps = 50  # --set stability.steps=50" in lines
    assert "tolerance = 1e-06  # default" in lines
    assert any(line.startswith("density = 1.225  # from flow.atmosphere at ") for line in lines)
    # the annotated text is still the resolved case
    assert tomllib.loads(out)["section"]["mass_ratio"] == 40.0


def test_resolved_case_of_a_chain_names_its_files_and_reloads(capsys, family):
    code, out, err = _cli(["check", family / "other.toml"], capsys)
    assert code == 0, err
    assert f"# composed from: {family / 'good.toml'} ← {family / 'other.toml'}" in out
    again = family / "again.toml"
    again.write_text(out)
    _, second, _ = _cli(["check", again], capsys)
    assert tomllib.loads(second) == tomllib.loads(out)


def test_resolved_isa_case_reloads(capsys, tmp_path):
    code, out, err = _cli(
        ["check", PAPER / "full_scale_isa.toml", "--set", "flow.altitude=5000"], capsys
    )
    assert code == 0, err
    assert '# [flow] density and speed_of_sound: atmosphere = "isa" at 5000.0 m' in out
    assert "# derived: mass_ratio μ = m/(π ρ b²) = " in out
    again = tmp_path / "again.toml"
    again.write_text(out)
    _, second, _ = _cli(["check", again], capsys)
    assert tomllib.loads(second) == tomllib.loads(out)


def test_a_refused_chain_exits_2_with_one_line_per_problem(capsys, tmp_path):
    (tmp_path / "a.toml").write_text('schema = 1\nextends = "b.toml"\n')
    (tmp_path / "b.toml").write_text('schema = 1\nextends = "a.toml"\n')
    code, out, err = _cli(["run", tmp_path / "a.toml", "-o", tmp_path / "out"], capsys)
    assert code == 2 and out == ""
    a, b = tmp_path / "a.toml", tmp_path / "b.toml"
    assert err.splitlines() == [
        f"{b}:2: extends: extends 'a.toml' makes a cycle (chain: {a} → {b} → {a}) "
        f"(a case cannot extend itself through other files) (inherited via {a})",
        "aeroscale: 1 problem in the case; nothing was run",
    ]
    assert not (tmp_path / "out").exists()
