"""The unit registry and quantity parsing.

A case value is either a plain number, taken in the setting's documented unit, or a string
with units (``"35 in"``, ``"110 rad/s"``, ``"4 deg"``, ``"729.3 lbf*in/in"``). Values are
stored in the documented unit, which is always SI with angles in radians.

Building a pint registry costs about half a second, so it is built once per process and only
when a string with units is met.
"""

from __future__ import annotations

import json
import math
import re
from functools import lru_cache
from typing import Any

# What a plain number means for each documented unit, in words, for error messages.
_UNIT_WORDS = {
    "m": "a length",
    "rad": "an angle",
    "rad/s": "an angular rate",
    "1/s": "a frequency",
    "s": "a time",
    "N": "a force per unit span",
    "N*m/m": "a moment per unit span",
    "kg/m**3": "a density",
    "m/s": "a speed",
    "Pa": "a pressure or modulus",
    "V": "a voltage",
    "m/V": "a piezoelectric coefficient",
    "K": "a temperature",
}

_EXAMPLES = {
    "m": '"35 in"',
    "rad": '"4 deg"',
    "rad/s": '"90 deg/s"',
    "1/s": '"10 Hz"',
    "s": '"0.5 s"',
    "N*m/m": '"729.3 lbf*in/in"',
    "N": '"100 N"',
    "kg/m**3": '"1.225 kg/m**3"',
    "m/s": '"340 m/s"',
    "Pa": '"8.7 Mpsi"',
    "V": '"200 V"',
    "m/V": '"7.09e-9 in/V"',
}


_STARTS_WITH_NUMBER = re.compile(r"^\s*[-+]?(\d|\.\d|inf|nan)", re.IGNORECASE)

#: Plain units read without pint (importing it and building its registry is most of loading a
#: case: 0.2–0.6 s): written unit → (documented unit, factor). Factors are those pint uses
#: bit for bit (tests/test_units.py checks each against pint); anything else goes to pint.
#: lbf·in/in in N·m/m as pint evaluates it (0.45359237 kg × 9.80665 m/s² = 4.4482216152605,
#: one ulp less); fixed here so that both paths give the same bits.
_POUND_FORCE_INCH_PER_INCH = 4.4482216152605005
_PLAIN_UNITS: dict[str, tuple[str, float]] = {
    "m": ("m", 1.0),
    "cm": ("m", 0.01),
    "mm": ("m", 0.001),
    "in": ("m", 0.0254),
    "ft": ("m", 12 * 0.0254),  # pint: 12 in (0.30479999999999996)
    "rad": ("rad", 1.0),
    "deg": ("rad", math.pi / 180.0),
    "rad/s": ("rad/s", 1.0),
    "deg/s": ("rad/s", math.pi / 180.0),
    "s": ("s", 1.0),
    "ms": ("s", 0.001),
    "N": ("N", 1.0),
    "lbf*in/in": ("N*m/m", _POUND_FORCE_INCH_PER_INCH),
    "kg/m": ("kg/m", 1.0),
    "kg/m**3": ("kg/m**3", 1.0),
    "m/s": ("m/s", 1.0),
    "Pa": ("Pa", 1.0),
    "kPa": ("Pa", 1e3),
    "MPa": ("Pa", 1e6),
    "bar": ("Pa", 1e5),
    "atm": ("Pa", 101325.0),
    "lbf/ft**2": ("Pa", 47.88025898033586),  # psf, as pint evaluates it
    "psi": ("Pa", 6894.7572931683635),
    "K": ("K", 1.0),
    "N*m/m": ("N*m/m", 1.0),
    "V": ("V", 1.0),
}
_PLAIN_QUANTITY = re.compile(
    r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z][A-Za-z*/]*(?:\*\*\d+)?)\s*$"
)


class QuantityError(ValueError):
    """A value could not be read as a quantity in the expected unit."""

    def __init__(self, message: str, hint: str | None = None):
        super().__init__(message)
        self.hint = hint


def describe(unit: str) -> str:
    """Words for what a unit measures, e.g. ``"an angular rate"``."""
    return _UNIT_WORDS.get(unit, f"a quantity in {unit}")


