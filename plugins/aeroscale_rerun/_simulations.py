"""Recording of the simulations: time histories, saturation, estimates and an animated section.

A closed-loop run (:class:`~aeroscale.results.SimulationResult`) is logged under
``simulations/<name>/<speed ratio>/`` (``simulations/case-II/1.05/pitch``):

* ``plunge``, ``pitch``, ``flap``, ``flap_rate``, ``hinge_moment``, ``power``: the time
  histories on the ``t_bar`` and ``time_s`` timelines, angles in degrees, the flap rate
  dβ/dt in deg/s, the hinge moment in N·m/m and the power in W/m; the observer's estimates
  are extra series of the plunge, pitch, flap and flap-rate entities;
* ``flap/limits``, ``flap_rate/limits``, ``hinge_moment/limits``: ± the actuator limit as a
  horizontal line, and ``…/saturated``: markers at the samples where that limit acted;
* ``saturation``: 0/1 per limit (deflection, rate, hinge moment, mechanical stop) and step;
* ``section/outline``, ``section/axes``, ``section/reference``: the animated section
  (:func:`log_section`) and ``about``: a summary document.

Other simulation objects (with ``time`` and a ``series`` mapping, or ``time`` and some of the
attributes in :data:`FALLBACK_SERIES`) are logged generically under ``simulations/<name>/``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from numpy.typing import NDArray

from aeroscale.model.timeloop import SAT_DEFLECTION, SAT_HINGE, SAT_IMPULSE, SAT_RATE, SAT_STOP
from aeroscale.report.figures import Limits  # the report's figures draw the same limits
from aeroscale.results import Results, SimulationResult
from aeroscale_rerun._actuators import log_actuators
from aeroscale_rerun._common import (
    PALETTE,
    T_BAR,
    TIME_S,
    Layout,
    colours,
    duration_index,
    grid,
    send_scalars,
    slug,
    unique_slugs,
)

FloatArray = NDArray[np.float64]
View = rrb.Container | rrb.View

#: Largest number of frames of the animated section (the samples are strided down to it).
MAX_FRAMES = 1000
#: Outline points per surface of each part (the main section and the flap).
OUTLINE_POINTS = 12
#: Thickness ratio of the drawn NACA 00xx outline (NACA 0012). Drawing only: the
#: aerodynamics is that of a flat plate.
THICKNESS = 0.12
#: The exaggeration factor aims the largest displacement of the chord at this many semichords.
DISPLAY_PEAK = 0.25
#: Limits drawn on the β, dβ/dt and H plots, and the saturation plot.
LIMIT_COLOUR = np.array([127, 127, 127], dtype=np.uint8)
REFERENCE_COLOUR = np.array([199, 199, 199], dtype=np.uint8)
SECTION_COLOUR, FLAP_COLOUR = PALETTE[0], PALETTE[1]
AXES_COLOURS = np.array([PALETTE[3], PALETTE[2]], dtype=np.uint8)
#: (bit mask, name, colour) of the saturation series.
LIMITS = (
    (SAT_DEFLECTION, "deflection", PALETTE[3]),
    (SAT_RATE, "rate", PALETTE[1]),
    (SAT_HINGE, "hinge moment", PALETTE[4]),
    (SAT_STOP | SAT_IMPULSE, "stop reaction", PALETTE[5]),
)
DEG = 180.0 / math.pi

#: Attributes read as time histories when a simulation has ``time`` but no ``series`` mapping.
FALLBACK_SERIES = (
    "plunge",
    "pitch",
    "flap",
    "flap_rate",
    "hinge_moment",
    "power",
    "hinge_power",
    "power_coefficient",
)


# ---------------------------------------------------------------------------------------------
# Entry point


def log_simulations(rec: rr.RecordingStream, results: Results, layout: Layout) -> View | None:
    """Log every simulation; return the "Time histories" tab (``None`` if nothing was logged).

    Closed-loop runs get one tab each (the animated section beside their time histories) and,
    per simulation with several speeds, a tab comparing the speeds. Other simulations are
    logged by :func:`log_generic`.
    """
    runs = [sim for sim in results.simulations if isinstance(sim, SimulationResult)]
    others = [sim for sim in results.simulations if not isinstance(sim, SimulationResult)]
    tabs: list[View] = []
    if runs:
        tabs += log_runs(rec, runs, results.settings)
    name = "Other simulations" if tabs else "Time histories"
    generic = log_generic(rec, others, results, layout, name) if others else None
    if generic is not None:
        tabs.append(generic)
    if not tabs:
        return None
    if len(tabs) == 1 and generic is not None:
        return generic
    return rrb.Tabs(*tabs, name="Time histories")


# ---------------------------------------------------------------------------------------------
# Closed-loop runs


@dataclass(frozen=True)
class Geometry:
    """Section geometry in semichords from the mid-chord: elastic axis a, hinge c_β (or None)."""

    elastic_axis: float
    hinge: float | None

    @classmethod
    def from_settings(cls, settings: Mapping[str, Any]) -> Geometry | None:
        """From the resolved ``[section]`` table; ``None`` if the elastic axis is missing."""
        section = settings.get("section") if isinstance(settings, Mapping) else None
        if not isinstance(section, Mapping):
            return None
        a = section.get("elastic_axis")
        if not isinstance(a, int | float) or isinstance(a, bool):
            return None
        flap = section.get("flap")
        hinge = flap.get("hinge") if isinstance(flap, Mapping) else None
        if isinstance(hinge, int | float) and not isinstance(hinge, bool) and -1 < hinge < 1:
            return cls(float(a), float(hinge))
        return cls(float(a), None)


@dataclass
class _Run:
    """One run's entity prefix, labels and the views of its tab."""

    sim: SimulationResult
    base: str
    title: str
    ratio: str
    colour: int
    factor: float | None = None
    views: list[View] = field(default_factory=list)


