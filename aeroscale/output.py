"""Write a run's outputs atomically and print its summary.

Everything is written into a temporary sibling folder, which replaces the output folder in one
rename once complete; a failed or interrupted run leaves the previous outputs (or nothing),
never a half-written folder that looks whole.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from aeroscale.case.model import Case
from aeroscale.case.render import render_resolved
from aeroscale.errors import PluginError, UsageError
from aeroscale.providers import RecorderProvider
from aeroscale.results import Results

#: Written into every output folder; only folders holding it are ever replaced.
MARKER = ".aeroscale-run"


def check_output_folder(folder: Path) -> None:
    """Refuse an output path that is not a fresh or earlier aeroscale output folder.

    Raises
    ------
    UsageError
        If ``folder`` is a file, or an existing folder with content aeroscale did not write.
    """
    folder = Path(folder)
    if not folder.name or folder.name in (".", ".."):
        raise UsageError(f"{folder}: name the output folder itself (e.g. -o runs/my-case)")
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"{folder}: exists and is not a folder; choose another -o")
    if folder.is_dir() and any(folder.iterdir()) and not (folder / MARKER).exists():
        raise UsageError(
            f"{folder}: exists and is not an aeroscale output folder, so it is not replaced "
            "(choose another -o, or remove it)"
        )
    for parent in folder.parents:
        if parent.exists() and not parent.is_dir():
            raise UsageError(f"{parent}: is a file, so {folder} cannot be created")


def write_outputs(
    case: Case, results: Results, folder: Path, recorders: list[RecorderProvider]
) -> dict[str, Path]:
    """Write results.json, the resolved case and each recorder's file into ``folder``.

    The folder is assembled beside its destination and renamed into place; an existing
    destination is replaced only if it is an earlier aeroscale output folder.

    Returns the final path of each file, by role.

    Raises
    ------
    UsageError
        If the destination cannot be used or written (see :func:`check_output_folder`).
    PluginError
        If a recorder fails.
    """
    folder = Path(folder)
    writers: dict[str, tuple[str, Callable[[Path], object]]] = {
        "results": ("results.json", _json_writer(results.to_json())),
        "case": ("case.resolved.toml", lambda path: path.write_text(render_resolved(case))),
    }
    for recorder in recorders:
        writers[recorder.kind] = (
            f"{folder.name}{recorder.suffix}",
            _recorder_writer(recorder, results),
        )
    return write_folder(folder, writers)


def _json_writer(document: Any) -> Callable[[Path], object]:
    return lambda path: path.write_text(json.dumps(document, indent=2) + "\n")


@contextmanager
def recorder_call(kind: str) -> Iterator[None]:
    """Report whatever a recorder raises as that plugin's failure (exit code 3)."""
    try:
        yield
    except Exception as exc:
        raise PluginError(
            f"recorder '{kind}' failed: {type(exc).__name__}: {exc}"
            " (run with --no-record to skip the recording)"
        ) from exc


def _recorder_writer(recorder: RecorderProvider, results: Any) -> Callable[[Path], object]:
    def write(path: Path) -> None:
        with recorder_call(recorder.kind):
            recorder.record(results, path)

    return write


def write_folder(
    folder: Path, writers: Mapping[str, tuple[str, Callable[[Path], object]]]
) -> dict[str, Path]:
    """Write an aeroscale output folder atomically.

    Parameters
    ----------
    folder : Path
        The destination (see :func:`check_output_folder`).
    writers : mapping
        Role → (file name, function writing that file at the path it is given). If one
        raises, nothing of the new folder is left behind (an OS error becomes a usage error).

    Returns
    -------
    dict
        Role → final path of each file.
    """
    folder = Path(folder)
    check_output_folder(folder)
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(
            tempfile.mkdtemp(prefix=f".{folder.name}.", suffix=".partial", dir=folder.parent)
        )
        umask = os.umask(0)
        os.umask(umask)
        staging.chmod(0o777 & ~umask)
    except OSError as exc:
        raise UsageError(f"{folder}: cannot create the output folder: {exc.strerror}") from exc
    written: dict[str, Path] = {}
    try:
        (staging / MARKER).write_text("written by aeroscale; safe to replace\n")
        for role, (name, write) in writers.items():
            write(staging / name)
            written[role] = folder / name
        _replace_folder(staging, folder)
    except OSError as exc:
        shutil.rmtree(staging, ignore_errors=True)
        raise UsageError(f"{folder}: cannot write the outputs: {exc.strerror}") from exc
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return written


