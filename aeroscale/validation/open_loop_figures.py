"""Open loop: the figures of docs/validation/presente2001.md (matplotlib)."""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np

from aeroscale.validation.open_loop_setup import BASE, FIGURES, LABEL, PAPER, slope
from aeroscale.validation.open_loop_tables import in_vacuo

# Figures
# --------------------------------------------------------------------------------------------


def figure_mach(sweep: dict[str, np.ndarray], t2: dict[Any, Any], plunge: dict[str, Any]) -> str:
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 7.4))
    m = sweep["mach"]
    ax.plot(
        m, sweep["base_p1_v"], "-o", color="C0", ms=4, label="flutter μ = 25.6 (full scale, GSM), p"
    )
    ax.plot(
        m, sweep["base_pk_v"], "--s", color="C0", ms=4, mfc="none", label="flutter μ = 25.6, p-k"
    )
    ax.plot(m, sweep["asm_p1_v"], "-o", color="C2", ms=4, label="flutter ASM (μ = 20.241), p")
    ax.plot(m, sweep["asm_pk_v"], "--s", color="C2", ms=4, mfc="none", label="flutter ASM, p-k")
    ax.plot(
        m,
        plunge["sweep"][:, 0],
        "-.",
        color="C3",
        lw=1.5,
        label="flutter μ = 25.6, ω_h/ω_α = 0.25/2π (§5.5), p",
    )
    ax.plot(m, sweep["base_div"], ":", color="C0", label="divergence μ = 25.6")
    ax.plot(m, sweep["asm_div"], ":", color="C2", label="divergence μ = 20.241")
    v = np.linspace(0.0, 4.0, 50)
    for model, at, text in (
        ("full", 2.75, "M = V/a: full scale, ASM"),
        ("gsm", 3.45, "M = V/a: GSM"),
    ):
        ax.plot(slope(model) * v, v, "-", color="0.45", lw=1)
        offset = (-128, -3) if model == "full" else (6, -4)
        ax.annotate(
            text,
            (slope(model) * at, at),
            xytext=offset,
            textcoords="offset points",
            fontsize=8,
            color="0.3",
        )
    for model, marker in (("full", "*"), ("gsm", "P")):
        p = PAPER[model]
        extra = " (= ASM)" if model == "full" else ""
        ax.plot(
            p["mf"], p["vf"], marker, color="C3", ms=14, label=f"paper V̄_F {LABEL[model]}{extra}"
        )
        ax.plot(
            p["vd"] * slope(model),
            p["vd"],
            marker,
            color="C1",
            ms=12,
            mfc="none",
            label=f"paper V̄_D {LABEL[model]}, at M = V̄_D ω_α b/a",
        )
    for key in (("full", "matched", "p"), ("gsm", "matched", "p"), ("asm", "matched", "p")):
        r = t2[key]
        ax.plot(
            r["mach"],
            r["vf"],
            "o",
            color="k",
            ms=8,
            mfc="none",
            label="aeroscale matched (p)" if key[0] == "asm" else None,
        )
    ax.set_xlim(0, 0.82)
    ax.set_ylim(1.8, 3.6)
    ax.set_xlabel("Mach number of the aerodynamics")
    ax.set_ylabel("V̄ = V/(ω_α b)")
    ax.set_title("Flutter and divergence speed at fixed Mach (dlm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=2)
    bx.plot(m, sweep["base_p1_w"], "-o", color="C0", ms=4, label="μ = 25.6, p")
    bx.plot(m, sweep["base_pk_w"], "--s", color="C0", ms=4, mfc="none", label="μ = 25.6, p-k")
    bx.plot(m, sweep["asm_p1_w"], "-o", color="C2", ms=4, label="ASM, p")
    bx.plot(m, sweep["asm_pk_w"], "--s", color="C2", ms=4, mfc="none", label="ASM, p-k")
    bx.plot(m, plunge["sweep"][:, 1], "-.", color="C3", lw=1.5, label="ω_h/ω_α = 0.25/2π, p")
    for model, marker in (("full", "*"), ("gsm", "P")):
        p = PAPER[model]
        bx.plot(
            p["mf"],
            p["wf"] / 110.0,
            marker,
            color="C3",
            ms=14,
            label=f"paper {LABEL[model]}: printed value as rad/s, ω_α = 110",
        )
        bx.plot(
            p["mf"],
            2 * np.pi * p["wf"] / 660.0,
            marker,
            color="C4",
            ms=12,
            mfc="none",
            label=f"paper {LABEL[model]}: as Hz with the ASM's ω_α = 660",
        )
    bx.set_xlabel("Mach number of the aerodynamics")
    bx.set_ylabel("ω_F/ω_α")
    bx.set_title(
        "Flutter frequency (read as Hz with ω_α = 110: 2.68 and 3.19, off scale)", fontsize=10
    )
    bx.grid(alpha=0.3)
    bx.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=2)
    fig.tight_layout()
    name = "presente2001_flutter_vs_mach.png"
    fig.savefig(FIGURES / name, dpi=130)
    plt.close(fig)
    return name