def ratio_text(sim: SimulationResult) -> str:
    """The speed part of a run's entity path: V̄/V̄_F (``1.0``, ``1.025``), else ``V2.308``."""
    if sim.speed_ratio is not None:
        text = f"{float(sim.speed_ratio):.6g}"
        return text if "." in text or "e" in text else f"{text}.0"
    return f"V{float(sim.speed):.4g}"


def log_runs(
    rec: rr.RecordingStream, sims: Sequence[SimulationResult], settings: Mapping[str, Any]
) -> list[View]:
    """Log the closed-loop runs; return their tabs (speeds compared, then one per run)."""
    geometry = Geometry.from_settings(settings)
    observer = settings.get("observer") if isinstance(settings, Mapping) else None
    estimator = (
        str(observer.get("kind", "observer")) if isinstance(observer, Mapping) else "observer"
    )
    groups: dict[str, list[_Run]] = {}
    seen: set[str] = set()
    for sim in sims:
        group = groups.setdefault(slug(sim.name), [])
        ratio = ratio_text(sim)
        base = f"simulations/{slug(sim.name)}/{ratio}"
        repeat = 2
        while base in seen:  # the same simulation and speed twice
            base = f"simulations/{slug(sim.name)}/{ratio}_{repeat}"
            repeat += 1
        seen.add(base)
        part = base.rsplit("/", 1)[1]
        title = (
            f"{sim.name} · V̄/V̄_F = {part}"
            if sim.speed_ratio is not None
            else f"{sim.name} · V̄ = {float(sim.speed):.4g}"
        )
        group.append(_Run(sim, base, title, part, len(group)))
    tabs: list[View] = []
    for runs in groups.values():
        for run in runs:
            if geometry is not None:
                view, run.factor = log_section(rec, f"{run.base}/section", run.sim, geometry)
                run.views.append(view)
            log_run(rec, run, Limits.of(run.sim), estimator)
        if len(runs) > 1:
            tabs.append(_compare(runs))
        tabs += [_run_tab(run, geometry is not None) for run in runs]
    return tabs


