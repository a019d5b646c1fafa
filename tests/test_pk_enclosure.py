"""The certified p-k scan's enclosures against brute force (dense ω sampling).

aeroscale/model/pk_enclosure.py encloses every frozen-k eigenvalue over an ω cell in a disc
about an exact cubic (docs/theory.md §6, "The certified scan"). These tests sample the cells
densely on random sections and check that every eigenvalue is where the certificate says, that
the derivative bound used for uniqueness holds, that a certificate made 100 times too tight
would be caught by the same check, and that the roots found are every sign change a dense
scan sees.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from aeroscale_aero.theodorsen import theodorsen_loads, theodorsen_matrices

from aeroscale.model import pk
from aeroscale.model import pk_enclosure as enclosure
from aeroscale.model import stability as st
from tests._flutter_reference import section

SAMPLES = 161


def _cases(count: int, fast: tuple[int, ...]) -> list:
    """Indices 0 … count − 1, all but ``fast`` behind ``-m slow``. The default suite keeps a
    two- and a three-degree-of-freedom section of each check (the generator's sections 0–2
    and 5 are two-dof, 3 and 4 three-dof); the slow run sweeps them all."""
    return [i if i in fast else pytest.param(i, marks=pytest.mark.slow) for i in range(count)]


@cache
def _table(axis: float, hinge: float | None) -> st.LoadsInterpolant:
    return st.LoadsInterpolant(lambda k: theodorsen_loads(k, axis, hinge), 10.0)


def _random_sections(count: int, seed: int = 16):
    rng = np.random.default_rng(seed)
    out: list[pk.PkSystem] = []
    while len(out) < count:
        three = bool(rng.integers(2))
        axis = float(rng.choice([-0.4, -0.2, 0.0]))
        hinge = 0.6 if three else None
        x_a = rng.uniform(0.0, 0.4)
        flap = (0.6, rng.uniform(-0.01, 0.02), rng.uniform(0.005, 0.05), rng.uniform(0.8, 4))
        s = section(
            float(np.exp(rng.uniform(np.log(2.0), np.log(100.0)))),
            axis,
            x_a,
            x_a**2 + rng.uniform(0.05, 0.5),
            rng.uniform(0.1, 1.4),
            float(rng.choice([0.0, 0.02])),
            flap if three else None,
        )
        eig = np.linalg.eigvalsh(s.mass_matrix())
        if eig.min() > 0.02 * eig.max():
            c2 = theodorsen_matrices(axis, hinge).mass
            out.append(pk.PkSystem.build(s, _table(axis, hinge), c2))
    return out


def _cells(system, rng, count):
    """Random cells [ω_a, ω_b] at random speeds: widths from 10⁻³ to 0.5, anywhere in
    (0, 2.5], some near ω = 0."""
    v = rng.uniform(0.3, 4.0, count)
    centre = np.exp(rng.uniform(np.log(1e-3), np.log(2.0), count))
    half = centre * rng.uniform(0.01, 0.4, count)
    low, high = centre - half, centre + half
    pieces = pk._pieces(system)
    assert pieces is not None
    cells = enclosure.enclose(pieces, system._template, system.stiffness, v, low / v, high / v)
    return pieces, cells, v, low, high


def _inside(system, cells, v, low, high, scale=1.0):
    """For every isolated cell: the worst ratio, over SAMPLES points of the cell and every
    disc, of the distance from the disc's exact centre to the nearest eigenvalue over the
    certified radius (× ``scale``); and whether each disc held exactly one eigenvalue at every
    sample (counted against the radius × ``scale``)."""
    u = np.linspace(0.0, 1.0, SAMPLES)
    worst, single = [], []
    for c in np.flatnonzero(cells.isolated.all(axis=1)):
        w = low[c] + (high[c] - low[c]) * u
        values = system.frozen(np.full(w.size, v[c]), w)  # (S, 2n)
        t = w / v[c] - cells.centre[c]
        p = cells.poly[:, c]  # (4, 2n)
        centre = cells.values[c] + t[:, None] * (p[1] + t[:, None] * (p[2] + t[:, None] * p[3]))
        distance = np.abs(values[:, None, :] - centre[:, :, None])  # (S, disc, eigenvalue)
        radius = scale * cells.radius[c][None, :, None]
        worst.append(float((distance.min(axis=2) / radius[:, :, 0]).max()))
        single.append(bool(np.all((distance <= radius).sum(axis=2) == 1)))
    return np.asarray(worst), np.asarray(single)


@pytest.mark.parametrize("index", _cases(6, (0, 3)))
def test_every_eigenvalue_stays_in_its_disc_over_the_cell(index):
    # 40 random cells of a random section; each isolated one sampled at 161 points: every
    # disc holds exactly one eigenvalue, within the certified radius. The radii are rigorous
    # up to the documented safety factor, so no tolerance is added.
    system = _random_sections(6)[index]
    rng = np.random.default_rng(100 + index)
    _, cells, v, low, high = _cells(system, rng, 40)
    worst, single = _inside(system, cells, v, low, high)
    assert worst.size >= 10  # most random cells are certifiable
    assert np.all(single)
    assert worst.max() <= 1.0


def test_a_certificate_100_times_too_tight_is_caught():
    # The same check with every radius scaled by 0.01 must fail somewhere: the radii are not
    # vacuous (a check that passes for any radius would prove nothing).
    failures = 0
    for index, system in enumerate(_random_sections(3)):
        rng = np.random.default_rng(100 + index)
        _, cells, v, low, high = _cells(system, rng, 40)
        worst, single = _inside(system, cells, v, low, high, scale=0.01)
        failures += int(np.sum(worst > 1.0)) + int(np.sum(~single))
    assert failures > 0


@pytest.mark.parametrize("index", range(3))
def test_the_derivative_bound_holds_on_each_piece(index):
    # piece_derivative_bound encloses g_i′(k) = Im λ_i′(k) − V̄ over a sub-interval of one
    # spline piece (Cauchy's estimate on the piece's complex extension). Central differences
    # of the eigenvalue inside disc i (step 10⁻⁶ in k: truncation ~10⁻¹² times g‴, which is
    # bounded since the spline is C²; rounding ~10⁻¹⁶/10⁻⁶) must lie inside, with 10⁻⁶ of
    # relative slack.
    system = _random_sections(3)[index]
    rng = np.random.default_rng(200 + index)
    pieces, cells, v, _, _ = _cells(system, rng, 40)
    size = cells.values.shape[1]
    ok = np.flatnonzero(cells.isolated.all(axis=1))
    cell = np.repeat(ok, size)
    branch = np.tile(np.arange(size), ok.size)
    kc, tau = cells.centre[cell], cells.half[cell]
    # The piece holding a random point of the cell, and a sub-interval of it in the cell.
    k = kc + tau * rng.uniform(-0.9, 0.9, cell.size)
    piece = pieces.piece(k)
    left = np.maximum(pieces.knots[np.maximum(piece - 1, 0)], kc - tau)
    right = np.minimum(pieces.knots[np.minimum(piece, pieces.knots.size - 1)], kc + tau)
    lo, hi = np.maximum(left, k - 0.2 * tau) - kc, np.minimum(right, k + 0.2 * tau) - kc
    low_d, high_d, certified = enclosure.piece_derivative_bound(
        pieces, cells, cell, branch, piece, lo, hi
    )
    checked = 0
    for j in np.flatnonzero(certified):
        ks = kc[j] + np.linspace(lo[j], hi[j], 7)
        step = 1e-6
        around = np.concatenate([ks - step, ks + step])
        speed = v[cell[j]]
        values = system.frozen(np.full(around.size, speed), speed * around)
        t = around - kc[j]
        p = cells.poly[:, cell[j], branch[j]]
        centre = cells.values[cell[j], branch[j]] + t * (p[1] + t * (p[2] + t * p[3]))
        near = np.argmin(np.abs(values - centre[:, None]), axis=1)
        mine = values[np.arange(around.size), near]
        g = mine.imag - speed * around
        derivative = (g[ks.size :] - g[: ks.size]) / (2 * step)
        slack = 1e-6 * (1.0 + np.abs(derivative))
        assert np.all(derivative >= low_d[j] - slack)
        assert np.all(derivative <= high_d[j] + slack)
        checked += 1
    assert checked >= 20


@pytest.mark.parametrize("index", _cases(4, (3,)))
def test_certified_roots_are_every_sign_change_of_a_dense_scan(index):
    # At 2 random speeds, the dense scan (20 001 frequencies over (0, Ω], every rank) sees a
    # set of sign changes; the certified roots are exactly those, each within the grid step.
    system = _random_sections(4)[index]
    rng = np.random.default_rng(300 + index)
    speeds = np.sort(rng.uniform(0.3, 4.0, 2))
    found = pk.roots_at(system, speeds)
    quasi = system.frozen(speeds, np.zeros(speeds.size))
    limit = pk._checked_limit(system, speeds, quasi)
    # roots_at falls back to the sampled scan where a speed is not certified: every one is.
    has_real = np.any(np.abs(quasi.imag) <= pk.OSCILLATORY, axis=1)
    pieces = pk._pieces(system)
    assert pieces is not None
    certified = pk.certified_roots(system, pieces, speeds, limit, real=has_real)
    assert all(roots is not None for roots in certified)
    n = system.dof
    for i, speed in enumerate(speeds):
        w = np.linspace(pk.OSCILLATORY, limit[i], 20_001)
        f = system.frozen(np.full(w.size, speed), w)[:, n:].imag - w[:, None]
        cells, _ = np.nonzero(np.diff(np.sign(f), axis=0) != 0)
        expected = np.sort(0.5 * (w[cells] + w[cells + 1]))
        oscillatory = np.sort(found[i].imag[found[i].imag > pk.OSCILLATORY])
        assert oscillatory.size == expected.size
        assert np.allclose(oscillatory, expected, atol=w[1] - w[0])
