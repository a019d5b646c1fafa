"""Static figures of a run: root locus, V-g and V-f diagrams, and time histories (matplotlib).

Opt-in (``aeroscale run CASE --figures``): matplotlib costs about half a second to import, and
the Rerun recording already holds everything interactively. Writes one PNG into the output
folder.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from aeroscale import hookimpl
from aeroscale.providers import RecorderProvider


class FigureRecorder(RecorderProvider):
    """One PNG: open-loop root locus, V-g, V-f, and the first simulation's pitch history."""

    kind: ClassVar[str] = "figures"
    suffix: ClassVar[str] = ".png"
    summary: ClassVar[str] = "Static PNG figures: root locus, V-g, V-f, time histories"
    default_enabled: ClassVar[bool] = False

    def record(self, results: Any, path: Any) -> None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        ol = results.open_loop
        locus = ol.locus
        fig, axes = plt.subplots(2, 2, figsize=(11, 8.5))
        (ax_locus, ax_g), (ax_f, ax_t) = axes
        upper = locus.eigenvalues.imag >= 0
        for j in range(locus.eigenvalues.shape[1]):
            roots = locus.eigenvalues[:, j]
            keep = upper[:, j]
            ax_locus.plot(roots.real[keep], roots.imag[keep], ".", ms=2)
            ax_g.plot(locus.speeds, locus.damping[:, j], lw=1)
            ax_f.plot(locus.speeds, locus.frequency[:, j], lw=1)
        ax_locus.axvline(0.0, color="k", lw=0.5)
        ax_locus.set(
            xlabel="Re λ / ω_α",
            ylabel="Im λ / ω_α",
            title=f"root locus ({ol.method}, M = {ol.locus_mach:.3f})",
        )
        ax_g.axhline(0.0, color="k", lw=0.5)
        ax_g.set(xlabel="V̄", ylabel="g = 2σ/ω", title="V-g", ylim=(-1.0, 0.5))
        ax_f.set(xlabel="V̄", ylabel="ω/ω_α", title="V-f")
        for point, style in ((ol.flutter, "r*"), (ol.divergence, "bD")):
            if point is not None:
                for axis in (ax_g, ax_f):
                    axis.axvline(point.speed, color=style[0], lw=0.8, ls="--")
        if results.simulations:
            by_name: dict[str, list[Any]] = {}
            for simulation in results.simulations:
                by_name.setdefault(simulation.name, []).append(simulation)
            name, runs = next(iter(by_name.items()))
            for simulation in runs:
                ax_t.plot(
                    simulation.time,
                    np.degrees(simulation.pitch),
                    lw=0.8,
                    label=f"V̄ = {simulation.speed:.4f}",
                )
            ax_t.set(xlabel="t̄ = ω_α t", ylabel="α, deg", title=f"simulation {name}")
            ax_t.legend(fontsize=8)
        else:
            k = ol.rfa.reduced_frequencies
            exact = ol.rfa.exact[:, 1, 1]
            fine = np.linspace(0.0, float(k.max()), 200)
            fit = ol.rfa.evaluate(1j * fine)[:, 1, 1]
            ax_t.plot(k, exact.real, "o", ms=3, label="Re Q₂₂ exact")
            ax_t.plot(k, exact.imag, "s", ms=3, label="Im Q₂₂ exact")
            ax_t.plot(fine, fit.real, "-", lw=1, label="Re Q₂₂ RFA")
            ax_t.plot(fine, fit.imag, "-", lw=1, label="Im Q₂₂ RFA")
            ax_t.set(xlabel="k", title="pitch moment due to pitch: RFA fit")
            ax_t.legend(fontsize=8)
        fig.suptitle(results.case_name)
        fig.tight_layout()
        fig.savefig(Path(path), dpi=110)
        plt.close(fig)

    records_studies: ClassVar[bool] = True

    def record_study(self, study: dict[str, Any], path: Any) -> None:
        """The study's outputs against its varied keys, as one PNG (see ``_study``)."""
        from aeroscale_figures._study import write_study_figure

        write_study_figure(study, Path(path))


@hookimpl
def aeroscale_providers() -> list[type[RecorderProvider]]:
    return [FigureRecorder]