def figure_locus(lc: dict[str, Any], flutter_point: Any) -> str:
    p, pk, cols = lc["p"], lc["pk"], lc["structural"]
    fig = plt.figure(figsize=(12, 5.4))
    ax = fig.add_subplot(1, 2, 1)
    ev = p.eigenvalues
    sc = None
    for j in range(ev.shape[1]):
        branch = ev[:, j]
        keep = branch.imag >= -1e-9
        sc = ax.scatter(
            branch.real[keep],
            branch.imag[keep],
            c=p.speeds[keep],
            s=5,
            cmap="viridis",
            vmin=0.1,
            vmax=3.2,
        )
    ax.plot(
        0,
        flutter_point.frequency_ratio,
        "r*",
        ms=14,
        label=f"flutter V̄ = {flutter_point.speed:.4f}, ω/ω_α = {flutter_point.frequency_ratio:.4f}",
    )
    for w in in_vacuo(BASE):
        ax.plot(0, w, "k+", ms=10)
    ax.axvline(0, color="k", lw=0.7)
    ax.set_xlim(-1.2, 0.15)
    ax.set_ylim(-0.05, 2.5)
    ax.set_xlabel("Re λ (t̄ units)")
    ax.set_ylabel("Im λ = ω/ω_α")
    ax.set_title(f"Open-loop root locus, full scale, M = {lc['mach']:.4f} (matched), p method")
    ax.legend(fontsize=8, loc="upper left")
    fig.colorbar(sc, ax=ax, label="V̄")  # type: ignore[arg-type]
    bx = fig.add_subplot(2, 2, 2)
    cx = fig.add_subplot(2, 2, 4)
    names = ["plunge branch", "pitch branch", "flap branch"]
    order = cols[np.argsort(ev[0, cols].imag)]
    for n, j in enumerate(order):
        branch = ev[:, j]
        bx.plot(p.speeds, branch.real, color=f"C{n}", label=f"{names[n]} (p)")
        cx.plot(p.speeds, np.abs(branch.imag), color=f"C{n}")
        bx.plot(
            pk.speeds,
            pk.eigenvalues[:, n].real,
            "o",
            color=f"C{n}",
            ms=3,
            mfc="none",
            label=f"{names[n]} (p-k)",
        )
        cx.plot(pk.speeds, np.abs(pk.eigenvalues[:, n].imag), "o", color=f"C{n}", ms=3, mfc="none")
    for axis in (bx, cx):
        axis.axvline(flutter_point.speed, color="r", lw=0.8)
        axis.axvline(2.441, color="C3", lw=0.8, ls="--")
        axis.grid(alpha=0.3)
    bx.axhline(0, color="k", lw=0.7)
    bx.set_ylim(-0.35, 0.1)
    bx.set_ylabel("Re λ")
    bx.legend(fontsize=7, ncol=2)
    bx.set_title("red: aeroscale flutter; dashed: paper V̄_F = 2.441")
    cx.set_xlabel("V̄")
    cx.set_ylabel("ω/ω_α")
    fig.tight_layout()
    name = "presente2001_root_locus_full_scale.png"
    fig.savefig(FIGURES / name, dpi=130)
    plt.close(fig)
    return name


def figure_readings(fits: list[dict[str, Any]], rds: list[dict[str, Any]]) -> str:
    fig, ax = plt.subplots(figsize=(8, 6.6))
    for n, fit in enumerate(fits):
        fam = fit["family"]
        ax.plot(fam[:, 1], fam[:, 2], "-", color=f"C{n}", label=f"{fit['name']} varied alone")
        ax.plot(fit["gsm"][0], fit["full"][0], "o", color=f"C{n}", ms=6)
    for number, r in enumerate(rds):
        g, f = r["gsm"][0], r["full"][0]
        if np.isfinite(g) and np.isfinite(f) and 2.3 < g < 2.8 and 2.15 < f < 2.65 and number:
            ax.plot(g, f, "x", color="0.3", ms=6)
            ax.annotate(str(number), (g, f), xytext=(3, 3), textcoords="offset points", fontsize=7)
    ax.plot(
        PAPER["gsm"]["vf"],
        PAPER["full"]["vf"],
        "*",
        color="C3",
        ms=18,
        mfc="none",
        mew=1.5,
        label="paper (2.579, 2.441)",
    )
    base = rds[0]
    ax.plot(base["gsm"][0], base["full"][0], "ks", ms=8, label="Table 1 as written")
    ax.axvline(PAPER["gsm"]["vf"], color="C3", lw=0.6, ls="--")
    ax.axhline(PAPER["full"]["vf"], color="C3", lw=0.6, ls="--")
    ax.set_xlim(2.3, 2.8)
    ax.set_ylim(2.15, 2.65)
    ax.set_xlabel("V̄_F at M = 0.123 (GSM)")
    ax.set_ylabel("V̄_F at M = 0.702 (full scale)")
    ax.set_title("One parameter at a time (p, dlm); × n: reading n of §5.3")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    name = "presente2001_readings.png"
    fig.savefig(FIGURES / name, dpi=130)
    plt.close(fig)
    return name


# --------------------------------------------------------------------------------------------
