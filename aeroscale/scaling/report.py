"""Markdown reports of a similarity comparison and of a series (text from data, no I/O)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from aeroscale.scaling.series import Series
from aeroscale.scaling.similarity import AttributionRow, Similarity


def number(value: float | None, spec: str = ".6g") -> str:
    """A value for a table; ``—`` for a missing one."""
    return "—" if value is None else format(value, spec)


def percent(value: float | None) -> str:
    return "—" if value is None else f"{100.0 * value:.1f}%"


def table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |" for row in rows]
    return "\n".join(lines)


def group_rows(groups: Sequence[Any]) -> list[list[str]]:
    return [
        [
            f"`{g.name}`",
            g.expression,
            number(g.full),
            number(g.model),
            number(g.ratio),
            g.status,
        ]
        for g in groups
    ]


def headline(sim: Similarity) -> list[str]:
    """One-line findings: how many outputs are held; what moves the flutter speed."""
    held = sum(r.held for r in sim.outputs)
    lines = [
        f"{held} of {len(sim.outputs)} outputs held to a relative {sim.rtol:g}; "
        f"{len(sim.broken)} broken group(s): "
        + (", ".join(f"`{g.name}` (×{number(g.ratio, '.4g')})" for g in sim.broken) or "none")
    ]
    for output in ("flutter_speed", "flutter_frequency_ratio", "divergence_speed"):
        rows = [a for a in sim.attribution if a.output == output]
        if rows:
            lines.append(attribution_sentence(output, rows, sim))
    return lines


def attribution_sentence(output: str, rows: Sequence[AttributionRow], sim: Similarity) -> str:
    """``flutter_speed: model 2.20 vs 2.45 (−10.4%); section.mass_ratio explains 97% ...``."""
    row = next(r for r in sim.outputs if r.name == output)
    mapped = row.model_at_full_scale
    change = f"{(mapped / row.full - 1.0) * 100:+.2f}%" if mapped is not None and row.full else "—"
    parts = [
        f"`{a.group}` {percent(a.share)} (∂ln y/∂ln π = {number(a.sensitivity, '.3g')})"
        for a in rows
        if a.group not in ("all", "residual")
    ]
    residual = next((a for a in rows if a.group == "residual"), None)
    text = (
        f"`{output}`: model {number(mapped, '.6g')} vs full scale {number(row.full, '.6g')} "
        f"({change}); share of the discrepancy removed by restoring each group alone: "
        + "; ".join(parts)
    )
    if residual is not None:
        text += f"; residual {percent(residual.share)}"
    return text


def markdown(sim: Similarity) -> str:
    """The ``similarity.md`` report."""
    f = sim.factors
    out = [
        f"# Similarity: {sim.model} against {sim.full}",
        "",
        f"Factors (model/full scale), inferred from b, ω_α·b and ρ: n_b = {f.length:.6g}, "
        f"n_V = {f.velocity:.6g}, n_ρ = {f.density:.6g}.",
        "",
        *[f"- {line}" for line in headline(sim)],
        "",
        "## Similarity ledger",
        "",
        table(
            ["group", "expression", "full scale", "model", "ratio", "status"],
            group_rows(sim.groups),
        ),
        "",
        "## Outputs",
        "",
        "Dimensional outputs are compared at full scale: the model's value divided by its "
        "predicted factor.",
        "",
        table(
            ["output", "full scale", "model", "factor", "model at full scale", "rel. error", ""],
            [
                [
                    f"`{r.name}`",
                    number(r.full),
                    number(r.model),
                    number(r.factor, ".4g") if r.dimensional else "1",
                    number(r.model_at_full_scale),
                    number(r.relative_error, ".2e"),
                    "held" if r.held else "**not held**",
                ]
                for r in sim.outputs
            ],
        ),
    ]
    if sim.attribution:
        out += [
            "",
            "## Attribution",
            "",
            "share: the fraction of ln(ŷ_model/y_full) removed by restoring the group alone; "
            "`all`: every broken group restored together; `residual`: 1 − Σ shares "
            "(interactions, saturation). sensitivity: ∂ln y/∂ln π at the model.",
            "",
            table(
                ["output", "group", "share", "sensitivity", "restored value"],
                [
                    [
                        f"`{a.output}`",
                        f"`{a.group}`",
                        percent(a.share),
                        number(a.sensitivity, ".4g"),
                        number(a.restored),
                    ]
                    for a in sim.attribution
                ],
            ),
        ]
    if sim.notes:
        out += ["", "## Notes", "", *[f"- {n}" for n in sim.notes]]
    return "\n".join(out) + "\n"


def series_markdown(series: Series) -> str:
    """The ``similarity.md`` report of a series."""
    labels = [p.label for p in series.points]
    out = [
        f"# Similarity series of {series.full} ({series.preset} preset)",
        "",
        "Models: "
        + "; ".join(
            f"{p.label} (n_b = {p.factors.length:.4g}, n_V = {p.factors.velocity:.4g}, "
            f"n_ρ = {p.factors.density:.4g})"
            for p in series.points
        ),
        "",
        "## Refined requirements",
        "",
    ]
    out += [f"- {r.text}" for r in series.requirements] or [
        "- none: every dimensional output follows the slope its Π groups predict"
    ]
    out += [
        "",
        "## Log-log slopes of the dimensional outputs against n_b",
        "",
        table(
            ["output", "fitted", "predicted", "misfit (ln)", "", *labels],
            [
                [
                    f"`{r.name}`",
                    number(r.fitted, ".4f"),
                    number(r.predicted, ".4f"),
                    number(r.misfit, ".2e"),
                    "**departs**" if r.departs else "",
                    *[number(v, ".4g") for v in r.values],
                ]
                for r in series.slopes
                if r.dimensional
            ],
        ),
        "",
        "## Nondimensional outputs (predicted slope 0)",
        "",
        table(
            ["output", "fitted", "", *labels],
            [
                [
                    f"`{r.name}`",
                    number(r.fitted, ".4f"),
                    "**departs**" if r.departs else "",
                    *[number(v, ".4g") for v in r.values],
                ]
                for r in series.slopes
                if not r.dimensional
            ],
        ),
    ]
    if series.notes:
        out += ["", "## Notes", "", *[f"- {n}" for n in series.notes]]
    return "\n".join(out) + "\n"
