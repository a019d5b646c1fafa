"""The figures of a run (matplotlib), shared by the HTML report and ``aeroscale run --figures``.

Each builder takes a :class:`~aeroscale.results.Results` and returns a :class:`Figure` (or
``None`` when the run has nothing to draw). Conventions, the same in every figure:

* one colour per mode (:func:`mode_colour`), named by its dominant degree of freedom
  (:mod:`aeroscale.report.modes`), in the V-g, V-f and root-locus diagrams, open and closed
  loop; the aerodynamic lag and real roots are left out of V-g and V-f (they have no
  frequency) and drawn in light grey in the root locus;
* the flutter (red star) and divergence (blue diamond) points are marked and annotated with
  V̄, V in m/s and knots (EAS and TAS), Mach and, for flutter, the frequency in Hz;
* nondimensional axes at the bottom/left, dimensional ones at the top/right.

matplotlib is imported inside the builders (it costs about half a second).
"""

from __future__ import annotations

import io
import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aeroscale.report import modes as md
from aeroscale.results import DOF_NAMES, CriticalPoint, Results, SimulationResult

#: Matplotlib's tab10: plunge, pitch, flap, then further modes.
MODE_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2")
LAG_COLOUR = "#b0b0b0"
FLUTTER_COLOUR, DIVERGENCE_COLOUR, LIMIT_COLOUR = "#d62728", "#1f4e99", "#555555"
#: Colours of the runs at the speed ratios of one simulation.
RUN_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b")
#: Sea-level ISA density, kg/m³ (equivalent airspeed V_EAS = V √(ρ/ρ₀)).
SEA_LEVEL_DENSITY = 1.225
KNOT = 1852.0 / 3600.0
DEG = 180.0 / math.pi
#: V-g axis: g below this is clipped (heavily damped lag-like roots squash the useful range).
G_FLOOR = -1.0
#: … and the top of the V-g axis at most this (beyond flutter g grows without bound).
G_CEILING = 1.0

#: Buckets of the min/max envelope drawn for long time histories (see :func:`envelope`).
ENVELOPE_BUCKETS = 600
#: Height (axes fraction) of each run's saturation strip in the time histories.
SATURATION_STRIP = 0.035

# Saturation bits of TimeResponse.saturation (aeroscale.model.timeloop).
SAT_HINGE, SAT_DEFLECTION, SAT_RATE = 1, 2, 4


#: No date in the SVG: the same run gives the same bytes.
SVG_METADATA = {"Date": None}


@dataclass
class Figure:
    """A built figure: ``name`` is a file stem, ``figure`` a matplotlib Figure."""

    name: str
    title: str
    caption: str
    figure: Any

    def svg(self) -> str:
        """The figure as an inline ``<svg>`` element (no XML prolog)."""
        buffer = io.StringIO()
        self.figure.savefig(buffer, format="svg", bbox_inches="tight", metadata=SVG_METADATA)
        text = buffer.getvalue()
        return text[text.index("<svg") :]

    def save(self, stem: Path) -> list[Path]:
        """Write ``stem.png`` and ``stem.svg``; returns both paths."""
        paths = [stem.with_suffix(".png"), stem.with_suffix(".svg")]
        self.figure.savefig(paths[0], dpi=110, bbox_inches="tight")
        self.figure.savefig(paths[1], bbox_inches="tight", metadata=SVG_METADATA)
        return paths

    def close(self) -> None:
        import matplotlib.pyplot as plt

        plt.close(self.figure)


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update(
        {
            "font.size": 9,
            "axes.titlesize": 10,
            "legend.fontsize": 8,
            "svg.fonttype": "none",
            "svg.hashsalt": "aeroscale",  # reproducible SVG ids
            "axes.grid": True,
            "grid.alpha": 0.3,
        }
    )
    return plt


def mode_colour(name: str, structural: Sequence[str]) -> str:
    """The colour of a mode in every figure (grey for lag and real roots)."""
    if name in structural:
        base = name.split(" ")[0]
        index = DOF_NAMES.index(base) if base in DOF_NAMES else len(DOF_NAMES)
        if name != base:
            index = len(DOF_NAMES) + structural.index(name)
        return MODE_COLOURS[index % len(MODE_COLOURS)]
    return LAG_COLOUR


