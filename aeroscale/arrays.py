"""A run's arrays in one Parquet file beside ``results.json`` (``arrays.parquet``).

``results.json`` holds the numbers a run found; this file holds the arrays behind them — the
root loci (the V-g-f table per speed and root), the rational approximation (tabulated and
fitted loads per element and k, and its coefficients), every simulation's time histories and
Kalman estimates — so a report, a notebook or a spreadsheet can read them without running the
case again. The layout is long ("tidy"): one table whose ``table`` column names the array
family; the columns a family does not use are null. docs/arrays.md describes every column,
its unit and whether it is nondimensional or SI; :data:`SCHEMA` names the layout's version
(``aeroscale-arrays/3``), kept in the file's key-value metadata.

:func:`arrays_table` turns a :class:`~aeroscale.results.Results` into the rows (numerics
return data), :func:`write_arrays` writes them, :func:`read_arrays` reads a file back and
checks it as untrusted input (every column and type, the shapes, the schema version), and
:func:`results_from_arrays` rebuilds from it and the results document the
:class:`~aeroscale.results.Results` the figures draw.

pyarrow is imported inside the functions that use it (about 70 ms of CPU at import).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import MISSING, dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from aeroscale.errors import UsageError

FILE = "arrays.parquet"
SCHEMA = "aeroscale-arrays/3"
#: The layouts a reader accepts: ``/2`` is ``/3`` without the ``lco`` family, ``/1`` is ``/2``
#: without the ``loop`` family.
READABLE = ("aeroscale-arrays/1", "aeroscale-arrays/2", SCHEMA)
#: Key of the file's key-value metadata holding :data:`SCHEMA` and the run's scalars.
METADATA_KEY = b"aeroscale"
#: Every column, in file order, with its Arrow type (docs/arrays.md).
COLUMNS: dict[str, str] = {
    "table": "string",
    "series": "string",
    "run": "int32",
    "quantity": "string",
    "row": "int32",
    "col": "int32",
    "speed": "double",
    "speed_si": "double",
    "mach": "double",
    "reduced_frequency": "double",
    "time": "double",
    "real": "double",
    "imag": "double",
    "damping": "double",
    "frequency_ratio": "double",
    "frequency_hz": "double",
    "mode_name": "string",
    "value": "double",
}
#: The array families (values of the ``table`` column).
FAMILIES = ("locus", "critical", "rfa", "section", "simulation", "history", "loop", "lco")
#: RFA coefficient matrices stored under ``table = "rfa"`` (``series`` = the name).
RFA_MATRICES = ("c0", "c1", "c2", "d", "e", "r")
#: History quantities (``table = "history"``, ``quantity``): 2-D ones have a ``row`` index.
HISTORY_2D = ("state", "estimate", "commanded", "actuator_moment", "stop_moment", "saturation")
HISTORY_1D = ("power", "hinge_power", "power_coefficient", "aerodynamic_hinge_moment")
#: Rows of the file beyond which it is refused before being read further.
MAX_ROWS = 50_000_000
#: The largest ``arrays.parquet`` read back: the 2 GiB of time histories a case may hold
#: (docs/case-files.md, resource limits).
MAX_BYTES = 2 * 2**30
#: The columns a time-history row uses (docs/arrays.md); ``read_arrays(lean=True)`` reads
#: only these for the rows from the metadata's ``history_from`` on.
HISTORY_COLUMNS = ("table", "series", "run", "quantity", "row", "time", "value")


# -- writing ---------------------------------------------------------------------------------


@dataclass
class Rows:
    """The file's rows before pyarrow: per column, its values and where they are set.

    ``values[name]`` is a float64 or int64 array of :attr:`size` rows, for a string column
    the int32 codes into ``labels[name]``; ``valid[name]`` is False where the column does not
    apply to the row's family (null).
    """

    values: dict[str, np.ndarray]
    valid: dict[str, np.ndarray]
    labels: dict[str, list[str]]

    @property
    def size(self) -> int:
        return int(self.values["table"].size)


#: ``add(n, **columns)``: appends n rows (a column's value: one per row, or one for all).
Add = Callable[..., None]


def arrays_table(results: Any) -> Rows:
    """The file's rows for one run (see docs/arrays.md), without pyarrow."""
    chunks: list[tuple[int, dict[str, Any]]] = []
    histories: list[tuple[int, dict[str, Any]]] = []

    def add(n: int, **columns: Any) -> None:
        # the time histories after every other family: a reader that needs only their
        # values skips the other columns of those rows (:data:`HISTORY_COLUMNS`)
        (histories if columns.get("table") == "history" else chunks).append((n, columns))

    _locus_rows(add, results)
    _critical_rows(add, results.open_loop)
    _rfa_rows(add, results.open_loop.rfa)
    if results.section is not None:
        for name, value in _section_values(results.section).items():
            add(1, table="section", quantity=name, value=value)
    for i, sim in enumerate(results.simulations):
        _simulation_rows(add, i, sim)
    for i, response in enumerate(results.loop_responses):
        z = np.asarray(response.response, dtype=complex)
        add(
            z.size,
            table="loop",
            series=response.loop,
            run=i,
            quantity=response.law,
            speed=float(response.speed),
            frequency_ratio=np.asarray(response.omega, dtype=float),
            real=z.real,
            imag=z.imag,
            value=float(response.speed_ratio),
        )
    _lco_rows(add, results)
    return _concatenate(chunks + histories)


def _lco_rows(add: Add, results: Any) -> None:
    """``lco``: each LCO speed's Poincaré-section points (``series``: its branch)."""
    for i, entry in enumerate(getattr(results, "lco_arrays", None) or []):
        points = np.asarray(entry["poincare"], dtype=float)
        if not points.size:
            continue
        add(
            points.size,
            table="lco",
            series=entry["branch"],
            run=i,
            quantity="poincare",
            row=np.arange(points.size),
            speed=float(entry["speed"]),
            value=points,
        )


