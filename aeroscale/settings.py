"""Settings declared once: type, default, unit, bounds and description.

Every case-file table (core sections and each provider's own settings) is a subclass of
:class:`Settings`. A field is declared with :func:`setting`; validation, the case-file
reference in the docs and the JSON Schema are all derived from that one declaration.

Quantities are stored in their documented unit (SI, angles in radians). A plain number is taken
in that unit; a string is parsed with pint and converted.
"""

from __future__ import annotations

import types
from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, model_validator

from aeroscale.units import QuantityError, to_unit


def setting(
    default: Any = ...,
    *,
    description: str,
    unit: str | None = None,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    examples: list[Any] | None = None,
    file: bool = False,
) -> Any:
    """Declare one setting.

    Parameters
    ----------
    default : object, optional
        The default; leave out for a required setting.
    description : str
        One sentence for the docs and the JSON Schema.
    unit : str, optional
        The documented unit of a quantity. A plain number is taken in this unit, and a string
        with units is converted to it.
    gt, ge, lt, le : float, optional
        Bounds, in ``unit``.
    examples : list, optional
        Example values for the docs.
    file : bool
        The value is a file's path: a relative one resolves against the folder of the case
        file that sets it (an ``extends`` base's own; the working directory for ``--set``),
        and the loaded case holds it absolute, as the resolved and scaled cases write it.
    """
    extra: dict[str, Any] = {}
    if unit is not None:
        extra["unit"] = unit
    if file:
        extra["file"] = True
    return Field(
        default,
        description=description,
        gt=gt,
        ge=ge,
        lt=lt,
        le=le,
        examples=examples,
        json_schema_extra=extra or None,
    )


def printable_name(name: str) -> str:
    """The rule of every name a case gives (``[case] name``, ``[[simulation]] name``): not
    empty, and printable, since names are printed to terminals (no escapes, no bells).

    Raises
    ------
    ValueError
        For pydantic's field validators, which report it at the key's line.
    """
    if not name.strip():
        raise ValueError("must not be empty")
    if not name.isprintable():
        raise ValueError(
            "must not contain control characters (newlines, tabs, escapes); "
            "hint: put longer text in description"
        )
    return name


def field_unit(model: type[BaseModel], name: str) -> str | None:
    """The documented unit of a field, or ``None`` for a plain value."""
    extra = model.model_fields[name].json_schema_extra
    if isinstance(extra, dict):
        unit = extra.get("unit")
        return unit if isinstance(unit, str) else None
    return None


class Settings(BaseModel):
    """Base of every settings table: unknown keys are errors, values are immutable, and every
    number is finite (``allow_inf_nan=False`` for plain numbers; :func:`~aeroscale.units.to_unit`
    refuses a non-finite quantity such as ``"inf m"`` or ``"1e400 m"``)."""

    model_config = ConfigDict(
        extra="forbid",
        frozen=True,
        validate_default=False,
        strict=True,
        allow_inf_nan=False,
        defer_build=True,
    )

    @model_validator(mode="before")
    @classmethod
    def _parse_quantities(cls, data: Any) -> Any:
        """Convert every quantity field to its documented unit before validation.

        A value that cannot be converted is replaced by an :class:`InvalidQuantity`, which
        fails the field's type check; the error renderer shows the conversion's own message.
        Done at model level (not per field) so that discriminator fields stay validator-free.
        """
        if not isinstance(data, dict):
            return data
        converted = dict(data)
        for name, value in data.items():
            if name not in cls.model_fields:
                continue
            unit = field_unit(cls, name)
            if unit is None:
                continue
            try:
                if isinstance(value, list | tuple):
                    converted[name] = [to_unit(v, unit) for v in value]
                else:
                    converted[name] = to_unit(value, unit)
            except QuantityError as exc:
                if isinstance(value, str) and _accepts_text(cls.model_fields[name]):
                    continue  # a str-accepting union (e.g. mach = "matched") decides
                converted[name] = InvalidQuantity(value, exc)
        return converted


class InvalidQuantity:
    """Stands in for a value that could not be converted to its unit (see ``Settings``)."""

    def __init__(self, value: Any, error: QuantityError):
        self.value = value
        self.error = error

    def __repr__(self) -> str:
        return f"{self.value!r} ({self.error})"


def _accepts_text(field: Any) -> bool:
    text = str(field.annotation)
    return "str" in text or "Literal" in text


class EmptySettings(Settings):
    """A provider with no settings of its own."""