def open_loop_names(results: Results) -> md.ModeNames:
    """Names of the open-loop locus columns (all "aerodynamic lag" without a section)."""
    eig = results.open_loop.locus.eigenvalues
    if results.section is None:
        return md.ModeNames((md.LAG,) * eig.shape[1], ())
    return md.name_columns(eig, results.section)


def speed_label(results: Results) -> str:
    return "V̄ = V/(b ω_α)"


def _mach_text(results: Results) -> str:
    """The aerodynamic Mach number of the figures, or that it plays no part."""
    ol = results.open_loop
    if not _mach_dependent(results):
        return "Mach-independent aerodynamics"
    return f"aerodynamics at M = {ol.locus_mach:.3f}"


def _mach_dependent(results: Results) -> bool:
    for point in (results.open_loop.flutter, results.open_loop.divergence):
        if point is not None:
            return point.mach_dependent
    return results.open_loop.locus_mach > 0.0


def point_text(results: Results, point: CriticalPoint, label: str) -> str:
    """``flutter: V̄ = 2.455, V = 240.0 m/s = 466.6 kn TAS (466.6 kn EAS), M = 0.705, 9.93 Hz``."""
    s = results.scales
    tas = s.speed(point.speed)
    eas = tas * math.sqrt(s.density / SEA_LEVEL_DENSITY)
    text = (
        f"{label}: V̄ = {point.speed:.4f}\nV = {tas:.1f} m/s, {tas / KNOT:.0f} kn TAS, "
        f"{eas / KNOT:.0f} kn EAS\nM = {s.mach(point.speed):.3f}"
    )
    if point.flutter is not None:
        hz = point.flutter.frequency_ratio * s.pitch_frequency / (2 * math.pi)
        text += f", f = {hz:.2f} Hz (ω/ω_α = {point.flutter.frequency_ratio:.3f})"
    return text


def _speed_axis(ax: Any, results: Results, where: str = "top") -> None:
    """A secondary V axis in m/s."""
    factor = results.scales.speed(1.0)
    axis = ax.secondary_xaxis(where, functions=(lambda v: v * factor, lambda v: v / factor))
    axis.set_xlabel("V, m/s (TAS)")


def _frequency_axis(ax: Any, results: Results) -> None:
    hz = results.scales.pitch_frequency / (2 * math.pi)
    axis = ax.secondary_yaxis("right", functions=(lambda w: w * hz, lambda f: f / hz))
    axis.set_ylabel("f, Hz")


def _critical_points(results: Results) -> list[tuple[CriticalPoint, str, str, str]]:
    ol = results.open_loop
    out = []
    if ol.flutter is not None:
        out.append((ol.flutter, "flutter", FLUTTER_COLOUR, "*"))
    if ol.divergence is not None:
        out.append((ol.divergence, "divergence", DIVERGENCE_COLOUR, "D"))
    return out


