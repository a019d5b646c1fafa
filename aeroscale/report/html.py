"""Render a report as one self-contained HTML page (Jinja2; figures inline as SVG).

The page has no external reference: styles are inline, figures are ``<svg>`` elements, and no
script is loaded; printing it from a browser gives a PDF with page breaks between parts.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Sequence
from typing import Any

from aeroscale.folder_files import MAX_DEPTH, depth
from aeroscale.report.load_folder import RunInput

#: Inputs table: (dotted key, symbol, description, SI from the nondimensional value or None).
SECTION_ROWS: tuple[tuple[str, str, str], ...] = (
    ("section.semichord", "b", "semichord"),
    ("section.mass_ratio", "μ", "mass ratio m/(πρb²)"),
    ("section.elastic_axis", "a", "elastic axis, semichords aft of mid-chord"),
    ("section.damping_ratio", "ζ", "structural damping ratio"),
    ("section.pitch.frequency", "ω_α", "pitch natural frequency"),
    ("section.pitch.static_moment", "x_α", "pitch static moment S_α/(mb)"),
    ("section.pitch.radius_of_gyration_sq", "r_α²", "pitch radius of gyration² I_α/(mb²)"),
    ("section.plunge.frequency_ratio", "ω_h/ω_α", "plunge frequency ratio"),
    ("section.flap.hinge", "c", "flap hinge, semichords aft of mid-chord"),
    ("section.flap.static_moment", "x_β", "flap static moment S_β/(mb)"),
    ("section.flap.radius_of_gyration_sq", "r_β²", "flap radius of gyration² I_β/(mb²)"),
    ("section.flap.frequency_ratio", "ω_β/ω_α", "flap frequency ratio"),
    ("flow.density", "ρ", "air density"),
    ("flow.speed_of_sound", "a∞", "speed of sound"),
    ("flow.mach", "M", "Mach number of the aerodynamics"),
)
#: Tables of the resolved case that are not providers.
NOT_PROVIDERS = {"case", "section", "flow", "stability", "simulation", "scaling", "schema"}


def _get(table: dict[str, Any], dotted: str) -> Any:
    value: Any = table
    for part in dotted.split("."):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return value


def _si(key: str, value: Any, settings: dict[str, Any], scales: dict[str, Any]) -> str:
    """The dimensional form of a nondimensional input (or its SI value with its unit)."""
    if not isinstance(value, int | float) or isinstance(value, bool):
        return ""
    b = _number_or_none(scales.get("semichord") or _get(settings, "section.semichord"))
    w = _number_or_none(scales.get("pitch_frequency") or _get(settings, "section.pitch.frequency"))
    m = _number_or_none(scales.get("mass_per_span"))
    if key == "section.semichord":
        return f"{value:.4g} m (chord {2 * value:.4g} m)"
    if key == "section.pitch.frequency":
        return f"{value:.4g} rad/s = {value / (2 * math.pi):.4g} Hz"
    if key == "section.mass_ratio" and m:
        return f"m = {m:.4g} kg/m"
    if key.endswith("frequency_ratio") and w:
        return f"{value * w:.4g} rad/s = {value * w / (2 * math.pi):.4g} Hz"
    if key in ("section.elastic_axis", "section.flap.hinge") and b:
        return f"{value * b:+.4g} m from mid-chord"
    if key.endswith("static_moment") and b and m:
        return f"S = {value * m * b:.4g} kg·m/m"
    if key.endswith("radius_of_gyration_sq") and b and m:
        return f"I = {value * m * b * b:.4g} kg·m²/m"
    if key == "flow.density":
        return f"{value:.4g} kg/m³"
    if key == "flow.speed_of_sound":
        return f"{value:.4g} m/s"
    return ""


def _number_or_none(value: Any) -> float | None:
    """A finite number, else ``None`` (a resolved case read back may hold anything)."""
    if isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value):
        return float(value)
    return None


def _nondim(key: str, value: Any) -> str:
    if key in ("section.semichord", "section.pitch.frequency"):
        return "1 (reference)"
    if key in ("flow.density", "flow.speed_of_sound"):
        return "reference"
    if isinstance(value, float):
        return f"{value:.6g}"
    return "—" if value is None else str(value)


def input_rows(settings: dict[str, Any], scales: dict[str, Any]) -> list[dict[str, str]]:
    rows = []
    for key, symbol, text in SECTION_ROWS:
        value = _get(settings, key)
        if value is None:
            continue
        rows.append(
            {
                "key": key,
                "symbol": symbol,
                "text": text,
                "nondim": _nondim(key, value),
                "si": _si(key, value, settings, scales),
            }
        )
    return rows


def provider_tables(settings: dict[str, Any]) -> list[dict[str, Any]]:
    out = []
    for name, table in settings.items():
        if name in NOT_PROVIDERS or not isinstance(table, dict):
            continue
        values = {k: _show(v) for k, v in table.items() if k != "kind"}
        out.append({"section": name, "kind": table.get("kind", "—"), "settings": values})
    stability = settings.get("stability")
    if isinstance(stability, dict):
        out.insert(
            0,
            {
                "section": "stability",
                "kind": stability.get("method", "—"),
                "settings": {k: _show(v) for k, v in stability.items()},
            },
        )
    return out


def _show(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_show(v)}" for k, v in value.items()) + "}"
    return str(value)


def comment_line(text: str, prefix: str) -> str | None:
    """The rest of the resolved case's ``# prefix: …`` header comment, if present."""
    match = re.search(rf"^# {re.escape(prefix)}:? (.*)$", text, re.MULTILINE)
    return match.group(1).strip() if match else None