def _index(t_bar: FloatArray, pitch_frequency: float) -> list[rr.TimeColumn]:
    """The ``t_bar`` and ``time_s`` (t = t̄/ω_α) columns of the times ``t_bar``."""
    return [duration_index(T_BAR, t_bar), duration_index(TIME_S, t_bar / pitch_frequency)]


def log_run(rec: rr.RecordingStream, run: _Run, limits: Limits, estimator: str) -> None:
    """The time histories, limits, saturation and summary of one run (views into ``run``).

    Parameters
    ----------
    rec : RecordingStream
    run : _Run
        The run, its entity prefix and title; its views are appended to ``run.views``.
    limits : Limits
        Actuator limits, drawn on the β, dβ/dt and H plots.
    estimator : str
        Observer kind, for the names of the estimated series.
    """
    sim, base = run.sim, run.base
    scales = sim.scales
    t_bar = np.asarray(sim.time, dtype=float)
    index = _index(t_bar, scales.pitch_frequency)
    response = sim.response
    estimates = response.estimates
    dark, light = PALETTE[run.colour % 10], PALETTE[run.colour % 10 + 10]
    tag = f" · {run.ratio}" if sim.speed_ratio is not None else ""
    to_rate = DEG * scales.pitch_frequency
    moment = scales.moment_per_span
    beta = sim.flap * DEG
    beta_rate = sim.flap_rate * to_rate
    surface = sim.surface_index
    hinge_moment = sim.hinge_moment * moment

    states = (
        ("plunge", 0, 1.0, "ξ = h/b", "plunge ξ = h/b (down +)"),
        ("pitch", 1, DEG, "α, deg", "pitch α, deg (nose up +)"),
        ("flap", surface, DEG, "β, deg", "flap β, deg (TE down +)"),
        ("flap_rate", None if surface is None else sim.dof + surface, to_rate, "dβ/dt, deg/s",
         "flap rate, deg/s"),
    )  # fmt: skip
    for key, column, factor, symbol, title in states:
        if column is None:  # the input moves no surface
            continue
        values = [response.states[:, column] * factor]
        names = [f"{symbol}{tag}"]
        if estimates is not None:
            values.append(estimates[:, column] * factor)
            names.append(f"{symbol} {estimator} estimate{tag}")
        _series(rec, f"{base}/{key}", index, values, names, [dark, light])
        run.views.append(rrb.TimeSeriesView(origin=f"{base}/{key}", name=f"{run.title}: {title}"))

    primary = sim.primary_input
    values = [hinge_moment, response.commanded[:, primary] * moment]
    names = [f"H actuator, N·m/m{tag}", f"H commanded (before saturation), N·m/m{tag}"]
    visible = [True, False]
    if np.any(sim.stop_moment != 0):
        values.append(sim.stop_moment * moment)
        names.append(f"stop reaction, N·m/m{tag}")
        visible.append(True)
    _series(rec, f"{base}/hinge_moment", index, values, names, [dark, light, PALETTE[5]], visible)
    run.views.append(
        rrb.TimeSeriesView(origin=f"{base}/hinge_moment", name=f"{run.title}: hinge moment, N·m/m")
    )

    power = scales.power_per_span
    values = [sim.power * power]
    names = [f"P actuator, W/m{tag}"]
    if not np.allclose(sim.power, sim.hinge_power):
        values.append(sim.hinge_power * power)
        names.append(f"H dβ/dt (flap power), W/m{tag}")
    _series(rec, f"{base}/power", index, values, names, [dark, light])
    run.views.append(rrb.TimeSeriesView(origin=f"{base}/power", name=f"{run.title}: power, W/m"))

    # Saturation: 0/1 per limit and step, at the step's start (the last sample has no step).
    codes = np.asarray(sim.saturation, dtype=np.int64)
    flags = np.column_stack([(codes & bit) != 0 for bit, _, _ in LIMITS]).astype(float)
    send_scalars(rec, f"{base}/saturation", index, flags)
    rec.log(
        f"{base}/saturation",
        rr.SeriesLines(
            names=[f"at {name} limit (1 = yes){tag}" for _, name, _ in LIMITS],
            colors=[colour for _, _, colour in LIMITS],
        ),
        static=True,
    )
    run.views.append(
        rrb.TimeSeriesView(
            origin=f"{base}/saturation",
            name=f"{run.title}: saturation (1 = limit active over the step)",
            axis_y=rrb.ScalarAxis(range=(-0.1, 1.1)),
        )
    )

    # ± each limit as a line, and markers where it acted: a deflection or rate limit is met
    # at the end of the limited step (k + 1), a clipped moment is held from the step's start.
    step = codes[:-1]
    at_deflection = np.flatnonzero(step & SAT_DEFLECTION) + 1
    at_rate = np.flatnonzero(step & SAT_RATE) + 1
    clipped = np.flatnonzero(step & SAT_HINGE)
    marks = (
        ("flap", 0, "β_max", "°", limits.deflection, at_deflection, beta),
        ("flap_rate", 1, "dβ/dt max", " deg/s", limits.rate, at_rate, beta_rate),
        ("hinge_moment", 2, "H_max", " N·m/m", limits.hinge_moment, clipped, hinge_moment),
    )
    ends = _index(t_bar[[0, -1]], scales.pitch_frequency)
    for key, which, symbol, unit, limit, samples, series in marks:
        if limit is not None:
            send_scalars(rec, f"{base}/{key}/limits", ends, [[limit, -limit], [limit, -limit]])
            rec.log(
                f"{base}/{key}/limits",
                rr.SeriesLines(
                    names=[f"+{symbol} = {limit:.4g}{unit}", f"−{symbol}"],
                    colors=[LIMIT_COLOUR, LIMIT_COLOUR],
                    widths=[1.0, 1.0],
                ),
                static=True,
            )
        if samples.size:
            path = f"{base}/{key}/saturated"
            send_scalars(rec, path, _index(t_bar[samples], scales.pitch_frequency), series[samples])
            _, name, colour = LIMITS[which]
            rec.log(
                path,
                rr.SeriesPoints(
                    names=[f"at {name} limit{tag}"],
                    colors=[colour],
                    markers=["circle"],
                    marker_sizes=[2.0],
                ),
                static=True,
            )
    if len(sim.actuators) > 1:  # several [[actuator]] entries: each one's plots (_actuators.py)
        run.views += log_actuators(
            rec,
            base,
            index,
            _index(t_bar[[0, -1]], scales.pitch_frequency),
            sim.actuators,
            response.actuator_moment,
            response.saturation,
            moment_per_span=moment,
            power_per_span=scales.power_per_span,
            title=run.title,
            tag=tag,
        )
    rec.log(
        f"{base}/about",
        rr.TextDocument(_about(run, limits), media_type=rr.MediaType.MARKDOWN),
        static=True,
    )