def _replace_folder(staging: Path, folder: Path) -> None:
    if folder.exists():
        trash = folder.with_name(f".{folder.name}.old-{os.getpid()}")
        os.replace(folder, trash)
        os.replace(staging, folder)
        shutil.rmtree(trash, ignore_errors=True)
    else:
        os.replace(staging, folder)


def _fmt(value: Any, spec: str = ".4f") -> str:
    return "—" if value is None else format(value, spec)


def summary(results: Results, case: Case) -> str:
    """A short human-readable table of a run's results."""
    doc = results.to_json()
    ol = doc["open_loop"]
    aero = case.providers["aerodynamics"].kind
    approx = case.providers["approximation"]
    lines = [
        f"case {doc['case']}: {aero} aerodynamics, {approx.kind} approximation, "
        f"{results.open_loop.method} method, V̄ searched in "
        f"[{ol['searched_speeds'][0]:g}, {ol['searched_speeds'][1]:g}]",
        f"{'':12}{'V̄':>9}{'V, m/s':>10}{'Mach':>8}{'ω/ω_α':>9}{'f, Hz':>9}  found at",
    ]
    for label in ("flutter", "divergence"):
        point = ol[label]
        if point is None:
            lines.append(
                f"{label:12}not found in the searched interval (widen [stability] "
                f"speeds to look further)"
            )
            continue
        where = (
            "matched point"
            if point["matched"] and point["aerodynamic_mach"] is not None
            else "Mach-independent aerodynamics"
            if point["aerodynamic_mach"] is None
            else f"M = {point['aerodynamic_mach']:.4f} (not matched)"
        )
        lines.append(
            f"{label:12}{point['speed']:9.4f}{point['speed_si']:10.2f}{point['mach']:8.4f}"
            f"{_fmt(point.get('frequency_ratio')):>9}{_fmt(point.get('frequency_hz'), '.2f'):>9}"
            f"  {where}"
        )
    used = "" if results.open_loop.method == "p" else " (the closed loop and simulations use it)"
    lines.append(
        f"RFA fit error (max relative, per element): {ol['rfa_fit_error']['max']:.2e}{used}"
    )
    lines += [f"note: {note}" for note in doc["notes"]]
    if doc["closed_loop"]:
        lines.append("closed loop:")
        for row in doc["closed_loop"]:
            state = "stable" if row["stable"] else "UNSTABLE"
            lines.append(
                f"  V̄ = {row['speed']:.4f} ({row['speed_ratio']:g} V̄_F): "
                f"max Re(λ) = {row['max_real_part']:+.4e}  {state}"
            )
    if doc["simulations"]:
        lines.append(
            f"{'simulation':18}{'V̄':>8}{'peak ξ':>10}{'peak α°':>9}{'peak β°':>9}"
            f"{'H, N·m/m':>11}{'P_av, W/m':>11}  {'saturated':10}outcome"
        )
        for sim in doc["simulations"]:
            lines.append(
                f"{sim['name']:18}{sim['speed']:8.4f}{sim['peak_plunge']:10.4f}"
                f"{math.degrees(sim['peak_pitch']):9.3f}{math.degrees(sim['peak_flap']):9.3f}"
                f"{_fmt(sim.get('peak_hinge_moment'), '.1f'):>11}"
                f"{_fmt(sim.get('average_power'), '.3g'):>11}  "
                f"{'yes' if sim['saturated'] else 'no':10}{sim.get('outcome', '')}"
            )
    return "\n".join(lines)