def _environment() -> Any:
    import jinja2

    env = jinja2.Environment(
        loader=jinja2.PackageLoader("aeroscale.report", "templates"),
        autoescape=jinja2.select_autoescape(["html", "j2"]),
        undefined=jinja2.ChainableUndefined,  # a missing key shows as nothing
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["num"] = _number
    env.filters["deg"] = lambda v: _number(None if v is None else math.degrees(v), ".3f")
    return env


def _number(value: Any, spec: str = ".4g") -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int | float):
        return format(value, spec)
    return str(value)


def _figures_markup(figures: Sequence[Any], first: int = 0) -> list[dict[str, Any]]:
    """The template's entries of ``figures``, the ``first``-th figure of the page on: each
    figure's SVG ids start with its index on the page, so two figures whose names give the
    same slug (simulations ``case I`` and ``case-I``) do not share a ``clipPath`` id."""
    out = []
    for index, figure in enumerate(figures, first):
        out.append(
            {
                "name": figure.name,
                "title": figure.title,
                "caption": figure.caption,
                # our own SVG: the template marks it safe
                "svg": figure.svg(f"f{index}-{figure.name}"),
            }
        )
        figure.close()
    return out


def _finite(value: Any) -> Any:
    """``value``, or ``None`` for a non-finite float (as the results document writes it)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _point_row(label: str, point: dict[str, Any], density: Any) -> dict[str, Any]:
    """A row of the open-loop table: the point's values and its speed in knots."""
    from aeroscale.report import figures as fg

    tas = point.get("speed_si")
    eas = None
    if tas and density and density > 0:  # a folder read back may hold anything
        eas = tas * math.sqrt(density / fg.SEA_LEVEL_DENSITY)
    return {
        "label": label,
        **point,
        "knots_tas": None if tas is None else tas / fg.KNOT,
        "knots_eas": None if eas is None else eas / fg.KNOT,
    }


def typed_points(results: Any) -> list[dict[str, Any]]:
    """The flutter and divergence rows from the typed results
    (:class:`~aeroscale.results.CriticalPoint`)."""
    ol, s = results.open_loop, results.scales
    rows = []
    for label, point in (("flutter", ol.flutter), ("divergence", ol.divergence)):
        if point is None:
            rows.append({"label": label, "absent": True})
            continue
        values: dict[str, Any] = {
            "speed": point.speed,
            # the run's scales: a point rebuilt from a folder's arrays may carry none
            "mach": point.aerodynamic_mach if point.mach_dependent else s.mach(point.speed),
            "speed_si": s.speed(point.speed),
            "aerodynamic_mach": point.aerodynamic_mach if point.mach_dependent else None,
            "matched": point.matched,
            "method": ol.method,
        }
        if point.frequency_ratio is not None:
            values["frequency_ratio"] = point.frequency_ratio
            values["frequency_hz"] = point.frequency_ratio * s.pitch_frequency / (2 * math.pi)
            values["reduced_frequency"] = point.reduced_frequency
        values = {k: _finite(float(v)) if _real(v) else v for k, v in values.items()}
        rows.append(_point_row(label, values, s.density))
    return rows


