"""Quantity parsing: a case value is a plain number in the documented unit, or text with units."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest

from aeroscale import units
from aeroscale.units import QuantityError, describe, example, to_unit


@pytest.mark.parametrize(
    ("value", "unit", "expected"),
    [
        ("35 in", "m", 0.889),
        ("0.889 m", "m", 0.889),
        ("88.9 cm", "m", 0.889),
        ("110 rad/s", "rad/s", 110.0),
        ("17.507 Hz", "rad/s", 17.507 * 2 * math.pi),  # Hz counts cycles: × 2π
        ("1 kHz", "rad/s", 2000 * math.pi),
        ("60 rpm", "rad/s", 2 * math.pi),
        ("10 Hz", "1/s", 10.0),  # a plain frequency is not an angular rate
        ("4 deg", "rad", math.radians(4.0)),
        ("90 deg/s", "rad/s", math.pi / 2),
        ("729.3 lbf*in/in", "N*m/m", 729.3 * 4.4482216152605),  # in/in cancels: lbf
        ("1.225 kg/m**3", "kg/m**3", 1.225),
        ("  340 m/s  ", "m/s", 340.0),
        ("-35 in", "m", -0.889),  # the sign is kept; bounds are the setting's business
    ],
)
def test_text_with_units_is_converted(value, unit, expected):
    assert to_unit(value, unit) == pytest.approx(expected, rel=1e-12)


def test_hinge_moment_of_the_paper():
    assert to_unit("729.3 lbf*in/in", "N*m/m") == pytest.approx(3244.09, abs=0.01)


def test_17_507_hz_is_the_paper_pitch_frequency():
    assert to_unit("17.507 Hz", "rad/s") == pytest.approx(110.0, rel=1e-5)


@pytest.mark.parametrize(("value", "unit"), [(0.889, "m"), (110, "rad/s"), (0, "rad")])
def test_a_plain_number_is_taken_in_the_documented_unit(value, unit):
    result = to_unit(value, unit)
    assert result == value and isinstance(result, float)


@pytest.mark.parametrize("value", [math.inf, -math.inf, "inf m", "-inf m", "1e400 m", 10**400])
def test_no_quantity_is_infinite(value):
    # No setting means anything with infinity: "1e400 m" overflows a float to inf,
    # and a TOML integer beyond any float cannot be converted at all.
    with pytest.raises(QuantityError, match="expected a length, got"):
        to_unit(value, "m")


@pytest.mark.parametrize(
    ("value", "unit", "message", "hint"),
    [
        (
            "fast",
            "rad/s",
            'expected an angular rate (e.g. "90 deg/s"), got "fast"',
            "write a number followed by a unit",
        ),
        (
            "3 m",
            "rad/s",
            'expected an angular rate (e.g. "90 deg/s"), got "3 m"',
            "'meter' cannot be converted to rad/s",
        ),
        (
            "4 Hz",
            "rad",
            'expected an angle (e.g. "4 deg"), got "4 Hz"',
            "'hertz' cannot be converted to rad",
        ),
        (
            "35",
            "m",
            'expected a length with a unit (e.g. "35 in"), got "35"',
            "add a unit, or write the plain number 35 for m",
        ),
        (
            "4",
            "rad",
            'expected an angle with a unit (e.g. "4 deg"), got "4"',
            "add a unit, or write the plain number 4 for rad",
        ),
        ("Hz", "rad/s", 'expected an angular rate (e.g. "90 deg/s"), got "Hz"', None),
        ("", "m", 'expected a length (e.g. "35 in"), got ""', None),
        (
            "35 inches of rain",
            "m",
            'expected a length (e.g. "35 in"), got "35 inches of rain"',
            None,
        ),
        (True, "m", "expected a length, got true", 'e.g. "35 in"'),
        (False, "rad", "expected an angle, got false", 'e.g. "4 deg"'),
        ([35, 36], "m", "expected a length, got [35, 36]", 'e.g. "35 in"'),
        (None, "m", "expected a length, got None", 'e.g. "35 in"'),
        (math.nan, "m", "expected a length, got nan", 'e.g. "35 in"'),
        ("nan m", "m", 'expected a length, got "nan m"', 'e.g. "35 in"'),
    ],
)
def test_values_that_are_not_quantities_of_the_unit(value, unit, message, hint):
    with pytest.raises(QuantityError) as info:
        to_unit(value, unit)
    assert str(info.value) == message
    if hint is not None:
        assert info.value.hint == hint
    assert isinstance(info.value, ValueError)  # pydantic turns it into a validation error


def test_words_and_examples_for_units():
    assert describe("rad/s") == "an angular rate"
    assert describe("furlong/fortnight") == "a quantity in furlong/fortnight"
    assert example("N*m/m") == '"729.3 lbf*in/in"'
    assert example("furlong") == '"1 furlong"'


@pytest.mark.parametrize("written", sorted(units._PLAIN_UNITS))
def test_plain_units_read_without_pint_give_pints_bits(written):
    # The fast path (no pint import, no registry) must give exactly what pint gives: the same
    # float, so a case's results do not depend on which path read it.
    unit, _ = units._PLAIN_UNITS[written]
    ureg = units.registry()
    for number in ("35", "1.5", "729.3", "-0.9", "77.8627", "1e-3", "110", "2.5E2", ".5"):
        text = f"{number} {written}"
        expected = float(ureg.Quantity(text).to(unit).magnitude)
        assert units.to_unit(text, unit) == expected, text
        assert units.to_unit(f"  {number}{written} ", unit) == expected


def test_the_shipped_quantities_load_without_importing_pint():
    code = (
        "import sys; from aeroscale.units import to_unit; "
        "[to_unit(v, u) for v, u in (('35 in', 'm'), ('110 rad/s', 'rad/s'), ('4 deg', 'rad'), "
        "('90 deg/s', 'rad/s'), ('729.3 lbf*in/in', 'N*m/m'), ('77.8627 kg/m', 'kg/m'))]; "
        "print('pint' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
    # A unit of the wrong dimension still gets pint's message.
    with pytest.raises(units.QuantityError, match="expected an angle") as info:
        units.to_unit("35 in", "rad")
    assert info.value.hint == "'inch' cannot be converted to rad"


def test_a_cache_being_written_by_another_process_falls_back_to_no_cache(monkeypatch):
    """pint writes its definitions cache in place; a process that reads it mid-write gets a
    truncated pickle. The registry is then built without the cache, not refused."""
    import pickle

    import pint

    real = pint.UnitRegistry

    def half_written_cache(*args, **kwargs):
        if "cache_folder" in kwargs:
            pickle.loads(pickle.dumps({"definitions": list(range(50))})[:-7])  # truncated
        return real(*args, **kwargs)

    monkeypatch.setattr(pint, "UnitRegistry", half_written_cache)
    units.registry.cache_clear()
    try:
        assert units.registry().Quantity("35 in").to("m").magnitude == pytest.approx(0.889)
    finally:
        units.registry.cache_clear()