def _locus_rows(add: Add, results: Any) -> None:
    """``locus``: the open-loop and each closed-loop root locus, per speed and root, the roots
    named by mode (the closed loop's matched to the open loop's where the shapes agree)."""
    from aeroscale.model import modes as md

    scales = results.scales
    hz = scales.pitch_frequency / (2 * math.pi)
    ol = results.open_loop
    names = (
        md.name_columns(ol.locus.eigenvalues, results.section)
        if results.section is not None
        else md.ModeNames((md.LAG,) * ol.locus.eigenvalues.shape[1], ())
    )
    loci: list[tuple[str, int | None, Any, Any]] = [("open_loop", None, ol.locus, names)]
    for i, locus in enumerate(results.closed_loop_loci):
        same = locus.eigenvalues.shape == ol.locus.eigenvalues.shape
        closed = (
            md.match_columns(locus.eigenvalues, ol.locus.eigenvalues, names)
            if same
            else md.ModeNames((md.LAG,) * locus.eigenvalues.shape[1], names.structural)
        )
        loci.append(("closed_loop", i, locus, closed))
    for series, run, locus, locus_names in loci:
        ns, nr = locus.eigenvalues.shape
        speeds = np.repeat(np.asarray(locus.speeds, dtype=float), nr)
        lam = np.asarray(locus.eigenvalues).ravel()
        add(
            ns * nr,
            table="locus",
            series=series,
            run=run,
            row=np.tile(np.arange(nr), ns),
            speed=speeds,
            speed_si=speeds * scales.speed(1.0),
            mach=speeds * scales.mach(1.0),
            real=lam.real,
            imag=lam.imag,
            damping=np.asarray(locus.damping).ravel(),
            frequency_ratio=np.asarray(locus.frequency).ravel(),
            frequency_hz=np.asarray(locus.frequency).ravel() * hz,
            mode_name=np.asarray(np.tile(np.asarray(locus_names.names, dtype=object), ns)),
        )


def _critical_rows(add: Add, ol: Any) -> None:
    """``critical``: the flutter and divergence points' mode shapes and eigenvalues."""
    for label, point in (("flutter", ol.flutter), ("divergence", ol.divergence)):
        if point is None:
            continue
        inner = point.flutter if point.flutter is not None else point.divergence
        shape = np.asarray(inner.mode_shape, dtype=complex)
        eig = complex(point.flutter.eigenvalue) if point.flutter is not None else complex(0.0)
        add(
            shape.size,
            table="critical",
            series=label,
            row=np.arange(shape.size),
            speed=float(point.speed),
            real=shape.real,
            imag=shape.imag,
            frequency_ratio=None if point.flutter is None else point.flutter.frequency_ratio,
            mode_name=point.flutter.direction if point.flutter is not None else None,
            value=float(point.flutter.mode) if point.flutter is not None else None,
        )
        add(1, table="critical", series=label, quantity="eigenvalue", real=eig.real, imag=eig.imag)


def _rfa_rows(add: Add, rfa: Any) -> None:
    """``rfa``: the tabulated and fitted loads per element and k, the fit's error per element,
    the coefficient matrices and the lags."""
    k = np.asarray(rfa.reduced_frequencies, dtype=float)
    exact = np.asarray(rfa.exact)
    fitted = rfa.evaluate(1j * k)
    nk, n, _ = exact.shape
    kk = np.repeat(k, n * n)
    rows = np.tile(np.repeat(np.arange(n), n), nk)
    cols = np.tile(np.arange(n), nk * n)
    for series, values in (("tabulated", exact), ("fitted", fitted)):
        flat = np.asarray(values).ravel()
        add(
            flat.size,
            table="rfa",
            series=series,
            row=rows,
            col=cols,
            reduced_frequency=kk,
            real=flat.real,
            imag=flat.imag,
        )
    for series, matrix in (("error", rfa.fit_error), *((s, getattr(rfa, s)) for s in RFA_MATRICES)):
        values = np.atleast_2d(np.asarray(matrix, dtype=float))
        r, c = values.shape
        add(
            values.size,
            table="rfa",
            series=series,
            row=np.repeat(np.arange(r), c),
            col=np.tile(np.arange(c), r),
            value=values.ravel(),
        )
    lags = np.asarray(rfa.lags, dtype=float)
    add(lags.size, table="rfa", series="lags", row=np.arange(lags.size), value=lags)


def _concatenate(chunks: list[tuple[int, dict[str, Any]]]) -> Rows:
    values: dict[str, np.ndarray] = {}
    valid: dict[str, np.ndarray] = {}
    labels: dict[str, list[str]] = {}
    for name, kind in COLUMNS.items():
        parts, masks = [], []
        codes: dict[str, int] = {}
        for n, columns in chunks:
            value = columns.get(name)
            masks.append(np.full(n, value is not None))
            if kind == "string":
                if isinstance(value, np.ndarray):
                    part = np.asarray([codes.setdefault(str(v), len(codes)) for v in value])
                else:
                    code = 0 if value is None else codes.setdefault(str(value), len(codes))
                    part = np.full(n, code)
                part = part.astype(np.int32)
            elif kind == "int32":
                part = np.broadcast_to(np.asarray(0 if value is None else value, np.int64), (n,))
            else:
                part = np.broadcast_to(
                    np.asarray(math.nan if value is None else value, float), (n,)
                )
            parts.append(part)
        values[name] = np.concatenate(parts) if parts else np.empty(0)
        valid[name] = np.concatenate(masks) if masks else np.empty(0, dtype=bool)
        labels[name] = list(codes)
    return Rows(values, valid, labels)


