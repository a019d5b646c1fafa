"""Kernel of Possio's integral equation (2-D subsonic oscillatory lifting surface).

Everything is nondimensional: lengths in semichords b, pressure jump Δp̄ = (p_lower − p_upper)
/ (ρV²), downwash w̄ = w/V (positive up), reduced frequency k = ωb/V, time dependence e^{iωt}.
The integral equation solved by the doublet lattice is

    w̄(x) = −(1/β) ∫_{−1}^{1} Δp̄(ξ) K(x − ξ; k, M) dξ,        β = √(1 − M²),

and this module evaluates K at arbitrary nonzero separations x₀ = x − ξ:

    K(x₀) = −β² G′(x₀) + ik(1 + M²) G(x₀)
            − (i/4) k β² e^{−ikx₀} [ (2/(πβ)) ln((1 + β)/M) + F(k x₀/β²) ],
    G(s)  = −(i/4) e^{iμs} H₀⁽²⁾(κ|s|),   μ = kM²/β²,   κ = kM/β²,
    F(U)  = ∫₀^U e^{iu} H₀⁽²⁾(M|u|) du.

Limits: M = 0 gives the closed form (1/2π)[1/x₀ − ik e^{−ikx₀}(Ci(k|x₀|) + i(π/2 + Si(kx₀)))];
k = 0 gives the Prandtl–Glauert kernel β²/(2πx₀). The derivation is in docs/theory.md
("Compressible aerodynamics: the doublet lattice").
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import NDArray
from scipy import special

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Below this Mach number the compressible kernel is replaced by its M = 0 closed form. The two
#: differ by O(M² ln M) (< 1e-10 relative here), while the compressible form would need Bessel
#: functions of arguments that underflow.
INCOMPRESSIBLE_MACH = 1e-6

#: Largest phase (radians of u = kx/β²) one Gauss–Legendre sub-interval of F may span.
_MAX_SUBINTERVAL_PHASE = 1.0
#: Gauss–Legendre points per sub-interval (regular integrand) and on the log-singular first one.
_GAUSS_REGULAR = 8
_GAUSS_SINGULAR = 16
#: Exponent of the substitution u = U t^q that removes the logarithm at u = 0.
_SINGULAR_POWER = 4


@lru_cache(maxsize=8)
def _gauss_legendre(n: int) -> tuple[FloatArray, FloatArray]:
    """Gauss–Legendre nodes and weights on [0, 1], shape (n,) each."""
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (x + 1.0), 0.5 * w


def _hankel_integrand(u: NDArray[np.float64], mach: float) -> ComplexArray:
    """e^{iu} H₀⁽²⁾(M|u|), any shape; u ≠ 0."""
    z = mach * np.abs(u)
    return np.exp(1j * u) * (special.j0(z) - 1j * special.y0(z))


def _pieces(ends: FloatArray, max_length: float) -> tuple[FloatArray, NDArray[np.intp]]:
    """Break points 0 = b₀ < b₁ < … covering [0, max(ends)] for composite quadrature.

    Every piece [b_{i−1}, b_i] away from zero satisfies b_i ≤ 2 b_{i−1} (so the logarithm at 0 is
    at least one piece-length away and Gauss–Legendre converges geometrically, like 3.7⁻²ⁿ)
    and b_i − b_{i−1} ≤ ``max_length``.

    Parameters
    ----------
    ends : ndarray, shape (m,)
        Sorted, positive, distinct.
    max_length : float

    Returns
    -------
    breaks : ndarray, shape (p + 1,)
    at_end : ndarray of int, shape (m,)
        ``breaks[at_end[j]] == ends[j]``.
    """
    breaks = [0.0]
    at_end = np.empty(ends.size, dtype=np.intp)
    for j, q in enumerate(ends):
        p = breaks[-1]
        grade: list[float] = []  # p·2, p·4, … below q: keeps every piece within a factor 2 of zero
        while p > 0.0 and 2.0 * (grade[-1] if grade else p) < q:
            grade.append(2.0 * (grade[-1] if grade else p))
        for lo, hi in zip([p, *grade], [*grade, q], strict=True):
            n = max(1, int(np.ceil((hi - lo) / max_length - 1e-12)))
            breaks.extend((lo + (hi - lo) * np.arange(1, n + 1) / n).tolist())
        breaks[-1] = float(q)
        at_end[j] = len(breaks) - 1
    return np.asarray(breaks), at_end


def hankel_wake_integral(scale: FloatArray, ends: FloatArray, mach: float) -> ComplexArray:
    """F(U) = ∫₀^U e^{iu} H₀⁽²⁾(M|u|) du at U = scale_i · ends_j.

    Parameters
    ----------
    scale : ndarray, shape (nk,)
        Positive factors (k/β² for the kernel).
    ends : ndarray, shape (nx,)
        Nonzero, distinct, sorted ascending (the separations x₀).
    mach : float
        0 < M < 1.

    Returns
    -------
    ndarray, shape (nk, nx), complex

    Notes
    -----
    The integrand has a logarithmic singularity at u = 0 (from Y₀) and is smooth elsewhere.
    Each side of zero is covered by one set of pieces (:func:`_pieces`, shared by every row
    since U scales with ``scale``): the first, [0, b₁], by the substitution u = b₁ t⁴, which
    turns the logarithm into t³ ln t, then Gauss–Legendre; every other piece by Gauss–Legendre,
    pieces graded geometrically towards zero and no longer than one radian of e^{iu}. A
    cumulative sum gives F at every end point in one pass, so the cost is linear in the number
    of distinct separations.
    """
    scale = np.asarray(scale, dtype=float)
    ends = np.asarray(ends, dtype=float)
    out = np.empty((scale.size, ends.size), dtype=complex)
    if ends.size == 0 or scale.size == 0:
        return out
    max_length = _MAX_SUBINTERVAL_PHASE / float(np.max(scale))
    t_reg, w_reg = _gauss_legendre(_GAUSS_REGULAR)
    t_sing, w_sing = _gauss_legendre(_GAUSS_SINGULAR)
    q = _SINGULAR_POWER
    t_sub = t_sing**q
    w_sub = w_sing * q * t_sing ** (q - 1)
    sc = scale[:, None, None]
    for side, sign in ((np.nonzero(ends > 0)[0], 1.0), (np.nonzero(ends < 0)[0][::-1], -1.0)):
        if side.size == 0:
            continue
        breaks, at_end = _pieces(np.abs(ends[side]), max_length)
        lo, hi = breaks[:-1], breaks[1:]
        nodes = sign * (lo[:, None] + (hi - lo)[:, None] * t_reg)  # (p, g)
        values = _hankel_integrand(sc * nodes, mach) @ w_reg  # (nk, p)
        values[:, 0] = _hankel_integrand(sc[:, :, 0] * (sign * hi[0] * t_sub), mach) @ w_sub
        pieces = (sign * (hi - lo)) * scale[:, None] * values
        out[:, side] = np.cumsum(pieces, axis=1)[:, at_end - 1]
    return out


def steady_kernel(x0: FloatArray, mach: float) -> FloatArray:
    """Prandtl–Glauert kernel β²/(2πx₀), shape of ``x0``."""
    return (1.0 - mach * mach) / (2.0 * np.pi * np.asarray(x0, dtype=float))


def incompressible_kernel(k: FloatArray, x0: FloatArray) -> ComplexArray:
    """M = 0 oscillatory kernel for k > 0.

    Parameters
    ----------
    k : ndarray, shape (nk,)
    x0 : ndarray, shape (nx,), nonzero

    Returns
    -------
    ndarray, shape (nk, nx), complex
    """
    kk = np.asarray(k, dtype=float)[:, None]
    x = np.asarray(x0, dtype=float)[None, :]
    si, _ = special.sici(kk * x)
    _, ci = special.sici(kk * np.abs(x))
    wake = ci + 1j * (0.5 * np.pi + si)
    return (1.0 / x - 1j * kk * np.exp(-1j * kk * x) * wake) / (2.0 * np.pi)


def compressible_kernel(k: FloatArray, x0: FloatArray, mach: float) -> ComplexArray:
    """Possio kernel for k > 0 and 0 < M < 1.

    Parameters
    ----------
    k : ndarray, shape (nk,)
    x0 : ndarray, shape (nx,), sorted ascending, nonzero
    mach : float

    Returns
    -------
    ndarray, shape (nk, nx), complex
    """
    kk = np.asarray(k, dtype=float)[:, None]
    x = np.asarray(x0, dtype=float)[None, :]
    beta2 = 1.0 - mach * mach
    beta = np.sqrt(beta2)
    mu = kk * mach * mach / beta2
    kappa = kk * mach / beta2
    z = kappa * np.abs(x)
    phase = np.exp(1j * mu * x)
    h0 = special.j0(z) - 1j * special.y0(z)
    h1 = special.j1(z) - 1j * special.y1(z)
    g = -0.25j * phase * h0
    dg = -0.25j * phase * (1j * mu * h0 - kappa * np.sign(x) * h1)
    upstream = 2.0 / (np.pi * beta) * np.log((1.0 + beta) / mach)  # ∫_{-∞}^0 e^{iu}H₀⁽²⁾(M|u|)du
    wake = upstream + hankel_wake_integral(kk[:, 0] / beta2, x[0], mach)
    return (
        -beta2 * dg
        + 1j * kk * (1.0 + mach * mach) * g
        - 0.25j * kk * beta2 * np.exp(-1j * kk * x) * wake
    )


def kernel(k: FloatArray, x0: FloatArray, mach: float) -> ComplexArray:
    """K(x₀; k, M) for every k (any k ≥ 0) and every separation.

    Parameters
    ----------
    k : ndarray, shape (nk,)
        Reduced frequencies, ≥ 0. k = 0 rows use the steady (Prandtl–Glauert) kernel exactly.
    x0 : ndarray, shape (nx,)
        Separations x − ξ in semichords, sorted ascending, nonzero.
    mach : float
        0 ≤ M < 1.

    Returns
    -------
    ndarray, shape (nk, nx), complex
    """
    k = np.asarray(k, dtype=float)
    x0 = np.asarray(x0, dtype=float)
    out = np.empty((k.size, x0.size), dtype=complex)
    steady = k == 0.0
    out[steady] = steady_kernel(x0, mach)
    if np.any(~steady):
        ko = k[~steady]
        if mach < INCOMPRESSIBLE_MACH:
            out[~steady] = incompressible_kernel(ko, x0)
        else:
            out[~steady] = compressible_kernel(ko, x0, mach)
    return out


def kernel_slopes(
    k: FloatArray, x0: FloatArray, mach: float, values: ComplexArray
) -> tuple[ComplexArray, ComplexArray]:
    """K′(x₀) and K″(x₀) from K (``values``) without another wake integral.

    Differentiating K(x₀) = ∫_{−∞}^{x₀} e^{−ik(x₀−s)} G_yy(s, 0) ds gives K′ = G_yy − ikK and
    K″ = G_yy′ − ikK′, where on the axis the field equation gives

        G_yy = −β² G″ + 2ikM² G′ − k²M² G,

    and G(s) = −(i/4) e^{iμs} H₀⁽²⁾(κ|s|) is differentiated in closed form (derivation in
    docs/theory.md, "The two-block lattice"). For M below ``INCOMPRESSIBLE_MACH``
    G_yy = −1/(2πs²); at k = 0, G_yy = −β²/(2πs²).

    Parameters
    ----------
    k : ndarray, shape (nk,)
    x0 : ndarray, shape (nx,), nonzero
    mach : float
    values : ndarray, shape (nk, nx)
        K(x₀) from :func:`kernel`.

    Returns
    -------
    (K′, K″) : ndarrays, shape (nk, nx), complex
    """
    kk = np.asarray(k, dtype=float)[:, None]
    x = np.asarray(x0, dtype=float)[None, :]
    beta2 = 1.0 - mach * mach
    steady = kk[:, 0] == 0.0
    gyy = np.empty(values.shape, dtype=complex)
    dgyy = np.empty(values.shape, dtype=complex)
    scale = 1.0 if mach < INCOMPRESSIBLE_MACH else beta2
    gyy[steady] = np.broadcast_to(-scale / (2.0 * np.pi * x * x), gyy[steady].shape)
    dgyy[steady] = np.broadcast_to(scale / (np.pi * x**3), dgyy[steady].shape)
    moving = ~steady
    if np.any(moving):
        if mach < INCOMPRESSIBLE_MACH:
            gyy[moving] = np.broadcast_to(-1.0 / (2.0 * np.pi * x * x), gyy[moving].shape)
            dgyy[moving] = np.broadcast_to(1.0 / (np.pi * x**3), dgyy[moving].shape)
        else:
            km = kk[moving]
            mu = km * mach * mach / beta2
            kappa = km * mach / beta2
            sign = np.sign(x)
            z = kappa * np.abs(x)
            h0 = special.j0(z) - 1j * special.y0(z)
            h1 = special.j1(z) - 1j * special.y1(z)
            f0 = h0  # f(s) = H₀⁽²⁾(κ|s|) and its s-derivatives
            f1 = -kappa * sign * h1
            f2 = -kappa * kappa * (h0 - h1 / z)
            f3 = kappa**3 * sign * (h1 + h0 / z - 2.0 * h1 / (z * z))
            c = -0.25j * np.exp(1j * mu * x)  # G = c f, c′ = iμ c
            g0 = c * f0
            g1 = c * (f1 + 1j * mu * f0)
            g2 = c * (f2 + 2j * mu * f1 - mu * mu * f0)
            g3 = c * (f3 + 3j * mu * f2 - 3.0 * mu * mu * f1 - 1j * mu**3 * f0)
            m2 = mach * mach
            gyy[moving] = -beta2 * g2 + 2j * km * m2 * g1 - km * km * m2 * g0
            dgyy[moving] = -beta2 * g3 + 2j * km * m2 * g2 - km * km * m2 * g1
    slope = gyy - 1j * kk * values
    curvature = dgyy - 1j * kk * slope
    return slope, curvature