class FreeplaySettings(Settings):
    """The keys of a rotational spring with a slack band and a cubic term (docs/theory.md
    §12): [section.pitch], [section.flap] and an actuator's linkage. Linear analyses use the
    full-stiffness spring; the time loop and the limit-cycle analyses the nonlinear one."""

    freeplay: float | None = setting(
        None,
        unit="rad",
        ge=0.0,
        lt=3.14159,
        description="Full width 2δ of the slack band: no moment inside it, the linear spring "
        "outside it measured from the band's edge (default: none).",
        examples=["2.12 deg"],
    )
    freeplay_offset: float | None = setting(
        None,
        unit="rad",
        gt=-3.14159,
        lt=3.14159,
        description="Centre of the slack band (a preload); with no freeplay, the spring's "
        "unloaded position.",
        examples=["0 deg"],
    )
    cubic_stiffness: float | None = setting(
        None,
        unit="1/rad**2",
        description="β in K(s + β s³), s the deflection from the band's edge: > 0 hardening, "
        "< 0 softening (default: linear).",
        examples=[40.0],
    )

    def spring_values(self) -> tuple[float, float, float]:
        """(freeplay, freeplay_offset, cubic_stiffness), 0 for a key not given."""
        return (self.freeplay or 0.0, self.freeplay_offset or 0.0, self.cubic_stiffness or 0.0)


@dataclass(frozen=True)
class SettingDoc:
    """One row of the case-file reference."""

    name: str
    type: str
    default: str
    unit: str
    bounds: str
    description: str


def describe_settings(model: type[BaseModel]) -> list[SettingDoc]:
    """Rows describing every field of a settings model (nested tables excluded)."""
    rows = []
    for name, field in model.model_fields.items():
        annotation = field.annotation
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            continue
        bounds = []
        for meta in field.metadata:
            for attr, symbol in (("gt", ">"), ("ge", "≥"), ("lt", "<"), ("le", "≤")):
                value = getattr(meta, attr, None)
                if value is not None:
                    bounds.append(f"{symbol} {value:g}")
        default = "required" if field.is_required() else _default_text(field.get_default())
        rows.append(
            SettingDoc(
                name=name,
                type=_type_name(annotation),
                default=default,
                unit=field_unit(model, name) or "",
                bounds=", ".join(bounds),
                description=field.description or "",
            )
        )
    return rows


def _type_name(annotation: Any) -> str:
    """A reader's name for a field's type: ``float``, ``one of "p", "pk"``, ``list of float``."""
    import typing

    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is typing.Literal:
        return "one of " + ", ".join(f'"{a}"' if isinstance(a, str) else str(a) for a in args)
    if origin in (typing.Union, types.UnionType):
        names = list(dict.fromkeys(_type_name(a) for a in args if a is not type(None)))
        optional = type(None) in args
        return " or ".join(names) + (" (optional)" if optional else "")
    if origin is list:
        return f"list of {_type_name(args[0])}" if args else "list"
    if origin is dict:
        return f"table of {_type_name(args[1])}" if args else "table"
    if origin is typing.Annotated:
        return _type_name(args[0])
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return "table"
    return str(getattr(annotation, "__name__", annotation)).replace("typing.", "")


def _default_text(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        return "[" + ", ".join(_default_text(v) for v in value) + "]"
    if isinstance(value, str):
        return f'"{value}"'
    if value is None:
        return "none"
    return repr(value).replace("True", "true").replace("False", "false")


def quantity_json_schema(model: type[BaseModel]) -> dict[str, Any]:
    """JSON Schema of a settings model in which quantities accept a number or a string."""
    schema = model.model_json_schema()
    _widen_quantities(schema)
    return schema


def _widen_quantities(node: Any) -> None:
    if isinstance(node, dict):
        if "unit" in node and node.get("type") in ("number", "integer"):
            bounds = {
                k: node.pop(k)
                for k in ("exclusiveMinimum", "minimum", "maximum", "exclusiveMaximum")
                if k in node
            }
            node.pop("type")
            node["anyOf"] = [{"type": "number", **bounds}, {"type": "string"}]
        elif "unit" in node and node.get("type") == "array":
            node["items"] = {"anyOf": [{"type": "number"}, {"type": "string"}]}
        elif "unit" in node and isinstance(node.get("anyOf"), list):
            # an optional quantity (number | None): its number may be a string with units too
            alternatives = node["anyOf"]
            if any(a.get("type") in ("number", "integer") for a in alternatives):
                node["anyOf"] = [*alternatives, {"type": "string"}]
        for value in node.values():
            _widen_quantities(value)
    elif isinstance(node, list):
        for value in node:
            _widen_quantities(value)


__all__ = [
    "EmptySettings",
    "QuantityError",
    "SettingDoc",
    "Settings",
    "describe_settings",
    "field_unit",
    "quantity_json_schema",
    "setting",
]