def vg_vf(results: Results, crossings: Sequence[Any] = ()) -> Figure:
    """V-g and V-f diagrams of the open loop, one coloured line per structural mode.

    ``crossings`` are the results document's ``open_loop.crossings`` (when present): each
    crossing other than the flutter point is marked with an open circle on g = 0.
    """
    plt = _pyplot()
    ol = results.open_loop
    locus, names = ol.locus, open_loop_names(results)
    fig, (ax_g, ax_f) = plt.subplots(2, 1, figsize=(8.0, 8.0), sharex=True)
    shown = set()
    for j, name in enumerate(names.names):
        if name in (md.LAG, md.CONJUGATE):
            continue
        colour = mode_colour(name, names.structural)
        label = f"{name} mode" if name not in shown else None
        shown.add(name)
        g = locus.damping[:, j].copy()
        g[g < G_FLOOR] = np.nan  # off the axis, not drawn along its edge
        ax_g.plot(locus.speeds, g, color=colour, lw=1.6, label=label)
        ax_f.plot(locus.speeds, locus.frequency[:, j], color=colour, lw=1.6, label=label)
    hidden = len(names.columns(md.LAG))
    ax_g.axhline(0.0, color="k", lw=0.7)
    ax_g.set_ylabel("damping g = 2σ/ω")
    low, high = ax_g.get_ylim()
    ax_g.set_ylim(max(low, G_FLOOR - 0.05), min(max(0.25, high), G_CEILING))
    ax_f.set_ylabel("frequency ω/ω_α")
    ax_f.set_xlabel(speed_label(results))
    ax_f.set_ylim(bottom=0.0)
    _frequency_axis(ax_f, results)
    _speed_axis(ax_g, results)
    for point, label, colour, marker in _critical_points(results):
        for ax in (ax_g, ax_f):
            ax.axvline(point.speed, color=colour, lw=0.9, ls="--")
        if point.flutter is not None:
            ax_g.plot(point.speed, 0.0, marker, color=colour, ms=12, zorder=5)
            ax_f.plot(point.speed, point.flutter.frequency_ratio, marker, color=colour, ms=12)
        else:
            ax_f.plot(point.speed, 0.0, marker, color=colour, ms=8, clip_on=False, zorder=5)
        ax_g.annotate(
            point_text(results, point, label),
            xy=(point.speed, 0.0),
            xytext=(0.3, 0.78 if label == "divergence" else 0.56),
            textcoords="axes fraction",
            fontsize=8,
            color=colour,
            bbox={"boxstyle": "round", "fc": "white", "ec": colour, "alpha": 0.9},
            arrowprops={"arrowstyle": "->", "color": colour, "lw": 0.8},
        )
    for crossing in crossings:
        speed = crossing.get("speed") if isinstance(crossing, dict) else None
        if isinstance(speed, int | float) and not (
            ol.flutter is not None and abs(speed - ol.flutter.speed) < 1e-9
        ):
            ax_g.plot(speed, 0.0, "o", mfc="white", mec=FLUTTER_COLOUR, ms=7)
    handles, labels = ax_g.get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda i: _mode_order(labels[i], names.structural))
    ax_g.legend(
        [handles[i] for i in order],
        [labels[i] for i in order],
        loc="upper left",
        title="modes (dominant DOF)",
    )
    ax_g.set_title(
        f"open loop, {ol.method} method, {_mach_text(results)}"
        + (f"; {hidden} lag/real roots not drawn" if hidden else "")
    )
    fig.tight_layout()
    return Figure(
        "vg-vf",
        "V-g and V-f diagrams",
        "Damping and frequency of each mode against speed; modes named by the degree of "
        "freedom holding most of their kinetic energy at the lowest speed. The aerodynamic "
        "lag states' real roots have no frequency and are not drawn.",
        fig,
    )


def _mode_order(label: str, structural: Sequence[str]) -> int:
    for index, name in enumerate(structural):
        if label.startswith(name):
            return DOF_NAMES.index(name) if name in DOF_NAMES else len(DOF_NAMES) + index
    return 99


def _locus_panel(
    ax: Any, eigenvalues: Any, names: md.ModeNames, style: dict[str, Any], label_suffix: str
) -> None:
    shown: set[str] = set()
    # legend order: plunge, pitch, flap, further modes, then the lag roots
    order = sorted(
        range(len(names.names)), key=lambda j: _mode_order(names.names[j], names.structural)
    )
    for j in order:
        name = names.names[j]
        roots = eigenvalues[:, j]
        keep = np.isfinite(roots) & (roots.imag >= -md.REAL_ROOT)
        if name == md.CONJUGATE or not np.any(keep):
            continue
        colour = mode_colour(name, names.structural)
        label = None
        if name not in shown and name != md.LAG:
            label = f"{name}{label_suffix}"
        elif name == md.LAG and md.LAG not in shown:
            label = f"lag / real roots{label_suffix}"
        shown.add(name)
        ax.plot(roots.real[keep], roots.imag[keep], color=colour, label=label, **style)


def _locus_axes(ax: Any, results: Results) -> None:
    ax.axvline(0.0, color="k", lw=0.7)
    ax.set_xlabel("Re λ / ω_α (growth rate)")
    ax.set_ylabel("Im λ / ω_α")
    hz = results.scales.pitch_frequency / (2 * math.pi)
    ax.secondary_yaxis("right", functions=(lambda w: w * hz, lambda f: f / hz)).set_ylabel("f, Hz")
    w = results.scales.pitch_frequency
    ax.secondary_xaxis("top", functions=(lambda s: s * w, lambda s: s / w)).set_xlabel("σ, 1/s")


def _zoom(ax: Any, eigenvalues: Any) -> None:
    """Limit the view to the oscillatory roots (lag roots lie far to the left)."""
    finite = eigenvalues[np.isfinite(eigenvalues)]
    osc = finite[np.abs(finite.imag) > md.REAL_ROOT]
    if osc.size:
        left = float(np.min(osc.real))
        right = max(float(np.max(osc.real)), 0.05)
        span = right - left
        ax.set_xlim(left - 0.1 * span, right + 0.1 * span)
        ax.set_ylim(0.0, 1.1 * float(np.max(osc.imag)))