def _series(
    rec: rr.RecordingStream,
    path: str,
    index: list[rr.TimeColumn],
    values: Sequence[FloatArray],
    names: Sequence[str],
    palette: Sequence[NDArray[np.uint8]],
    visible: Sequence[bool] | None = None,
) -> None:
    """Columns ``values`` as one entity's series, with names and colours."""
    send_scalars(rec, path, index, np.column_stack(values))
    rec.log(
        path,
        rr.SeriesLines(
            names=list(names),
            colors=list(palette[: len(values)]),
            visible_series=None if visible is None else list(visible),
        ),
        static=True,
    )


def _about(run: _Run, limits: Limits) -> str:
    """A markdown summary of a run: speed, outcome, peaks, saturation, the drawing factor."""
    doc = run.sim.to_json()
    sat = doc.get("saturated")
    lines = [
        f"# {run.title}",
        "",
        f"V̄ = {doc['speed']:.4g} (V = {doc['speed_si']:.4g} m/s, M = {doc['mach']:.4g}); "
        f"outcome **{doc['outcome']}**; "
        f"observer in the loop: {'yes' if doc['observer'] else 'no'}.",
        "",
        f"- peaks: |ξ| = {doc['peak_plunge']:.4g}, |α| = {doc['peak_pitch'] * DEG:.4g}°, "
        f"|β| = {doc['peak_flap'] * DEG:.4g}°, |dβ/dt| = {doc['peak_flap_rate'] * DEG:.4g} deg/s, "
        f"|H| = {doc['peak_hinge_moment']:.4g} N·m/m",
        "- average power (Eq. 17) "
        + ("— (diverged)" if doc["average_power"] is None else f"{doc['average_power']:.4g} W/m"),
        f"- saturated: {'yes' if sat else 'no'}"
        + (
            f" (t̄ at the deflection limit {doc['time_at_deflection_limit']:.4g}, rate "
            f"{doc['time_at_rate_limit']:.4g}, "
            f"hinge moment {doc['time_at_hinge_moment_limit']:.4g})"
            if sat
            else ""
        ),
    ]
    declared = [
        f"|β| ≤ {limits.deflection:.4g}°" if limits.deflection else None,
        f"|dβ/dt| ≤ {limits.rate:.4g} deg/s" if limits.rate else None,
        f"|H| ≤ {limits.hinge_moment:.4g} N·m/m" if limits.hinge_moment else None,
    ]
    if any(declared):
        lines.append("- limits: " + ", ".join(d for d in declared if d))
    if run.factor is not None:
        lines += [
            "",
            f"**Section view**: displacements (ξ, α and β) multiplied by **{run.factor:g}**; "
            "y is drawn upward (the stored y is −y, plunge down positive), so nose-up "
            "looks nose-up.",
        ]
    return "\n".join(lines) + "\n"