def _section_values(section: Any) -> dict[str, float]:
    values = {
        f.name: float(value)
        for f in fields(section)
        if isinstance(value := getattr(section, f.name), int | float) and f.name != "flap"
    }
    if section.damping_ratios is not None:  # per-DOF ζ
        for name, ratio in zip(section.dof_names, section.damping_ratios, strict=True):
            values[f"damping_ratio.{name}"] = float(ratio)
    if section.damping == "modal":
        values["damping_modal"] = 1.0
    for i, spring in enumerate(section.nonlinearities):
        for key in ("dof", "freeplay", "offset", "cubic"):
            values[f"spring.{i}.{key}"] = float(getattr(spring, key))
    if section.flap is not None:
        flap = section.flap
        values.update({f"flap.{f.name}": float(getattr(flap, f.name)) for f in fields(flap)})
    return values


def _simulation_rows(add: Any, i: int, sim: Any) -> None:
    r = sim.response
    scalar = {
        "dof": float(sim.dof),
        "mass_ratio": sim.mass_ratio,
        "time_step": r.time_step,
        "t1": sim.t1,
        "t2": math.nan if sim.t2 is None else sim.t2,
        "average_power": sim.average_power,
        "average_hinge_power": sim.average_hinge_power,
        "average_aerodynamic_power": sim.average_aerodynamic_power,
        "forced_until": math.nan if sim.forced_until is None else sim.forced_until,
        "overflow_at": math.nan if sim.overflow_at is None else sim.overflow_at,
        "speed_ratio": math.nan if sim.speed_ratio is None else sim.speed_ratio,
    }
    common = {
        "table": "simulation",
        "series": sim.name,
        "run": i,
        "speed": sim.speed,
        "mach": sim.mach,
    }
    for name, value in scalar.items():
        add(1, quantity=name, value=float(value), **common)
    for j, (input_name, limit, surface) in enumerate(
        zip(sim.input_names, sim.limits, sim.surfaces, strict=True)
    ):
        surface_value = math.nan if surface is None else float(surface)
        add(1, quantity="input", row=j, mode_name=input_name, value=surface_value, **common)
        for key in ("deflection", "rate", "hinge_moment"):
            add(1, quantity=f"limit_{key}", row=j, value=float(getattr(limit, key)), **common)
    for quantity, roots in (
        ("closed_loop", sim.closed_loop),
        ("observer_pole", sim.observer_poles),
    ):
        if roots is None:
            continue
        roots = np.asarray(roots, dtype=complex)
        add(
            roots.size,
            quantity=quantity,
            row=np.arange(roots.size),
            real=roots.real,
            imag=roots.imag,
            **common,
        )
    time = np.asarray(r.time, dtype=float)
    history = {"table": "history", "series": sim.name, "run": i, "speed": sim.speed}
    two_d = {
        "state": r.states,
        "estimate": r.estimates,
        "commanded": r.commanded,
        "actuator_moment": r.actuator_moment,
        "stop_moment": r.stop_moment,
        "saturation": r.saturation,
    }
    for quantity, values in two_d.items():
        if values is None:
            continue
        values = np.asarray(values, dtype=float)
        for j in range(values.shape[1]):
            add(time.size, quantity=quantity, row=j, time=time, value=values[:, j], **history)
    for quantity in HISTORY_1D:
        series = np.asarray(getattr(sim, quantity), dtype=float)
        add(time.size, quantity=quantity, time=time, value=series, **history)


def write_arrays(path: Path, results: Any) -> None:
    """Write ``results``'s arrays to ``path`` (Parquet, :data:`SCHEMA`)."""
    import pyarrow as pa  # lazy: about 70 ms of CPU, only runs that store arrays pay it
    import pyarrow.parquet as pq

    rows = arrays_table(results)
    arrays = []
    for name, kind in COLUMNS.items():
        mask = ~rows.valid[name]
        values = rows.values[name]
        if kind == "string":
            # few distinct labels over many rows: dictionary-encoded (the codes are built
            # per chunk of rows; an object array of 1.5 M strings took seconds)
            indices = pa.array(values, type=pa.int32(), mask=mask)
            dictionary = pa.array(rows.labels[name], type=pa.string())
            arrays.append(pa.DictionaryArray.from_arrays(indices, dictionary))
        else:
            arrays.append(
                pa.array(
                    values, type=getattr(pa, "float64" if kind == "double" else kind)(), mask=mask
                )
            )
    ol = results.open_loop
    meta = {
        "schema": SCHEMA,
        "case": results.case_name,
        "method": ol.method,
        "locus_mach": ol.locus_mach,
        "mach_dependent": bool(ol.mach_dependent),
        "searched_speeds": list(ol.speeds),
        "structural_modes": list(_structural(results)),
    }
    table_codes = rows.values["table"]
    labels = rows.labels["table"]
    history = (
        np.flatnonzero(table_codes == labels.index("history"))
        if "history" in labels
        else np.empty(0, dtype=np.intp)
    )
    first = int(history[0]) if history.size else rows.size
    meta["history_from"] = first
    schema = pa.schema([pa.field(n, a.type) for n, a in zip(COLUMNS, arrays, strict=True)])
    schema = schema.with_metadata({METADATA_KEY: json.dumps(meta).encode()})
    table = pa.Table.from_arrays(arrays, schema=schema)
    # the histories start a row group, so that a reader can take their columns alone
    with pq.ParquetWriter(path, schema, compression="zstd") as writer:
        for part in (table.slice(0, first), table.slice(first)):
            if part.num_rows:
                writer.write_table(part)


def _structural(results: Any) -> tuple[str, ...]:
    if results.section is None:
        return ()
    from aeroscale.model import modes as md

    return md.in_vacuo_modes(results.section)[1]


# -- reading ---------------------------------------------------------------------------------