def example(unit: str) -> str:
    return _EXAMPLES.get(unit, f'"1 {unit}"')


@lru_cache(maxsize=1)
def registry() -> Any:
    """The process-wide pint ``UnitRegistry`` (built on first use)."""
    import pint

    try:  # a parsed-definitions cache cuts construction from ~0.2 s to ~0.03 s
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:")
    except Exception:
        # A cache is never a reason to fail: besides an unwritable folder, pint's cache
        # writes its pickle in place, so another process reading it mid-write (two runs or a
        # pool's workers starting at once on a machine without the cache) sees a truncated
        # pickle, which raises whatever unpickling the fragment raises.
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def to_unit(value: object, unit: str) -> float:
    """Convert a case value to a float in ``unit``.

    Parameters
    ----------
    value : float, int or str
        A plain number (already in ``unit``) or a string with units.
    unit : str
        The documented unit, e.g. ``"rad/s"``.

    Returns
    -------
    float
        The magnitude in ``unit``.

    Raises
    ------
    QuantityError
        If the value is not a number, cannot be parsed, or has the wrong dimension.
    """
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise QuantityError(
            f"expected {describe(unit)}, got {_show(value)}", f"e.g. {example(unit)}"
        )
    if not isinstance(value, str):
        try:
            return _finite(float(value), value, unit)
        except OverflowError:  # a TOML integer beyond any float
            return _finite(math.inf, value, unit)
    plain = _PLAIN_QUANTITY.match(value)
    if plain is not None:
        target, factor = _PLAIN_UNITS.get(plain.group(2), ("", 0.0))
        if target == unit:
            return _finite(float(plain.group(1)) * factor, value, unit)
    import pint

    ureg = registry()
    try:
        if not _STARTS_WITH_NUMBER.match(value):  # pint reads "Hz" as 1 Hz
            raise ValueError(value)
        quantity = ureg.Quantity(value.strip())
    except (pint.errors.PintError, ValueError, TypeError, AttributeError, SyntaxError):
        raise QuantityError(
            f"expected {describe(unit)} (e.g. {example(unit)}), got {_show(value)}",
            "write a number followed by a unit",
        ) from None
    if not isinstance(quantity, ureg.Quantity) or quantity.unitless:  # "35": a number, no unit
        magnitude = getattr(quantity, "magnitude", quantity)
        raise QuantityError(
            f"expected {describe(unit)} with a unit (e.g. {example(unit)}), got {_show(value)}",
            f"add a unit, or write the plain number {magnitude:g} for {unit}",
        )
    units_text = str(quantity.units)
    try:
        if _is_hertz(quantity) and ureg.Quantity(1.0, unit).check("1/[time]") and "rad" in unit:
            # pint treats Hz as 1/s; an angular rate in cycles per second needs 2*pi.
            return _finite(float(quantity.to("Hz").magnitude) * 2.0 * math.pi, value, unit)
        return _finite(float(quantity.to(unit).magnitude), value, unit)
    except pint.errors.DimensionalityError:
        raise QuantityError(
            f"expected {describe(unit)} (e.g. {example(unit)}), got {_show(value)}",
            f"'{units_text}' cannot be converted to {unit}",
        ) from None


def _is_hertz(quantity: Any) -> bool:
    """Whether a quantity is written purely in hertz (Hz, kHz, ...), i.e. cycles per second."""
    items = list(quantity.unit_items())
    return len(items) == 1 and items[0][1] == 1 and items[0][0].endswith("hertz")


def _finite(number: float, value: object, unit: str) -> float:
    """No setting means anything with NaN or infinity: "inf m" and "1e400 m" (which overflows a
    float) are refused here, once, for every quantity of every table."""
    if not math.isfinite(number):
        raise QuantityError(
            f"expected {describe(unit)}, got {_show(value)}",
            f"e.g. {example(unit)}",
        )
    return number


def _show(value: object) -> str:
    """A value as it would be written in TOML, for messages."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, int | float):
        return repr(value)
    text = repr(value)
    return text if len(text) < 60 else text[:57] + "..."