def _run_tab(run: _Run, with_section: bool) -> View:
    """The animated section (and summary) beside the run's time histories."""
    histories = run.views[1:] if with_section else run.views
    series = grid(histories, 2, f"{run.title}: time histories")
    about = rrb.TextDocumentView(origin=f"{run.base}/about", name=f"{run.title}: summary")
    left = rrb.Vertical(run.views[0], about, row_shares=[3.0, 2.0]) if with_section else about
    return rrb.Horizontal(left, series, column_shares=[2.0, 3.0], name=run.title)


def _compare(runs: Sequence[_Run]) -> View:
    """One simulation's speeds in the same plots: α, β, H, P, ξ and dβ/dt."""
    name = runs[0].sim.name
    keys = (
        ("pitch", "α, deg"),
        ("flap", "β, deg"),
        ("hinge_moment", "H, N·m/m"),
        ("power", "P, W/m"),
        ("plunge", "ξ = h/b"),
        ("flap_rate", "dβ/dt, deg/s"),
    )
    views = [
        rrb.TimeSeriesView(
            origin="/",
            contents=[f"/{run.base}/{key}" for run in runs],
            name=f"{name}: {label} at each V̄/V̄_F",
        )
        for key, label in keys
    ]
    return grid(views, 2, f"{name}: speeds compared")


# ---------------------------------------------------------------------------------------------
# The animated section


def section_outline(hinge: float | None, points: int = OUTLINE_POINTS) -> list[FloatArray]:
    """Closed NACA 00xx outlines of the main section and the flap, in semichords (y up).

    Parameters
    ----------
    hinge : float or None
        c_β: the main part runs from the leading edge x = −1 to the hinge, the flap from the
        hinge to the trailing edge x = 1. ``None``: one outline from −1 to 1.
    points : int
        Points per surface of each part.

    Returns
    -------
    list of ndarray, shape (2 points, 2) each
        Upper surface from the aft end forward, the lower surface back, closed; the main part
        first. Both parts have the same number of points.
    """
    end = 1.0 if hinge is None else hinge
    s = np.linspace(0.0, 1.0, points)
    main = -1.0 + (end + 1.0) * (1.0 - np.cos(0.5 * math.pi * s))  # clustered at the nose
    parts = [_closed(main[::-1])]
    if hinge is not None:
        parts.append(_closed(np.linspace(hinge, 1.0, points)))
    return parts