class ArraysError(UsageError):
    """``arrays.parquet`` is unreadable or not this layout (exit 4, naming the file)."""


@dataclass
class StoredArrays:
    """A checked ``arrays.parquet``: its metadata and its rows grouped for lookup.

    Attributes
    ----------
    path : Path
    meta : dict
        The file's metadata (``schema``, ``case``, ``method``, ``locus_mach``, ...).
    columns : dict of ndarray
        Numeric columns as float64 (null → NaN) and ``run``, ``row``, ``col`` as int64 (null
        → −1).
    codes, labels : dict of ndarray
        The string columns: per row a code into ``labels[name]`` (−1 for null; the last label
        is ``None``); :meth:`text` reads one.
    groups : dict
        ``(table, series, run, quantity)`` → row indices, in file order.
    """

    path: Path
    meta: dict[str, Any]
    columns: dict[str, np.ndarray]
    codes: dict[str, np.ndarray]
    labels: dict[str, np.ndarray]
    groups: dict[tuple[str | None, str | None, int, str | None], np.ndarray]

    def text(self, name: str, i: int) -> str | None:
        """The string column ``name`` at row ``i`` (``None`` for null)."""
        value = self.labels[name][self.codes[name][i]]
        return None if value is None else str(value)

    def rows(
        self, table: str, series: str | None = None, run: int = -1, quantity: str | None = None
    ) -> np.ndarray:
        """The row indices of one group (empty if the file has none)."""
        return self.groups.get((table, series, run, quantity), np.empty(0, dtype=np.intp))

    def fail(self, what: str) -> ArraysError:
        return ArraysError(
            f"{self.path}: {what}; the file is damaged or was not written by this aeroscale "
            "(rerun the case to write it again)"
        )


def read_arrays(path: Path, lean: bool = False) -> StoredArrays:
    """Read and check ``arrays.parquet`` (untrusted input).

    ``lean``: for a file whose time histories start a row group (the metadata's
    ``history_from``; a file without it is read whole), read only
    :data:`HISTORY_COLUMNS` of the history rows; every other column is then only
    ``history_from`` rows long (the rows before the histories), which is all that a
    reader of those families indexes. The report reads so: about a third of the cells;
    its peak memory about half the whole read's (docs/performance.md).

    Raises
    ------
    ArraysError
        If the file cannot be read as Parquet, has another schema version, lacks a column or
        has one of another type, or has more than :data:`MAX_ROWS` rows (exit 4).
    """
    import pyarrow as pa  # lazy: only a reader of stored arrays pays the import
    import pyarrow.parquet as pq

    from aeroscale.folder_files import check_folder_file

    # Unopened first: a pipe would block pyarrow's reader, a huge file exhaust memory.
    check_folder_file(path, MAX_BYTES)

    def fail(what: str) -> ArraysError:
        return StoredArrays(path, {}, {}, {}, {}, {}).fail(what)

    try:
        # Memory-mapped and on one thread: the columns decode in about a third of the CPU
        # time of pyarrow's thread pool, whose threads only compete on a loaded machine
        # (docs/performance.md, "report from a stored folder").
        handle = pq.ParquetFile(path, memory_map=True)
        if handle.metadata.num_rows > MAX_ROWS:
            raise fail(f"{handle.metadata.num_rows} rows, more than the {MAX_ROWS} accepted")
        meta = _metadata(handle.schema_arrow.metadata)
        if meta is None:
            raise fail("no aeroscale metadata")
        if meta.get("schema") not in READABLE:
            raise fail(f"layout {meta.get('schema')!r}, not {SCHEMA!r}")
        split = _history_group(handle, meta) if lean else None
        if split is None:
            table = handle.read(use_threads=False)
            columns, codes_of, labels_of = _whole(table, fail)
        else:
            columns, codes_of, labels_of = _in_batches(handle, split, fail)
    except ArraysError:
        raise
    except OSError as exc:
        raise fail(f"cannot be read: {exc.strerror or exc}") from exc
    except (pa.ArrowException, ValueError) as exc:
        raise fail(f"not a readable Parquet file ({str(exc).splitlines()[0][:200]})") from exc
    # the families present: a count per code (a null, −1, counted as the last label, None)
    present = np.flatnonzero(np.bincount(codes_of["table"] + 1, minlength=1)) - 1
    names = {labels_of["table"][code] for code in present.tolist()}
    if not names <= set(FAMILIES):
        raise fail(f"unknown table(s) {sorted(str(n) for n in names - set(FAMILIES))}")
    if split is not None:
        history = labels_of["table"][codes_of["table"][int(meta["history_from"]) :]]
        if np.any(history != "history"):
            raise fail("rows other than time histories after 'history_from'")
    return StoredArrays(
        path, meta, columns, codes_of, labels_of, _group(columns, codes_of, labels_of)
    )


def _whole(table: Any, fail: Callable[[str], ArraysError]) -> tuple[dict[str, Any], ...]:
    """Every column of a table read whole, as NumPy (see :class:`StoredArrays`)."""
    columns: dict[str, np.ndarray] = {}
    codes_of: dict[str, np.ndarray] = {}
    labels_of: dict[str, np.ndarray] = {}
    for name, kind in COLUMNS.items():
        if name not in table.schema.names:
            raise fail(f"no column {name!r}")
        converted = _column(table.column(name).combine_chunks(), name, kind, fail)
        if kind == "string":
            codes_of[name], labels_of[name] = converted
        else:
            columns[name] = converted
    return columns, codes_of, labels_of


#: Rows decoded at a time by the lean read: its peak memory is the NumPy columns and one batch.
BATCH_ROWS = 1 << 17