def _real(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def document_points(open_loop: dict[str, Any], scales: dict[str, Any]) -> list[dict[str, Any]]:
    """The flutter and divergence rows from a results document read back (no arrays)."""
    rows = []
    for label in ("flutter", "divergence"):
        point = open_loop.get(label)
        if isinstance(point, dict):
            rows.append(_point_row(label, point, scales.get("density")))
        else:
            rows.append({"label": label, "absent": True})
    return rows


def closed_loop_row(point: Any) -> dict[str, Any]:
    """A row of the closed-loop table from a :class:`~aeroscale.results.ClosedLoopPoint`."""
    return {
        "speed_ratio": _finite(point.speed_ratio),
        "speed": _finite(point.speed),
        "mach": _finite(point.mach),
        "design_speed": _finite(point.design_speed),
        "max_real_part": _finite(point.max_real_part),
        "stable": bool(point.stable),
        "requirement_note": point.extra.get("requirement_note"),
    }


def render_run(data: RunInput) -> str:
    """The HTML page of one run."""
    from aeroscale.report import figures as fg
    from aeroscale.version import __version__

    doc = data.document
    settings: dict[str, Any] = {}
    if data.resolved_text is not None:
        try:
            settings = tomllib.loads(data.resolved_text)
        except tomllib.TOMLDecodeError as exc:
            data.missing.append(f"the resolved case is not valid TOML ({exc}); no case table")
        except RecursionError:  # tomllib recurses once per level of nesting
            data.missing.append("the resolved case is nested too deep to be a case; no case table")
        if depth(settings) > MAX_DEPTH:  # the tables below walk it recursively
            data.missing.append("the resolved case is nested too deep to be a case; no case table")
            settings = {}
    scales = doc.get("scales") or {}
    ol = doc.get("open_loop") or {}
    crossings = ol.get("crossings") or []
    figures: dict[str, list[dict[str, Any]]] = {"open": [], "closed": [], "sims": [], "kalman": []}
    if data.results is not None:
        built = fg.all_figures(data.results, crossings)
        for index, figure in enumerate(built):
            part = (
                "open"
                if figure.name in ("vg-vf", "root-locus", "rfa-fit", "lco-bifurcation")
                else "closed"
                if figure.name in ("closed-loop-locus", "margins", "nyquist")
                else "kalman"
                if figure.name.startswith("kalman-")
                else "sims"
            )
            figures[part] += _figures_markup([figure], index)
    if data.results is not None:
        points = typed_points(data.results)
        closed_loop: list[Any] = [closed_loop_row(r) for r in data.results.closed_loop]
    else:  # a folder without arrays: its validated document, as written
        points = document_points(ol, scales)
        closed_loop = doc.get("closed_loop") or []
    folder = str(data.folder) if data.folder is not None else None
    case_file = f"{folder}/case.resolved.toml" if folder else "case.resolved.toml"
    reproduce = f"aeroscale run {case_file} -o {folder or 'runs/' + str(doc.get('case'))}"
    software = doc.get("software") or {}
    return str(
        _environment()
        .get_template("run.html.j2")
        .render(
            doc=doc,
            case=settings.get("case") or {"name": doc.get("case", "?")},
            inputs=input_rows(settings, scales),
            providers=provider_tables(settings),
            provider_versions=comment_line(data.resolved_text or "", "providers"),
            chain=comment_line(data.resolved_text or "", "composed from"),
            derived=comment_line(data.resolved_text or "", "derived"),
            missing=data.missing,
            open_loop=ol,
            points=points,
            crossings=crossings,
            closed_loop=closed_loop,
            closed_loop_flutter=doc.get("closed_loop_flutter"),
            simulations=doc.get("simulations") or [],
            figures=figures,
            written_by=software.get("version"),
            version=__version__,
            command=data.command,
            reproduce=reproduce,
            resolved_text=data.resolved_text,
            fits=data.fits,
            # a page from a folder (no command: not run --report) of a case with flutter
            fits_elsewhere=data.command is None and isinstance(ol.get("flutter"), dict),
            case_file=case_file,
        )
    )