def _closed(x: FloatArray) -> FloatArray:
    """Upper surface along ``x``, the lower surface back (shared end point), closed."""
    u = np.clip(0.5 * (np.asarray(x) + 1.0), 0.0, 1.0)  # chord fraction
    half = (
        10.0
        * THICKNESS
        * (  # 2 semichords × 5t (…), closed trailing edge
            0.2969 * np.sqrt(u) - 0.1260 * u - 0.3516 * u**2 + 0.2843 * u**3 - 0.1036 * u**4
        )
    )
    upper = np.column_stack([x, half])
    lower = np.column_stack([x, -half])[::-1][1:]
    return np.vstack([upper, lower, upper[:1]])


def deform(
    points: FloatArray,
    plunge: FloatArray,
    pitch: FloatArray,
    flap: FloatArray | None,
    geometry: Geometry,
) -> FloatArray:
    """Section points moved by ξ (down), α (nose up about a) and β (TE down about c_β).

    Parameters
    ----------
    points : ndarray, shape (P, 2)
        Undeformed points, semichords, y up.
    plunge, pitch : ndarray, shape (F,)
        ξ = h/b and α (rad) per frame.
    flap : ndarray, shape (F,), or None
        β (rad) per frame, applied first about the hinge (the points are on the flap); ``None``
        for points of the main section.
    geometry : Geometry

    Returns
    -------
    ndarray, shape (F, P, 2)
        Exact rigid motions (not linearised), y up.
    """
    x = points[None, :, 0]
    y = points[None, :, 1]
    if flap is not None and geometry.hinge is not None:
        c, s = np.cos(flap)[:, None], np.sin(flap)[:, None]
        dx = x - geometry.hinge
        x, y = geometry.hinge + dx * c + y * s, y * c - dx * s
    c, s = np.cos(pitch)[:, None], np.sin(pitch)[:, None]
    dx = x - geometry.elastic_axis
    x, y = geometry.elastic_axis + dx * c + y * s, y * c - dx * s
    y = y - plunge[:, None]
    return np.stack(np.broadcast_arrays(x, y), axis=-1)


def exaggeration(
    plunge: FloatArray, pitch: FloatArray, flap: FloatArray, geometry: Geometry
) -> float:
    """The drawing factor K: 1, 2 or 5 × 10ⁿ, the largest with K·peak ≤ :data:`DISPLAY_PEAK`.

    The peak is the largest linearised displacement |ξ + (x − a) α + (x − c_β)⁺ β| of the
    leading edge, the hinge and the trailing edge over the run. K ≥ 1: a run whose motion is
    already large (a divergent one) is drawn at true scale.
    """
    hinge = geometry.hinge if geometry.hinge is not None else 1.0
    x = np.array([-1.0, hinge, 1.0])
    w = (
        plunge[:, None]
        + (x - geometry.elastic_axis) * pitch[:, None]
        + np.maximum(x - hinge, 0.0) * flap[:, None]
    )
    finite = np.abs(w[np.isfinite(w)])
    peak = float(finite.max()) if finite.size else 0.0
    if peak <= 0.0 or DISPLAY_PEAK / peak <= 1.0:
        return 1.0
    raw = DISPLAY_PEAK / peak
    decade = 10.0 ** math.floor(math.log10(raw))
    mantissa = raw / decade
    return (5.0 if mantissa >= 5.0 else 2.0 if mantissa >= 2.0 else 1.0) * decade