def _in_batches(
    handle: Any, split: int, fail: Callable[[str], ArraysError]
) -> tuple[dict[str, Any], ...]:
    """The lean read: every column of the row groups before ``split``, then
    :data:`HISTORY_COLUMNS` of the others, decoded :data:`BATCH_ROWS` at a time into NumPy
    columns allocated once (a whole-table read holds the Arrow table and its NumPy copy at
    once)."""
    names = handle.schema_arrow.names
    for name in COLUMNS:
        if name not in names:
            raise fail(f"no column {name!r}")
    sizes = [handle.metadata.row_group(g).num_rows for g in range(handle.metadata.num_row_groups)]
    head, total = sum(sizes[:split]), sum(sizes)
    columns: dict[str, np.ndarray] = {}
    codes_of: dict[str, np.ndarray] = {}
    labels: dict[str, list[Any]] = {}
    for name, kind in COLUMNS.items():
        size = total if name in HISTORY_COLUMNS else head
        if kind == "string":
            codes_of[name], labels[name] = np.empty(size, dtype=np.int64), []
        else:
            columns[name] = np.empty(size, dtype=np.int64 if kind == "int32" else float)
    parts = [
        (list(range(split)), list(COLUMNS), 0, head),
        (list(range(split, len(sizes))), list(HISTORY_COLUMNS), head, total),
    ]
    for groups, wanted, start, end in parts:
        batches = handle.iter_batches(
            batch_size=BATCH_ROWS, row_groups=groups, columns=wanted, use_threads=False
        )
        for batch in batches:
            stop = start + batch.num_rows
            if stop > end:
                raise fail("more rows than its row groups say")
            for name in wanted:
                kind = COLUMNS[name]
                converted = _column(batch.column(name), name, kind, fail)
                if kind == "string":
                    codes, own = converted
                    known = labels[name]
                    for label in own[:-1]:
                        if label not in known:
                            known.append(label)
                    lookup = [known.index(label) for label in own[:-1]]
                    codes_of[name][start:stop] = np.asarray([*lookup, -1], dtype=np.int64)[codes]
                else:
                    columns[name][start:stop] = converted
            start = stop
        if start != end:
            raise fail("fewer rows than its row groups say")
    labels_of = {name: np.asarray([*known, None], dtype=object) for name, known in labels.items()}
    return columns, codes_of, labels_of


def _metadata(raw: Any) -> dict[str, Any] | None:
    value = (raw or {}).get(METADATA_KEY)
    try:
        meta = json.loads(value.decode("utf-8")) if value is not None else None
    except (UnicodeDecodeError, ValueError):
        meta = None
    return meta if isinstance(meta, dict) else None


def _history_group(handle: Any, meta: dict[str, Any]) -> int | None:
    """The index of the row group at which the histories start (``history_from``), or
    ``None`` when the file has none there (an older file, or nothing after it)."""
    first = meta.get("history_from")
    if not isinstance(first, int) or isinstance(first, bool):
        return None
    start = 0
    for group in range(handle.metadata.num_row_groups):
        if start == first:
            return group
        start += handle.metadata.row_group(group).num_rows
    return None


def _column(column: Any, name: str, kind: str, fail: Callable[[str], ArraysError]) -> Any:
    """One column as NumPy: a string column as ``(codes, labels)``, checked."""
    import pyarrow as pa

    if kind == "string":
        if pa.types.is_string(column.type):
            column = column.dictionary_encode()
        if not (pa.types.is_dictionary(column.type) and pa.types.is_string(column.type.value_type)):
            raise fail(f"column {name!r} is {column.type}, not string")
        codes = _integers(column.indices)
        labels = np.asarray([*column.dictionary.to_pylist(), None], dtype=object)
        if codes.size and (codes.min() < -1 or codes.max() >= labels.size - 1):
            raise fail(f"column {name!r} has dictionary codes out of range")
        return codes, labels
    expected = {"int32": pa.int32(), "double": pa.float64()}[kind]
    if column.type != expected:
        raise fail(f"column {name!r} is {column.type}, not {expected}")
    if kind == "int32":
        return _integers(column)
    return np.asarray(column.to_numpy(zero_copy_only=False), dtype=float)  # null → NaN


def _integers(column: Any) -> np.ndarray:
    """An integer Arrow column as int64, null → −1. Through NumPy (a null reads as NaN, an
    int32 exactly as a float64) rather than ``fill_null``, whose pyarrow.compute import alone
    costs about 0.2 s of CPU."""
    values = column.to_numpy(zero_copy_only=False)
    if column.null_count:
        values = np.where(np.isnan(values), -1.0, values)
    return np.asarray(values, dtype=np.int64)


def _group(
    columns: dict[str, np.ndarray], codes: dict[str, np.ndarray], labels: dict[str, np.ndarray]
) -> dict[Any, np.ndarray]:
    """Row indices per (table, series, run, quantity), in file order.

    The writer puts each group's rows together, so the groups are found where the key
    changes (no sort); a group split over several places (a file written otherwise) is
    joined, in file order.
    """
    if codes["table"].size == 0:
        return {}
    key = np.zeros(codes["table"].size, dtype=np.int64)
    for part in (codes["table"], codes["series"], columns["run"], codes["quantity"]):
        shifted = part - part.min()
        key = key * (int(shifted.max()) + 1) + shifted
    starts = np.concatenate([[0], np.flatnonzero(np.diff(key)) + 1])
    stops = np.concatenate([starts[1:], [key.size]])
    run = columns["run"]

    def text(name: str, i: int) -> Any:
        return labels[name][codes[name][i]]

    out: dict[Any, np.ndarray] = {}
    for start, stop in zip(starts.tolist(), stops.tolist(), strict=True):
        group = (
            text("table", start),
            text("series", start),
            int(run[start]),
            text("quantity", start),
        )
        block = np.arange(start, stop)
        previous = out.get(group)
        out[group] = block if previous is None else np.concatenate([previous, block])
    return out


