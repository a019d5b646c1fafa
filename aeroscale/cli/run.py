"""``aeroscale run``: validate, analyse, write outputs, print a summary."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from aeroscale.case.load import load_case
from aeroscale.case.model import Case
from aeroscale.engine import run
from aeroscale.errors import CaseError
from aeroscale.folder import output_lock
from aeroscale.output import summary, write_outputs
from aeroscale.plugins import default_registry
from aeroscale.providers import RecorderProvider

FIGURES = "figures"


def run_command(
    path: Path, output: Path | None, json_only: bool, record: bool, figures: bool = False
) -> None:
    folder = output if output is not None else Path("runs") / path.stem
    case = load_case(path)
    if record:
        _check_recording_size(case, path)
    with output_lock(folder):  # refused before the analysis, and held until written
        _run_into(case, folder, json_only, record, figures)


def _run_into(case: Case, folder: Path, json_only: bool, record: bool, figures: bool) -> None:
    from aeroscale.cli.progress import run_progress

    with run_progress(case, enabled=not json_only) as progress:
        results = run(case, progress)
    recorders: list[RecorderProvider] = []
    registry = default_registry()
    for kind in registry.kinds("recorder"):
        provider = registry.get("recorder", kind).provider
        assert issubclass(provider, RecorderProvider)
        wanted = (record and provider.default_enabled) or (figures and kind == FIGURES)
        if wanted:
            recorder = provider()
            assert isinstance(recorder, RecorderProvider)
            recorders.append(recorder)
    written = write_outputs(case, results, folder, recorders)
    if json_only:
        print(json.dumps(results.to_json(), indent=2))
        return
    print(summary(results, case))
    print("written: " + ", ".join(str(p) for p in written.values()), file=sys.stdout)


def _check_recording_size(case: Case, path: Path) -> None:
    """Refuse a run whose recording would pass the limit, before anything runs (exit 2)."""
    from aeroscale.resources import MAX_RECORDING_BYTES, recording_bytes

    size = recording_bytes(case)
    if size > MAX_RECORDING_BYTES:
        raise CaseError.single(
            f"the recording would be about {size / 2**30:.3g} GiB (limit "
            f"{MAX_RECORDING_BYTES / 2**30:g} GiB)",
            file=str(path),
            section="simulation",
            key="duration",
            hint="shorten duration or simulate fewer speed_ratios, or run with --no-record",
        )