def frame_indices(samples: int, max_frames: int = MAX_FRAMES) -> NDArray[np.intp]:
    """Every ``ceil(samples / max_frames)``-th sample, from the first."""
    return np.arange(0, samples, max(1, math.ceil(samples / max_frames)))


def log_section(
    rec: rr.RecordingStream, path: str, sim: SimulationResult, geometry: Geometry
) -> tuple[rrb.Spatial2DView, float]:
    """The animated section of a run on ``t_bar`` and ``time_s``, logged with ``send_columns``.

    ``path/outline`` holds one row per frame with two strips (the main section, the flap),
    ``path/axes`` the elastic axis and the hinge, ``path/reference`` the undeformed section
    (static). Displacements are multiplied by :func:`exaggeration`'s factor, stored in the
    ``exaggeration`` component of ``path/outline`` and named in the view. Rerun's 2-D views
    draw y downward, so the stored y is −y: nose up looks nose up and the plunge ξ (down
    positive) is the stored y of the elastic axis divided by the factor.
    """
    frames = frame_indices(len(sim.time))
    flap = sim.flap if geometry.hinge is not None else np.zeros_like(sim.pitch)
    factor = exaggeration(sim.plunge, sim.pitch, flap, geometry)
    xi = factor * sim.plunge[frames]
    alpha = factor * sim.pitch[frames]
    beta = factor * flap[frames]
    parts = section_outline(geometry.hinge)
    moved = [deform(parts[0], xi, alpha, None, geometry)]
    if len(parts) > 1:
        moved.append(deform(parts[1], xi, alpha, beta, geometry))
    flip = np.array([1.0, -1.0])
    strips = np.stack(moved, axis=1) * flip  # (F, parts, P, 2)
    axes_points = [[geometry.elastic_axis, 0.0]]
    if geometry.hinge is not None:
        axes_points.append([geometry.hinge, 0.0])
    axes = deform(np.array(axes_points), xi, alpha, None, geometry) * flip
    t_bar = np.asarray(sim.time, dtype=float)[frames]
    index = _index(t_bar, sim.scales.pitch_frequency)
    n = len(frames)
    rec.send_columns(
        f"{path}/outline",
        indexes=index,
        columns=rr.LineStrips2D.columns(strips=strips.reshape(-1, *strips.shape[2:])).partition(
            lengths=np.full(n, len(parts))
        ),
    )
    rec.send_columns(
        f"{path}/axes",
        indexes=index,
        columns=rr.Points2D.columns(positions=axes.reshape(-1, 2)).partition(
            lengths=np.full(n, len(axes_points))
        ),
    )
    labels = [f"section (displacements × {factor:g})", "flap"][: len(parts)]
    rec.log(
        f"{path}/outline",
        rr.LineStrips2D.from_fields(
            colors=[SECTION_COLOUR, FLAP_COLOUR][: len(parts)],
            radii=rr.Radius.ui_points(1.5),
            labels=labels,
            show_labels=False,
            draw_order=20.0,
        ),
        static=True,
    )
    rec.log(f"{path}/outline", rr.AnyValues(exaggeration=factor, frames=n), static=True)
    axis_labels = [f"elastic axis a = {geometry.elastic_axis:g}"]
    if geometry.hinge is not None:
        axis_labels.append(f"hinge c_β = {geometry.hinge:g}")
    rec.log(
        f"{path}/axes",
        rr.Points2D.from_fields(
            colors=AXES_COLOURS[: len(axis_labels)],
            radii=rr.Radius.ui_points(4.0),
            labels=axis_labels,
            show_labels=False,
            draw_order=30.0,
        ),
        static=True,
    )
    rec.log(
        f"{path}/reference",
        rr.LineStrips2D(
            [part * flip for part in parts],
            colors=REFERENCE_COLOUR,
            radii=rr.Radius.ui_points(0.75),
            labels=["undeformed section"] * len(parts),
            show_labels=False,
            draw_order=10.0,
        ),
        static=True,
    )
    view = rrb.Spatial2DView(
        origin=path,
        name=f"section, displacements × {factor:g} (y flipped: nose up is up)",
        visual_bounds=rrb.VisualBounds2D(x_range=[-1.4, 1.4], y_range=[-0.8, 0.8]),
    )
    return view, factor