def root_locus(results: Results) -> Figure:
    """The open-loop root locus (upper half plane), coloured as in V-g and V-f."""
    plt = _pyplot()
    ol = results.open_loop
    names = open_loop_names(results)
    fig, ax = plt.subplots(figsize=(8.0, 5.0))
    _locus_panel(ax, ol.locus.eigenvalues, names, {"lw": 1.4}, "")
    _locus_axes(ax, results)
    _zoom(ax, ol.locus.eigenvalues)
    if ol.flutter is not None and ol.flutter.flutter is not None:
        root = ol.flutter.flutter.eigenvalue
        ax.plot(root.real, abs(root.imag), "*", color=FLUTTER_COLOUR, ms=13, label="flutter")
    speeds = ol.locus.speeds
    ax.set_title(
        f"open-loop root locus, V̄ from {speeds[0]:g} to {speeds[-1]:g} ({_mach_text(results)})"
    )
    ax.legend(loc="best", title="modes")
    fig.tight_layout()
    return Figure(
        "root-locus",
        "Root locus",
        "Eigenvalues of the aeroelastic system as V̄ grows (upper half plane); the "
        "flutter root crosses Re λ = 0.",
        fig,
    )


def closed_loop_locus(results: Results) -> Figure | None:
    """Root locus with control (solid) over the open loop's (faint), same mode colours."""
    if not results.closed_loop_loci:
        return None
    plt = _pyplot()
    ol = results.open_loop
    names = open_loop_names(results)
    closed = results.closed_loop_loci[0]
    fig, ax = plt.subplots(figsize=(10.0, 5.0))
    _locus_panel(ax, ol.locus.eigenvalues, names, {"ls": ":", "lw": 1.2}, " (no control)")
    if closed.eigenvalues.shape == ol.locus.eigenvalues.shape:
        closed_names = md.match_columns(closed.eigenvalues, ol.locus.eigenvalues, names)
    else:
        closed_names = md.ModeNames((md.LAG,) * closed.eigenvalues.shape[1], names.structural)
    _locus_panel(ax, closed.eigenvalues, closed_names, {"lw": 1.8}, " (LQR)")
    _locus_axes(ax, results)
    _zoom(ax, np.concatenate([ol.locus.eigenvalues.ravel(), closed.eigenvalues.ravel()]))
    ax.set_title("root locus with control (solid) and without (dotted)")
    ax.legend(loc="upper left", bbox_to_anchor=(1.1, 1.0), fontsize=7)
    fig.tight_layout()
    return Figure(
        "closed-loop-locus",
        "Root locus with and without control",
        "Eigenvalues of A − BK (solid) and A (dotted) over the stability interval; the gain is "
        "designed at each speed (or at the controller's design speed).",
        fig,
    )


def rfa_fit(results: Results) -> Figure:
    """Each element of Q(ik): the tabulated aerodynamics (markers) against the RFA (lines)."""
    plt = _pyplot()
    rfa = results.open_loop.rfa
    k = np.asarray(rfa.reduced_frequencies)
    exact = np.asarray(rfa.exact)
    n = exact.shape[1]
    fine = np.linspace(0.0, float(k.max()), 200)
    fit = rfa.evaluate(1j * fine)
    rows = ("−C_l", "2C_m", "2C_h")
    cols = ("ξ", "α", "β")
    fig, axes = plt.subplots(n, n, figsize=(9.0, 2.3 * n + 0.6), sharex=True, squeeze=False)
    for i in range(n):
        for j in range(n):
            ax = axes[i][j]
            ax.plot(k, exact[:, i, j].real, "o", ms=3, color=MODE_COLOURS[0], label="Re, table")
            ax.plot(k, exact[:, i, j].imag, "s", ms=3, color=MODE_COLOURS[1], label="Im, table")
            ax.plot(fine, fit[:, i, j].real, "-", lw=1, color=MODE_COLOURS[0], label="Re, RFA")
            ax.plot(fine, fit[:, i, j].imag, "-", lw=1, color=MODE_COLOURS[1], label="Im, RFA")
            error = float(rfa.fit_error[i, j])
            ax.set_title(f"Q[{rows[i]}, {cols[j]}]  (error {error:.1e})", fontsize=8)
            ax.set_ylabel(f"Q {rows[i]}/{cols[j]}", fontsize=8)
            if i == n - 1:
                ax.set_xlabel("k = ωb/V")
    axes[0][0].legend(fontsize=7)
    mach = results.open_loop.locus_mach
    fig.suptitle(
        "rational function approximation against the tabulated aerodynamics"
        + (f" (M = {mach:.3f})" if _mach_dependent(results) else "")
    )
    fig.tight_layout()
    return Figure(
        "rfa-fit",
        "RFA fit per element",
        "Generalised aerodynamic loads Q(ik) (rows −C_l, 2C_m, 2C_h; columns ξ, α, β): "
        "markers are the tabulated values the fit was made to, lines the rational "
        "approximation; the error is the maximum relative error of each element.",
        fig,
    )