# -- rebuilding the run the figures draw -----------------------------------------------------


def results_from_arrays(document: dict[str, Any], stored: StoredArrays) -> Any:
    """The :class:`~aeroscale.results.Results` a report draws, from ``results.json`` and the
    arrays (no analysis runs). Scalars the figures need come from the file; the document
    gives the scales, the case name, the closed-loop rows and the notes.

    Raises
    ------
    ArraysError
        If a family's rows do not make whole arrays (a damaged file).
    """
    from aeroscale.contracts import ActuatorLimits
    from aeroscale.model.section import FlapProperties, Scales, TypicalSection
    from aeroscale.model.timeloop import TimeResponse
    from aeroscale.results import ClosedLoopPoint, Results, SimulationResult

    try:
        scales = Scales(**{f.name: float(document["scales"][f.name]) for f in fields(Scales)})
    except (KeyError, TypeError, ValueError) as exc:
        raise stored.fail("results.json has no complete 'scales' to go with it") from exc
    method = str(stored.meta.get("method", "pk"))
    open_locus = _locus(stored, "open_loop", -1, method)
    if open_locus is None:
        raise stored.fail("no open-loop locus")
    closed: list[Any] = []
    while (next_locus := _locus(stored, "closed_loop", len(closed), method)) is not None:
        closed.append(next_locus)
    simulations = [
        _simulation(stored, run, name, scales, ActuatorLimits, TimeResponse, SimulationResult)
        for run, name in _simulation_runs(stored)
    ]
    return Results(
        case_name=str(document.get("case") or stored.meta.get("case") or "?"),
        settings={},
        scales=scales,
        open_loop=_open_loop(document, stored, method, open_locus, scales),
        closed_loop=[ClosedLoopPoint.from_row(row) for row in document.get("closed_loop") or []],
        closed_loop_flutter=document.get("closed_loop_flutter"),
        closed_loop_loci=closed,
        simulations=simulations,
        notes=list(document.get("notes") or []),
        section=_section(stored, TypicalSection, FlapProperties),
        loop_responses=_loop_responses(stored),
        lco=_lco_keys(document),
    )


def _lco_keys(document: dict[str, Any]) -> dict[str, Any] | None:
    """The ``open_loop.lco*`` keys of a results document (checked by its schema), or
    ``None`` for a run without an ``[lco]`` analysis."""
    open_loop = document.get("open_loop") or {}
    if "lco" not in open_loop:
        return None
    return {k: v for k, v in open_loop.items() if k.startswith("lco")}