# ---------------------------------------------------------------------------------------------
# Other simulations: a `series` mapping, or the known attributes


def _histories(sim: Any) -> tuple[FloatArray, Mapping[str, Any]] | None:
    """(t̄, name → array) of a simulation: its ``series`` mapping, else the known attributes."""
    time = getattr(sim, "time", None)
    if time is None:
        return None
    t_bar = np.asarray(time, dtype=float)
    if t_bar.ndim != 1 or t_bar.size == 0:
        return None
    series = getattr(sim, "series", None)
    if isinstance(series, Mapping):
        return t_bar, series
    found: dict[str, Any] = {}
    for name in FALLBACK_SERIES:
        try:
            value = getattr(sim, name, None)
        except (IndexError, TypeError, ValueError):  # e.g. ``flap`` of a section without one
            continue
        if value is not None:
            found[name] = value
    return (t_bar, found) if found else None


def log_generic(
    rec: rr.RecordingStream,
    sims: Sequence[Any],
    results: Results,
    layout: Layout,
    name: str = "Time histories",
) -> rrb.Grid | None:
    """Each simulation's named series under ``simulations/<name>/`` on ``t_bar`` and ``time_s``.

    One view per series name, holding that series of every simulation. Simulations without a
    ``time`` array and a ``series`` mapping (or known attributes) are noted, not recorded.
    """
    found = [(sim, _histories(sim)) for sim in sims]
    present = [(sim, h) for sim, h in found if h is not None]
    if len(present) < len(found):
        layout.notes.append(
            f"{len(found) - len(present)} simulation(s) carry no time histories "
            "(`time` and `series`); not recorded."
        )
    if not present:
        return None
    omega = float(results.scales.pitch_frequency)
    labels = [_label(sim, i) for i, (sim, _) in enumerate(present)]
    slugs = unique_slugs(
        [getattr(sim, "name", None) or f"simulation_{i}" for i, (sim, _) in enumerate(present)]
    )
    by_series: dict[str, list[str]] = {}
    for number, ((_, histories), entity, label) in enumerate(
        zip(present, slugs, labels, strict=True)
    ):
        assert histories is not None
        t_bar, series = histories
        index = [duration_index(T_BAR, t_bar), duration_index(TIME_S, t_bar / omega)]
        for key, values in series.items():
            try:
                data = np.asarray(values, dtype=float)
            except (TypeError, ValueError):
                data = np.empty(0)
            if data.ndim not in (1, 2) or data.shape[0] != t_bar.size:
                layout.notes.append(
                    f"simulation {label!r}: series {key!r} is not an array over time; not recorded."
                )
                continue
            path = f"simulations/{entity}/{slug(key)}"
            send_scalars(rec, path, index, data)
            width = 1 if data.ndim == 1 else data.shape[1]
            series_names = [label] if width == 1 else [f"{label} [{c}]" for c in range(width)]
            palette = colours([number] if width == 1 else np.arange(width) + number)
            rec.log(path, rr.SeriesLines(names=series_names, colors=palette), static=True)
            by_series.setdefault(str(key), []).append(f"/{path}")
    if not by_series:
        return None
    views = [
        rrb.TimeSeriesView(origin="/", contents=paths, name=f"{key} (timeline t_bar or time_s)")
        for key, paths in by_series.items()
    ]
    return grid(views, 2 if len(views) > 1 else 1, name)


def _label(sim: Any, number: int) -> str:
    label = str(getattr(sim, "name", None) or f"simulation {number}")
    speed: Any = getattr(sim, "speed", None)
    if isinstance(speed, int | float | np.integer | np.floating) and not isinstance(speed, bool):
        label += f" V̄ = {float(speed):.4g}"
    return label