@dataclass(frozen=True)
class Limits:
    """Actuator limits in display units (deg, deg/s, N·m/m); ``None`` where not declared."""

    deflection: float | None = None
    rate: float | None = None
    hinge_moment: float | None = None

    @classmethod
    def of(cls, sim: SimulationResult) -> Limits:
        """The limits of a run's primary input, as the plant it ran on declared them
        (the result's ``limits``, nondimensional), in display units."""
        if not sim.limits:
            return cls()
        lim = sim.limits[sim.primary_input]
        s = sim.scales

        def shown(value: float, factor: float) -> float | None:
            return float(value) * factor if math.isfinite(value) and value > 0 else None

        return cls(
            shown(lim.deflection, DEG),
            shown(lim.rate, DEG * s.pitch_frequency),
            shown(lim.hinge_moment, s.moment_per_span),
        )


def _intervals(mask: Any, time: Any) -> list[tuple[float, float]]:
    """Contiguous [t_start, t_end) spans where ``mask`` is true (step-held samples)."""
    out = []
    padded = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(np.diff(padded.astype(int)))
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        out.append((float(time[start]), float(time[min(stop, len(time) - 1)])))
    return out


def envelope(time: Any, values: Any, buckets: int = ENVELOPE_BUCKETS) -> tuple[Any, Any]:
    """The samples to draw: each bucket's minimum and maximum in time order (peaks kept).

    A 5000-sample history drawn at figure width shows no more than this; the SVG is four
    times smaller and renders faster. Short histories are returned whole.
    """
    time, values = np.asarray(time), np.asarray(values)
    if time.size <= 2 * buckets:
        return time, values
    edges = np.linspace(0, time.size, buckets + 1).astype(int)
    keep = []
    for start, stop in itertools.pairwise(edges):
        chunk = values[start:stop]
        pair = sorted((start + int(np.argmin(chunk)), start + int(np.argmax(chunk))))
        keep += pair
    index = np.unique(np.asarray([0, *keep, time.size - 1]))
    return time[index], values[index]


def _simulation_groups(results: Results) -> dict[str, list[Any]]:
    groups: dict[str, list[Any]] = {}
    for sim in results.simulations:
        if hasattr(sim, "response"):
            groups.setdefault(sim.name, []).append(sim)
    return groups


def time_histories(results: Results) -> list[Figure]:
    """One figure per simulation: plunge, pitch, flap, flap rate, hinge moment and power
    against t̄ (t in s on top), one colour per speed ratio, limits dashed, saturated
    intervals shaded."""
    plt = _pyplot()
    s = results.scales
    figures = []
    rate, moment, power = DEG * s.pitch_frequency, s.moment_per_span, s.power_per_span
    for name, runs in _simulation_groups(results).items():
        figures.append(_time_history(plt, name, runs, Limits.of(runs[0]), s, rate, moment, power))
    return figures