def _locus(stored: StoredArrays, series: str, run: int, method: str) -> Any:
    """A stored root locus (``None`` when there is none), checked to be a speeds × roots grid."""
    from aeroscale.model.stability import RootLocus

    c = stored.columns
    index = stored.rows("locus", series, run)
    if index.size == 0:
        return None
    rows = c["row"][index]
    n_roots = int(rows.max()) + 1
    if index.size % n_roots or not np.array_equal(
        rows, np.tile(np.arange(n_roots), index.size // n_roots)
    ):
        raise stored.fail(f"the {series} locus is not a whole speeds × roots grid")
    lam = (c["real"][index] + 1j * c["imag"][index]).reshape(-1, n_roots)
    speeds = c["speed"][index].reshape(-1, n_roots)[:, 0]
    return RootLocus(speeds, lam, method)


def _open_loop(
    document: dict[str, Any], stored: StoredArrays, method: str, locus: Any, scales: Any
) -> Any:
    """The open loop: the stored locus, critical points and RFA (whether a point was matched
    comes from the results document; the points carry the case's scales and the method, as a
    live run's do, so the recorder and the SI values work on them)."""
    from aeroscale.contracts import RationalApproximation
    from aeroscale.results import OpenLoop

    meta = stored.meta
    mach_dependent = bool(meta.get("mach_dependent", False))
    locus_mach = float(meta.get("locus_mach", 0.0))
    written = document.get("open_loop") or {}
    points = {
        label: replace(
            _critical(stored, label, written.get(label), locus_mach, mach_dependent),
            scales=scales,
            method=method,
        )
        for label in ("flutter", "divergence")
        if stored.rows("critical", label).size
    }
    searched = meta.get("searched_speeds") or [locus.speeds[0], locus.speeds[-1]]
    return OpenLoop(
        method=method,
        locus=locus,
        flutter=points.get("flutter"),
        divergence=points.get("divergence"),
        rfa=_rfa(stored, RationalApproximation),
        locus_mach=locus_mach,
        speeds=(float(searched[0]), float(searched[1])),
        mach_dependent=mach_dependent,
    )


def _critical(
    stored: StoredArrays, label: str, found: Any, locus_mach: float, mach_dependent: bool
) -> Any:
    """The stored flutter or divergence point (``found``: its entry in the document)."""
    from aeroscale.model.stability import DivergencePoint, FlutterPoint
    from aeroscale.results import CriticalPoint

    c = stored.columns
    index = stored.rows("critical", label)
    shape = c["real"][index] + 1j * c["imag"][index]
    speed = float(c["speed"][index[0]])
    entry: dict[str, Any] = found if isinstance(found, dict) else {}
    flutter = divergence = None
    if label == "flutter":
        eig_rows = stored.rows("critical", label, -1, "eigenvalue")
        if eig_rows.size != 1:
            raise stored.fail("the flutter point has no eigenvalue")
        flutter = FlutterPoint(
            speed,
            float(c["frequency_ratio"][index[0]]),
            complex(c["real"][eig_rows[0]], c["imag"][eig_rows[0]]),
            shape,
            int(c["value"][index[0]]),
            stored.text("mode_name", int(index[0])) or "destabilising",
        )
    else:
        divergence = DivergencePoint(speed, shape.real)
    return CriticalPoint(
        label, flutter, divergence, locus_mach, mach_dependent, bool(entry.get("matched", True))
    )


def _loop_responses(stored: StoredArrays) -> list[Any]:
    """Each loop's frequency response (``table = "loop"``), in run order."""
    from aeroscale.model.margins import LoopResponse

    c = stored.columns
    keys = sorted(
        (run, series, quantity)
        for (table, series, run, quantity) in stored.groups
        if table == "loop"
    )
    if [run for run, _, _ in keys] != list(range(len(keys))):
        raise stored.fail("the loop responses are not numbered 0, 1, …")
    out = []
    for run, loop, law in keys:
        if loop is None or law is None:
            raise stored.fail(f"loop response {run} has no loop or law")
        index = stored.rows("loop", loop, run, law)
        speed, ratio = c["speed"][index], c["value"][index]
        if not (np.all(speed == speed[0]) and np.all(ratio == ratio[0])):
            raise stored.fail(f"loop response {run} is not at one speed")
        out.append(
            LoopResponse(
                float(speed[0]),
                float(ratio[0]),
                str(law),
                str(loop),
                c["frequency_ratio"][index],
                c["real"][index] + 1j * c["imag"][index],
            )
        )
    return out


def _simulation_runs(stored: StoredArrays) -> list[tuple[int, str]]:
    """(run index, simulation name) of each stored simulation, in run order."""
    runs = sorted(
        (run, str(series))
        for (table, series, run, quantity) in stored.groups
        if table == "simulation" and quantity == "dof" and series is not None
    )
    if [run for run, _ in runs] != list(range(len(runs))):
        raise stored.fail("the simulations are not numbered 0, 1, …")
    return runs


def _matrix(stored: StoredArrays, index: np.ndarray, what: str) -> np.ndarray:
    c = stored.columns
    if index.size == 0:
        raise stored.fail(f"no {what}")
    rows, cols = c["row"][index], c["col"][index]
    if rows.min() < 0 or cols.min() < 0:
        raise stored.fail(f"the {what} has rows without an index")
    shape = (int(rows.max()) + 1, int(cols.max()) + 1)
    if index.size != shape[0] * shape[1]:
        raise stored.fail(f"the {what} is not a whole matrix")
    out = np.full(shape, math.nan)
    out[rows, cols] = c["value"][index]
    return out


def _rfa(stored: StoredArrays, cls: Any) -> Any:
    c = stored.columns
    tab = stored.rows("rfa", "tabulated")
    if tab.size == 0:
        raise stored.fail("no tabulated aerodynamics (table 'rfa')")
    n = int(c["row"][tab].max()) + 1
    if tab.size % (n * n):
        raise stored.fail("the tabulated aerodynamics are not a whole k × n × n grid")
    exact = (c["real"][tab] + 1j * c["imag"][tab]).reshape(-1, n, n)
    k = c["reduced_frequency"][tab].reshape(-1, n * n)[:, 0]
    empty = {"d": (n, 0), "e": (0, n), "r": (0, 0)}
    matrices = {}
    for name in RFA_MATRICES:
        index = stored.rows("rfa", name)
        if index.size:
            matrices[name] = _matrix(stored, index, f"RFA matrix {name}")
        elif name in empty:  # no lag states
            matrices[name] = np.zeros(empty[name])
        else:
            raise stored.fail(f"no RFA matrix {name}")
    for name in ("c0", "c1", "c2"):
        if matrices[name].shape != (n, n):
            raise stored.fail(f"RFA matrix {name} is not {n} × {n}")
    lags = tuple(float(x) for x in c["value"][stored.rows("rfa", "lags")])
    error = _matrix(stored, stored.rows("rfa", "error"), "RFA fit error")
    return cls(*(matrices[name] for name in RFA_MATRICES), lags, k, exact, error)


def _section(stored: StoredArrays, section_cls: Any, flap_cls: Any) -> Any:
    c = stored.columns
    values: dict[str, float] = {}
    for (table, _, _, quantity), index in stored.groups.items():
        if table == "section" and quantity is not None:
            values[str(quantity)] = float(c["value"][index[0]])
    if not values:
        return None
    try:
        flap = None
        if any(k.startswith("flap.") for k in values):
            flap = flap_cls(**{f.name: values[f"flap.{f.name}"] for f in fields(flap_cls)})
        plain = {
            f.name: values[f.name]
            for f in fields(section_cls)
            if f.name in values or f.default is MISSING
        }
    except KeyError as exc:
        raise stored.fail(f"the section lacks {exc.args[0]!r}") from exc
    plain.pop("flap", None)
    return section_cls(**plain, flap=flap, **_section_extras(values))


def _section_extras(values: dict[str, float]) -> dict[str, Any]:
    """The per-DOF ratios, the damping model and the springs of a stored section."""
    from aeroscale.contracts import DOF_NAMES
    from aeroscale.model.section import Nonlinearity

    extras: dict[str, Any] = {}
    ratios = [values.get(f"damping_ratio.{name}") for name in DOF_NAMES]
    if ratios[0] is not None:
        extras["damping_ratios"] = tuple(r for r in ratios if r is not None)
    if values.get("damping_modal") == 1.0:
        extras["damping"] = "modal"
    springs, i = [], 0
    while f"spring.{i}.dof" in values:
        dof = int(values[f"spring.{i}.dof"])
        springs.append(
            Nonlinearity(
                DOF_NAMES[dof],
                dof,
                values[f"spring.{i}.freeplay"],
                values[f"spring.{i}.offset"],
                values[f"spring.{i}.cubic"],
            )
        )
        i += 1
    if springs:
        extras["nonlinearities"] = tuple(springs)
    return extras


@dataclass(frozen=True)
class _StoredRun:
    """One stored simulation's rows (``table`` = ``simulation`` or ``history``, ``series`` =
    its name, ``run`` = its index)."""

    stored: StoredArrays
    name: str
    run: int

    def scalar(self, quantity: str) -> float | None:
        """A scalar (``None`` where stored as NaN); refuses a missing one."""
        index = self.stored.rows("simulation", self.name, self.run, quantity)
        if index.size != 1:
            raise self.stored.fail(f"simulation {self.name!r} (run {self.run}) has no {quantity!r}")
        value = float(self.stored.columns["value"][index[0]])
        return None if math.isnan(value) else value

    def history(self, quantity: str, two_d: bool) -> np.ndarray | None:
        """A time history, (N,) or (N, columns); ``None`` when not stored."""
        c = self.stored.columns
        index = self.stored.rows("history", self.name, self.run, quantity)
        if index.size == 0:
            return None
        if not two_d:
            return c["value"][index]
        n_cols = int(c["row"][index].max()) + 1
        if index.size % n_cols:
            raise self.stored.fail(f"the {quantity} history of {self.name!r} is not whole")
        return c["value"][index].reshape(n_cols, -1).T.copy()

    def by_row(self, quantity: str) -> np.ndarray:
        """The row indices of a per-input quantity, in input order."""
        index = self.stored.rows("simulation", self.name, self.run, quantity)
        return index[np.argsort(self.stored.columns["row"][index], kind="stable")]

    def roots(self, quantity: str) -> np.ndarray | None:
        """Complex roots (closed-loop or observer poles); ``None`` when not stored."""
        c = self.stored.columns
        index = self.stored.rows("simulation", self.name, self.run, quantity)
        return None if index.size == 0 else c["real"][index] + 1j * c["imag"][index]


def _simulation_inputs(
    run: _StoredRun, limits_cls: Any
) -> tuple[np.ndarray, tuple[int | None, ...], tuple[Any, ...]]:
    """The inputs' rows, the surface each moves and their limits."""
    c = run.stored.columns
    inputs = run.by_row("input")
    surfaces = tuple(None if math.isnan(c["value"][i]) else int(c["value"][i]) for i in inputs)
    bounds = [
        c["value"][run.by_row(f"limit_{key}")] for key in ("deflection", "rate", "hinge_moment")
    ]
    if any(len(b) != len(inputs) for b in bounds):
        raise run.stored.fail(
            f"simulation {run.name!r} (run {run.run}): the limits do not match the inputs"
        )
    limits = tuple(
        limits_cls(float(a), float(b), float(h)) for a, b, h in zip(*bounds, strict=True)
    )
    return inputs, surfaces, limits


def _histories(run: _StoredRun) -> tuple[np.ndarray, dict[str, np.ndarray | None]]:
    """The states (N, n) and every other stored history (``None``: not stored), each checked
    to have N samples."""
    states = run.history("state", True)
    if states is None:
        raise run.stored.fail(f"simulation {run.name!r} (run {run.run}) has no states")
    n = states.shape[0]
    out = {q: run.history(q, False) for q in HISTORY_1D}
    out.update({q: run.history(q, True) for q in HISTORY_2D[1:]})
    for q, v in out.items():
        if v is not None and v.shape[0] != n:
            raise run.stored.fail(
                f"the {q} history of {run.name!r} has {v.shape[0]} samples, not {n}"
            )
    return states, out


def _simulation(
    stored: StoredArrays,
    run: int,
    name: str,
    scales: Any,
    limits_cls: Any,
    response_cls: Any,
    cls: Any,
) -> Any:
    """One stored simulation as a :class:`~aeroscale.results.SimulationResult` (an input's
    histories not stored are zeros)."""
    c, rows = stored.columns, _StoredRun(stored, name, run)
    states, histories = _histories(rows)
    n = states.shape[0]
    time = c["time"][stored.rows("history", name, run, "state")][:n]
    inputs, surfaces, limits = _simulation_inputs(rows, limits_cls)
    zeros, blank = np.zeros((n, len(inputs))), np.zeros(n)

    def given(quantity: str, default: np.ndarray) -> np.ndarray:
        v = histories[quantity]
        return default if v is None else v

    response = response_cls(
        time=time,
        states=states,
        estimates=histories["estimate"],
        commanded=given("commanded", zeros),
        actuator_moment=given("actuator_moment", zeros),
        stop_moment=given("stop_moment", zeros),
        saturation=given("saturation", zeros).astype(np.int8),
        time_step=float(rows.scalar("time_step") or 0.0),
    )
    first = stored.rows("simulation", name, run, "dof")[0]
    closed = rows.roots("closed_loop")
    scalar = rows.scalar
    return cls(
        name=name,
        speed=float(c["speed"][first]),
        speed_ratio=scalar("speed_ratio"),
        mach=float(c["mach"][first]),
        mass_ratio=float(scalar("mass_ratio") or scales.mass_ratio),
        response=response,
        power=given("power", blank),
        hinge_power=given("hinge_power", blank),
        power_coefficient=given("power_coefficient", blank),
        t1=float(scalar("t1") or 0.0),
        t2=scalar("t2"),
        average_power=float(scalar("average_power") or 0.0),
        average_hinge_power=float(scalar("average_hinge_power") or 0.0),
        aerodynamic_hinge_moment=given("aerodynamic_hinge_moment", blank),
        average_aerodynamic_power=float(scalar("average_aerodynamic_power") or 0.0),
        scales=scales,
        closed_loop=np.zeros(1, dtype=complex) if closed is None else closed,
        observer_poles=rows.roots("observer_pole"),
        dof=int(scalar("dof") or 0),
        input_names=tuple(stored.text("mode_name", int(i)) or "" for i in inputs),
        limits=limits,
        surfaces=surfaces,
        forced_until=scalar("forced_until"),
        overflow_at=scalar("overflow_at"),
    )