def _time_history(
    plt: Any,
    name: str,
    runs: list[Any],
    limits: Limits,
    s: Any,
    rate: float,
    moment: float,
    power: float,
) -> Figure:
    """The time-history figure of one simulation's runs."""
    panels: list[tuple[str, Callable[[Any], Any], float | None, int]] = [
        ("plunge h, mm", lambda r: r.plunge * s.semichord * 1000.0, None, 0),
        ("pitch α, deg", lambda r: r.pitch * DEG, None, 0),
        ("flap β, deg", lambda r: r.flap * DEG, limits.deflection, SAT_DEFLECTION),
        ("flap rate β̇, deg/s", lambda r: r.flap_rate * rate, limits.rate, SAT_RATE),
        (
            "hinge moment H, N·m/m",
            lambda r: r.hinge_moment * moment,
            limits.hinge_moment,
            SAT_HINGE,
        ),
        ("power P, W/m", lambda r: r.power * power, None, 0),
    ]
    fig, axes = plt.subplots(3, 2, figsize=(10.0, 8.5), sharex=True)
    flat = axes.ravel(order="F")
    for index, (ylabel, series, limit, bit) in enumerate(panels):
        ax = flat[index]
        for r, run in enumerate(runs):
            colour = RUN_COLOURS[r % len(RUN_COLOURS)]
            ax.plot(*envelope(run.time, series(run)), lw=0.9, color=colour, label=_run_label(run))
            if bit:
                # a strip per run along the bottom: where this limit acted
                low = SATURATION_STRIP * r
                for a, b in _intervals(run.saturation & bit, run.time):
                    ax.axvspan(a, b, ymin=low, ymax=low + SATURATION_STRIP, color=colour, lw=0)
        if limit is not None:
            for sign in (1, -1):
                ax.axhline(sign * limit, color=LIMIT_COLOUR, lw=0.9, ls="--")
            ax.text(
                0.99, 0.97, f"limit ±{limit:.4g}", transform=ax.transAxes, ha="right",
                va="top", fontsize=7, color=LIMIT_COLOUR,
            )  # fmt: skip
        ax.set_ylabel(ylabel)
    for ax in (flat[2], flat[5]):
        ax.set_xlabel("t̄ = ω_α t")
    for ax in (flat[0], flat[3]):
        w = s.pitch_frequency
        ax.secondary_xaxis("top", functions=(lambda t, w=w: t / w, lambda t, w=w: t * w))
        ax.set_title("t, s", fontsize=8, loc="right")
    handles, labels = flat[0].get_legend_handles_labels()
    outcomes = [f"{label}: {run.outcome}" for label, run in zip(labels, runs, strict=True)]
    fig.suptitle(f"simulation {name}", fontsize=10)
    fig.legend(handles, outcomes, loc="upper center", ncol=3, bbox_to_anchor=(0.5, 0.965))
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    return Figure(
        f"simulation-{_slug(name)}",
        f"Simulation {name}",
        "Time histories at each speed ratio; dashed grey lines are the actuator "
        "limits; the coloured strips along the bottom of the flap, flap-rate and "
        "hinge-moment panels mark where that limit acted (one strip per run, in its "
        "colour).",
        fig,
    )


def kalman_estimates(results: Results) -> list[Figure]:
    """True states (solid) against the Kalman estimates (dashed), per observer simulation."""
    plt = _pyplot()
    s = results.scales
    figures = []
    for name, runs in _simulation_groups(results).items():
        runs = [r for r in runs if r.response.estimates is not None]
        if not runs:
            continue
        dof = runs[0].dof
        surface = runs[0].surface_index
        if surface is None:
            surface = DOF_NAMES.index("flap")
        states = [
            ("plunge h, mm", 0, s.semichord * 1000.0),
            ("pitch α, deg", 1, DEG),
            ("flap β, deg", surface, DEG),
            ("flap rate β̇, deg/s", dof + surface, DEG * s.pitch_frequency),
        ]
        fig, axes = plt.subplots(2, 2, figsize=(10.0, 6.0), sharex=True)
        for ax, (ylabel, index, factor) in zip(axes.ravel(), states, strict=True):
            for r, run in enumerate(runs):
                colour = RUN_COLOURS[r % len(RUN_COLOURS)]
                true = run.response.states[:, index] * factor
                estimate = run.response.estimates[:, index] * factor
                label = f"{_run_label(run)} true"
                ax.plot(*envelope(run.time, true), color=colour, lw=1.0, label=label)
                ax.plot(
                    *envelope(run.time, estimate), color=colour, lw=1.0, ls="--", label="estimate"
                )
            ax.set_ylabel(ylabel)
        for ax in axes[1]:
            ax.set_xlabel("t̄ = ω_α t")
        axes[0][0].legend(fontsize=7, ncol=2)
        fig.suptitle(f"Kalman estimates (dashed) against the true states (solid): {name}")
        fig.tight_layout()
        figures.append(
            Figure(
                f"kalman-{_slug(name)}",
                f"Kalman estimates, {name}",
                "The observer's state estimates fed back to the controller, against the "
                "simulated states.",
                fig,
            )
        )
    return figures


def _run_label(run: Any) -> str:
    if run.speed_ratio is not None:
        return f"V̄ = {run.speed:.4f} ({run.speed_ratio:g} V̄_F)"
    return f"V̄ = {run.speed:.4f}"


def _slug(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_" else "-" for c in name).strip("-") or "run"


def all_figures(results: Results, crossings: Sequence[Any] = ()) -> list[Figure]:
    """Every figure of a run, in report order."""
    figures = [vg_vf(results, crossings), root_locus(results), rfa_fit(results)]
    closed = closed_loop_locus(results)
    if closed is not None:
        figures.append(closed)
    figures += time_histories(results)
    figures += kalman_estimates(results)
    return figures


# ---------------------------------------------------------------------------------------------
# Studies and similarity checks (plain tables in, figures out)


def _column(rows: Sequence[dict[str, Any]], key: str) -> Any:
    """A study column as floats (NaN where empty or not a number)."""
    out = []
    for row in rows:
        try:
            out.append(float(row.get(key) or "nan"))
        except (TypeError, ValueError):
            out.append(math.nan)
    return np.asarray(out)


def study_boundary(keys: Sequence[str], rows: Sequence[dict[str, Any]]) -> Figure | None:
    """The flutter boundary of a study: V̄_F (and V̄_D) against each varied key.

    One key: lines through the variants in key order, V_F in m/s on the right; several keys:
    one scatter panel per key. ``None`` when no key is numeric.
    """
    numeric = [k for k in keys if np.isfinite(_column(rows, k)).any()]
    if not numeric:
        return None
    plt = _pyplot()
    flutter, divergence = _column(rows, "flutter_speed"), _column(rows, "divergence_speed")
    si = _column(rows, "flutter_speed_si")
    fig, axes = plt.subplots(1, len(numeric), figsize=(max(7.0, 4.2 * len(numeric)), 4.5))
    axes = np.atleast_1d(axes)
    for ax, key in zip(axes, numeric, strict=True):
        x = _column(rows, key)
        order = np.argsort(x, kind="stable")
        style = "o-" if len(numeric) == 1 else "o"
        ax.plot(x[order], flutter[order], style, color=FLUTTER_COLOUR, ms=4, label="flutter V̄_F")
        if np.isfinite(divergence).any():
            ax.plot(
                x[order], divergence[order], "D--" if len(numeric) == 1 else "D",
                color=DIVERGENCE_COLOUR, ms=4, label="divergence V̄_D",
            )  # fmt: skip
        missing = ~np.isfinite(flutter)
        if missing.any():
            ax.plot(x[missing], np.zeros(missing.sum()), "x", color="k", label="no flutter found")
        ax.set_xlabel(key)
        ax.set_ylabel("V̄ = V/(b ω_α)")
        ratio = si / flutter
        if len(numeric) == 1 and np.isfinite(ratio).any():
            # V_F/V̄_F = b ω_α: constant unless the key changes b or ω_α
            spread = np.nanmax(ratio) / np.nanmin(ratio) - 1.0
            if spread < 1e-9:
                factor = float(np.nanmedian(ratio))
                ax.secondary_yaxis(
                    "right", functions=(lambda v, f=factor: v * f, lambda v, f=factor: v / f)
                ).set_ylabel("V, m/s")
    axes[0].legend(loc="best")
    fig.suptitle("flutter boundary of the study")
    fig.tight_layout()
    return Figure(
        "study-boundary",
        "Flutter boundary",
        "Flutter (red) and divergence (blue) speeds of each variant against the varied keys; "
        "crosses at V̄ = 0 mark variants without a flutter point in the searched interval.",
        fig,
    )


def similarity_outputs(outputs: Sequence[dict[str, Any]]) -> Figure | None:
    """Each output's relative error, model at full scale against full scale (log scale)."""
    rows = [o for o in outputs if isinstance(o.get("relative_error"), int | float)]
    if not rows:
        return None
    plt = _pyplot()
    floor = 1e-16
    errors = np.maximum([float(o["relative_error"]) for o in rows], floor)
    fig, ax = plt.subplots(figsize=(9.0, 0.25 * len(rows) + 1.5))
    colours = ["#1a7f37" if o.get("held") else FLUTTER_COLOUR for o in rows]
    y = np.arange(len(rows))
    ax.barh(y, errors, color=colours, left=floor)
    ax.set_xscale("log")
    ax.set_yticks(y, [str(o.get("name")) for o in rows], fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("relative error |ŷ_model − y_full| / |y_full| (green: held)")
    fig.tight_layout()
    return Figure(
        "similarity-outputs",
        "Outputs, model against full scale",
        "The relative error of each output, the model's value brought to full scale against "
        "the full-scale case's; green outputs are held (within the tolerance).",
        fig,
    )


def similarity_attribution(attribution: Sequence[dict[str, Any]]) -> Figure | None:
    """Stacked shares of each output's discrepancy per broken group (and the residual)."""
    rows = [a for a in attribution if a.get("group") != "all"]
    rows = [a for a in rows if isinstance(a.get("share"), int | float)]
    if not rows:
        return None
    plt = _pyplot()
    outputs = list(dict.fromkeys(str(a["output"]) for a in rows))
    groups = list(dict.fromkeys(str(a["group"]) for a in rows))
    share = {(str(a["output"]), str(a["group"])): float(a["share"]) for a in rows}
    fig, ax = plt.subplots(figsize=(9.0, 0.3 * len(outputs) + 1.8))
    y = np.arange(len(outputs))
    left_pos, left_neg = np.zeros(len(outputs)), np.zeros(len(outputs))
    for g, group in enumerate(groups):
        values = np.array([share.get((o, group), 0.0) for o in outputs])
        colour = LAG_COLOUR if group == "residual" else MODE_COLOURS[g % len(MODE_COLOURS)]
        left = np.where(values >= 0, left_pos, left_neg)
        ax.barh(y, values, left=left, color=colour, label=group)
        left_pos += np.maximum(values, 0)
        left_neg += np.minimum(values, 0)
    ax.axvline(1.0, color="k", lw=0.7, ls="--")
    low, high = ATTRIBUTION_RANGE
    ax.set_xlim(low, high)
    for i, output in enumerate(outputs):
        # shares far outside [0, 1] (interactions between groups): the value is written
        shares = [share.get((output, g), 0.0) for g in groups]
        if min(shares) < low or max(shares) > high:
            text = ", ".join(f"{g} {v:+.3g}" for g, v in zip(groups, shares, strict=True))
            ax.text(
                high, i, f" beyond the axis: {text}", fontsize=6, va="center", ha="right",
                bbox={"fc": "white", "ec": "none", "alpha": 0.85, "pad": 1},
            )  # fmt: skip
    ax.set_yticks(y, outputs, fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("share of the discrepancy ln(ŷ_model / y_full) removed by restoring the group")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    fig.tight_layout()
    return Figure(
        "similarity-attribution",
        "Attribution",
        "For each output that is not held, the share of its discrepancy that restoring each "
        "broken group alone removes; the residual is what single restorations do not explain.",
        fig,
    )


#: x range of the attribution chart (a share outside it is written beside its bar).
ATTRIBUTION_RANGE = (-1.5, 2.5)

#: Panels of the similarity overlay: variable of the recording, axis label.
SIMILARITY_PANELS = (
    ("plunge", "ξ = h/b"),
    ("pitch", "α, rad"),
    ("flap", "β, rad"),
    ("flap_rate", "β̇/ω_α"),
    ("hinge_moment", "H̄"),
)


def similarity_histories(histories: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> list[Figure]:
    """Full scale (solid) and model (dashed) nondimensional histories, one figure per run."""
    plt = _pyplot()
    figures = []
    for run, variables in histories.items():
        panels = [(v, label) for v, label in SIMILARITY_PANELS if v in variables]
        if not panels:
            continue
        fig, axes = plt.subplots(len(panels), 1, figsize=(9.0, 1.7 * len(panels) + 0.8))
        axes = np.atleast_1d(axes)
        for ax, (variable, label) in zip(axes, panels, strict=True):
            for side, style, colour in (("full", "-", MODE_COLOURS[0]), ("model", "--", "k")):
                if side in variables[variable]:
                    t, y = variables[variable][side]
                    ax.plot(*envelope(t, y), style, color=colour, lw=1.0, label=side)
            ax.set_ylabel(label)
        axes[0].legend(loc="upper right", labels=["full scale", "model"])
        axes[-1].set_xlabel("t̄ = ω_α t")
        fig.suptitle(f"{run}: full scale (solid) and model (dashed), nondimensional")
        fig.tight_layout()
        figures.append(
            Figure(
                f"similarity-{_slug(run)}",
                f"Time histories, {run}",
                "Both cases' nondimensional histories overlaid (read back from the folder's "
                "recording); a similar model draws over the full scale.",
                fig,
            )
        )
    return figures
