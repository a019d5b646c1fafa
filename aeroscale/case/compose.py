"""Compose a case: read a chain of case files (``extends``) and merge it into one document.

One job: the document a case means, with the :class:`Origin` of every value (the file and line
that wrote it, or the command-line option). Validation is not done here; it is done once, on
the composed document, by :mod:`aeroscale.case.load`, which names each problem's origin.

The merge is a pipeline of steps over a :class:`Composition` (document, origins), base first::

    root base file
      → for each derived file, nearest the base first:
          transforms(composition, derived layer)   # insertion point, see below
          merge(composition, derived layer)        # the derived file's tables
      → merge(composition, modifier), in order     # --set: the most derived layers

A *transform* is a callable ``(Composition, Layer) -> Composition`` run before a derived file's
own tables merge, with the composition of its bases: the place where a step that derives values
from the base (e.g. a ``[scaling]`` table producing a scaled model) goes, so that the derived
file's explicit values still override what it derived. :func:`compose`, :func:`compose_text`
and :func:`compose_layers` take them as ``transforms=`` (none by default); the loader
(:mod:`aeroscale.case.load`) is where a built-in step such as issue 8's ``[scaling]`` is passed.

Merge rules (documented for users in ``docs/case-files.md``):

- tables merge key by key, to any depth; a scalar or an array replaces the base's value, so an
  array of tables (``[[simulation]]``) replaces the base's whole array;
- a derived provider table (``[aerodynamics]``, ``[actuator]``, ...) whose ``kind`` differs from
  the base's drops the base's settings of that table (Modelica's ``redeclare``), and so does
  any nested table with a ``kind`` (``--set simulation.0.disturbance.kind=...``);
- ``[actuator]`` may be an array of tables, ``[[actuator]]`` (:data:`NAMED_ARRAYS`), each entry
  named by ``name`` (default its kind): entries merge into the base's entry of the same name
  and new names are appended (:func:`_merge_named`); a single table is a one-element array;
  ``--set actuator.NAME.KEY`` or ``actuator.INDEX.KEY`` reaches one entry;
- keys that are alternatives of one another (``mass_ratio`` / ``mass_per_span``,
  ``atmosphere`` + ``altitude`` / ``density`` + ``speed_of_sound``, see
  :data:`aeroscale.case.schema.ALTERNATIVES`): a layer that sets one group drops the other
  groups it inherited, so a derived file can switch from one to the other;
- ``schema`` and ``extends`` belong to each file and are never inherited: every file of a
  chain declares its own ``schema``.
"""

from __future__ import annotations

import copy
import errno
import os
import re
import tomllib
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from aeroscale.case.locate import LineLocator
from aeroscale.case.schema import ALTERNATIVES, NAMED_ARRAYS, PROVIDER_TABLES, schema_problem
from aeroscale.errors import CaseError, Problem, UsageError

KeyPath = tuple[str | int, ...]

#: The label of values that came from the command line (``Origin.file``).
COMMAND_LINE = "<command line>"

_TOML_POSITION = re.compile(r"\(at line (\d+), column (\d+)\)")
_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


@dataclass(frozen=True)
class Origin:
    """Where a value was written.

    Attributes
    ----------
    file : str
        The case file as the user named it (a base: joined to the directory of the file that
        extends it, as written), or :data:`COMMAND_LINE` for a modifier.
    line : int or None
        1-based line in ``file``; ``None`` for a modifier.
    via : tuple of str
        The derived files that pulled the value in, nearest first (empty for the file the user
        named).
    option : str or None
        The command-line option that set it, e.g. ``'--set section.mass_ratio=20'``.
    """

    file: str
    line: int | None
    via: tuple[str, ...] = ()
    option: str | None = None

    def format(self) -> str:
        """``file:line``, ``file:line (inherited via derived.toml)`` or the option."""
        if self.option is not None:
            return self.option
        where = self.file if self.line is None else f"{self.file}:{self.line}"
        return where + (f" (inherited via {', '.join(self.via)})" if self.via else "")


@dataclass(frozen=True)
class Modifier:
    """One command-line (or programmatic) modification of a case.

    Attributes
    ----------
    key : str
        Dotted key, e.g. ``"section.mass_ratio"``; a whole number indexes an array of tables
        (``"simulation.0.duration"``).
    value : Any
        A TOML value as ``tomllib`` parses it (so ``"0.5 m"`` strings carry units).
    origin : str
        How a problem names it, e.g. ``"--set section.mass_ratio=20"``.
    """

    key: str
    value: Any
    origin: str

    @property
    def path(self) -> KeyPath:
        return tuple(int(p) if p.isdigit() else p for p in self.key.split("."))


def parse_modifier(text: str, option: str = "--set") -> Modifier:
    """Parse ``KEY=TOML-VALUE`` (e.g. ``section.mass_ratio=20``, ``flow.altitude="3 km"``).

    The value is TOML: a number, a boolean, a quoted string (units: ``'"0.5 m"'``), an array or
    an inline table. A bare word is not silently taken as a string.

    Raises
    ------
    UsageError
        Naming the option text, if the key or the value cannot be read.
    """
    shown = f"{option} {text}"
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise UsageError(f"{shown}: expected KEY=VALUE, e.g. {option} section.mass_ratio=20")
    parts = key.split(".")
    if not all(_BARE_KEY.match(part) for part in parts):
        raise UsageError(
            f"{shown}: {key!r} is not a dotted key (letters, digits, '_' and '-' between dots, "
            "e.g. section.pitch.frequency)"
        )
    if parts[0] in ("schema", "extends"):
        raise UsageError(f"{shown}: {parts[0]} belongs to each case file and cannot be set")
    raw = raw.strip()
    if not raw:
        raise UsageError(f"{shown}: no value after '=' (the value is TOML, e.g. {key}=20)")
    try:
        value = tomllib.loads(f"value = {raw}")["value"]
    except tomllib.TOMLDecodeError:
        hint = f"""a string goes in quotes: {option} '{key}="{raw}"'"""
        raise UsageError(f"{shown}: the value is not TOML ({hint})") from None
    return Modifier(key=key, value=value, origin=shown)


@dataclass(frozen=True)
class Layer:
    """One source of values: a case file's own tables (or the modifiers), with their origins.

    Attributes
    ----------
    label : str
        The file as the user named it (see :attr:`Origin.file`).
    path : Path or None
        The file on disk (``None`` for text or modifiers).
    document : dict
        The parsed tables, without ``extends`` (``schema`` included).
    origins : dict
        Key path → :class:`Origin` of every table, array element and value in ``document``.
    extends : Any
        The raw ``extends`` value, ``None`` when the file extends nothing.
    via : tuple of str
        The derived files that pulled this one in, nearest first.
    """

    label: str
    path: Path | None
    document: dict[str, Any]
    origins: dict[KeyPath, Origin]
    extends: Any = None
    via: tuple[str, ...] = ()


@dataclass(frozen=True)
class Composition:
    """A merged document and the origin of every value in it.

    Attributes
    ----------
    document : dict
        Plain TOML data, ready to validate.
    origins : dict
        Key path → :class:`Origin`; look a path up with :func:`locate`.
    chain : tuple of str
        The labels of the files of the ``extends`` chain, **the named (most derived) file
        first, the root base last**.
    """

    document: dict[str, Any]
    origins: dict[KeyPath, Origin] = field(default_factory=dict)
    chain: tuple[str, ...] = ()


Transform = Callable[[Composition, Layer], Composition]


def locate(
    origins: Mapping[KeyPath, Origin], path: Sequence[str | int], fallback: Origin
) -> Origin:
    """Origin of ``path``, else of its nearest enclosing table that has one, else ``fallback``."""
    candidate = tuple(path)
    while candidate:
        found = origins.get(candidate)
        if found is not None:
            return found
        candidate = candidate[:-1]
    return fallback


# --------------------------------------------------------------------------------- reading


#: A case file is a few kilobytes; anything larger than this is refused unread, so that a
#: device (``/dev/zero``) or a stray data file named as a case cannot hang or exhaust memory.
MAX_CASE_BYTES = 16 * 1024 * 1024

#: Deepest nesting of arrays and inline tables a case file may have (cases need 2 or 3).
MAX_NESTING = 50


def read_text(path: Path, label: str, via: tuple[str, ...] = ()) -> str:
    """The text of a case file; a problem names ``label`` (and ``via``, for a base).

    Every file of an ``extends`` chain is read here, so a folder, a device or a pipe is refused
    before it is read, and a file past :data:`MAX_CASE_BYTES` is not read whole.
    """
    try:
        data = _read_case_bytes(path)
        if len(data) > MAX_CASE_BYTES:
            problem = Problem(
                f"larger than {MAX_CASE_BYTES // 2**20} MiB: not a case file",
                file=label,
                hint="name a .toml case file",
                via=via,
            )
            raise CaseError([problem])
        return data.decode("utf-8-sig")  # a byte-order mark is not TOML
    except FileNotFoundError:
        problem = Problem("no such file", file=label, hint="check the path", via=via)
    except UnicodeDecodeError as exc:
        problem = Problem(f"not UTF-8 text ({exc.reason})", file=label, line=1, via=via)
    except OSError as exc:
        problem = Problem(
            f"cannot read: {exc.strerror}", file=label, hint="check the path", via=via
        )
    raise CaseError([problem])


def _read_case_bytes(path: Path) -> bytes:
    """The file's bytes; a folder, a device or a pipe is refused before it is read."""
    import stat

    mode = path.stat().st_mode  # FileNotFoundError, PermissionError: reported by the caller
    if not stat.S_ISREG(mode):
        what = "a folder" if stat.S_ISDIR(mode) else "not a regular file"
        raise OSError(0, f"{what}, not a case file")
    with path.open("rb") as stream:
        return stream.read(MAX_CASE_BYTES + 1)  # the caller refuses a file past the cap


def _too_deep(text: str, label: str, via: tuple[str, ...] = ()) -> CaseError:
    """The nesting is reported at the first line where it passes :data:`MAX_NESTING`."""
    depth, where = 0, 1
    for number, line in enumerate(text.splitlines(), start=1):
        for char in line:
            depth += (char in "[{") - (char in "]}")
            if depth > MAX_NESTING:
                where = number
                break
        else:
            continue
        break
    return CaseError(
        [
            Problem(
                f"arrays or inline tables nested more than {MAX_NESTING} levels deep",
                file=label,
                line=where,
                hint="a case file needs two or three levels",
                via=via,
            )
        ]
    )


def _depth(node: Any) -> int:
    """Nesting depth of a parsed value (iterative: a deep document must not recurse here)."""
    deepest, stack = 0, [(node, 0)]
    while stack:
        value, depth = stack.pop()
        deepest = max(deepest, depth)
        if depth > MAX_NESTING + 1:
            return depth
        if isinstance(value, dict):
            stack.extend((v, depth + 1) for v in value.values())
        elif isinstance(value, list):
            stack.extend((v, depth + 1) for v in value)
    return deepest


def parse_layer(
    text: str, label: str, path: Path | None = None, via: tuple[str, ...] = ()
) -> Layer:
    """Parse one file's text into a :class:`Layer` (a TOML syntax error is a CaseError)."""
    try:
        document = tomllib.loads(text)
    except RecursionError:  # tomllib recurses once per level of nesting
        raise _too_deep(text, label, via) from None
    except tomllib.TOMLDecodeError as exc:
        message = str(exc)
        match = _TOML_POSITION.search(message)
        line = int(match.group(1)) if match else None
        message = _TOML_POSITION.sub("", message).strip()
        raise CaseError(
            [
                Problem(
                    f"TOML syntax error: {message}",
                    file=label,
                    line=line,
                    hint="see https://toml.io for the syntax",
                    via=via,
                )
            ]
        ) from None
    # tables count too: [a.b.c] is three levels; the key paths, pydantic and the merge recurse
    if _depth(document) > MAX_NESTING + 2:
        raise _too_deep(text, label, via)
    locator = LineLocator(text)
    origins: dict[KeyPath, Origin] = {}
    for key_path in key_paths(document):
        origins[key_path] = Origin(label, locator.line(key_path), via)
    extends = document.pop("extends", None)
    return Layer(label, path, document, origins, extends, via)


def key_paths(node: Any, prefix: KeyPath = ()) -> Iterator[KeyPath]:
    """Every key path of tables, array-of-table elements and values in ``node``."""
    if isinstance(node, dict):
        for key, value in node.items():
            child = (*prefix, key)
            yield child
            yield from key_paths(value, child)
    elif isinstance(node, list) and node and all(isinstance(item, dict) for item in node):
        for index, item in enumerate(node):
            child = (*prefix, index)
            yield child
            yield from key_paths(item, child)


def read_chain(top: Layer) -> list[Layer]:
    """``top`` and the layers it extends, the named file first, the root base last.

    Raises
    ------
    CaseError
        For a cycle, a missing base, a directory, a non-TOML or unreadable base, a base that is
        not a case file (no ``schema``) or one of another schema; each names the whole chain.
    """
    layers = [top]
    seen: list[Path] = [_resolved(top.path)] if top.path is not None else []
    while layers[-1].extends is not None:
        derived = layers[-1]
        chain = [layer.label for layer in layers]
        via = (derived.label, *derived.via)

        target = derived.extends
        if not isinstance(target, str) or not target.strip():
            raise _refused(
                derived,
                f"expected the path of a base case file, got {target!r}",
                'write extends = "base.toml", relative to this file',
                chain,
            )
        if any(ord(char) < 32 or ord(char) == 127 for char in target):
            # NUL: the OS refuses the path (ValueError); others would be printed to a terminal
            raise _refused(
                derived,
                f"the path {target!r} has a control character",
                'write extends = "base.toml", relative to this file',
                chain,
            )
        base_dir = derived.path.parent if derived.path is not None else Path()
        base_path = base_dir / target
        label_dir = os.path.dirname(derived.label)
        label = os.path.normpath(os.path.join(label_dir, target)) if label_dir else target
        resolved = _resolved(base_path)
        try:
            kind = _file_kind(base_path)
        except OSError as exc:  # a name too long, no permission
            raise _refused(
                derived,
                f"base case {target!r} cannot be read: {exc.strerror}",
                "check the path",
                [*chain, label],
            ) from None
        if resolved in seen:
            where = seen.index(resolved)
            cycle = [*chain, layers[where].label]
            if where == len(layers) - 1:
                raise _refused(
                    derived,
                    "a case cannot extend itself",
                    "remove extends, or name another file",
                    cycle,
                )
            raise _refused(
                derived,
                f"extends {target!r} makes a cycle",
                "a case cannot extend itself through other files",
                cycle,
            )
        if kind == "missing":
            raise _refused(
                derived,
                f"base case {target!r} not found",
                f"the path is relative to {derived.label}'s folder",
                [*chain, label],
            )
        if kind != "file":
            raise _refused(
                derived,
                f"base case {target!r} is {kind}, not a case file",
                "name a .toml case file",
                [*chain, label],
            )
        text = read_text(base_path, label, via)
        layer = parse_layer(text, label, base_path, via)
        problem = schema_problem(layer.document.get("schema"))
        if problem is not None:
            message, hint = problem
            schema_line = layer.origins.get(("schema",), Origin(label, 1)).line or 1
            raise CaseError(
                [
                    Problem(
                        f"base case is not a case file of this schema: {message} "
                        f"(chain: {' → '.join([*chain, label])})",
                        file=label,
                        line=schema_line,
                        key="schema",
                        hint=hint,
                        via=via,
                    )
                ]
            )
        layers.append(layer)
        seen.append(resolved)
    return layers


def _file_kind(path: Path) -> str:
    """``"file"``, ``"missing"``, ``"a folder"`` or ``"not a regular file"`` (a device, a pipe:
    reading one may never end). Raises OSError for a path that cannot be looked at."""
    import stat

    try:
        mode = path.stat().st_mode
    except OSError as exc:
        if exc.errno in (errno.ENOENT, errno.ENOTDIR, errno.ELOOP):  # ELOOP: a loop of links
            return "missing"
        raise
    if stat.S_ISDIR(mode):
        return "a folder"
    return "file" if stat.S_ISREG(mode) else "not a regular file"


def _resolved(path: Path) -> Path:
    """``path`` made absolute with its symbolic links followed; a loop of links (which
    ``Path.resolve`` raises on) is left unresolved, and reading the file reports it."""
    try:
        return path.resolve()
    except (OSError, RuntimeError):
        return Path(os.path.abspath(path))


def _refused(derived: Layer, message: str, hint: str, files: list[str]) -> CaseError:
    """A refused ``extends`` of ``derived``, at its line, naming every file of the chain."""
    line = derived.origins.get(("extends",), Origin(derived.label, None)).line
    return CaseError(
        [
            Problem(
                f"{message} (chain: {' → '.join(files)})",
                file=derived.label,
                line=line,
                key="extends",
                hint=hint,
                via=derived.via,
            )
        ]
    )


# --------------------------------------------------------------------------------- merging


def merge(composition: Composition, layer: Layer) -> Composition:
    """``composition`` with ``layer``'s tables merged over it (see the module's rules)."""
    document = copy.deepcopy(composition.document)
    origins = dict(composition.origins)
    own = {k: v for k, v in layer.document.items() if k != "schema"}
    _merge_table(document, own, (), origins, layer.origins)
    return Composition(document, origins, composition.chain)


def _merge_table(
    target: dict[Any, Any],
    source: dict[Any, Any],
    path: KeyPath,
    origins: dict[KeyPath, Origin],
    source_origins: Mapping[KeyPath, Origin],
) -> None:
    if path and "kind" in source:
        # a provider table's kind may be its default; a nested one (a simulation's
        # disturbance, reached by --set simulation.0.disturbance...) is redeclared the same way
        provider = len(path) == 1 and path[0] in PROVIDER_TABLES
        default_kind = PROVIDER_TABLES[str(path[0])][1] if provider else source["kind"]
        if target.get("kind", default_kind) != source["kind"]:
            target.clear()  # redeclare: the old provider's settings must not leak
            _drop(origins, path)
            if path in source_origins:
                origins[path] = source_origins[path]
    for group in ALTERNATIVES.get(path, ()):
        if any(key in source for key in group):
            for other in ALTERNATIVES[path]:
                if other is group:
                    continue
                for key in other:
                    if key in target and key not in source:
                        del target[key]
                        _drop(origins, (*path, key))
    for key, value in source.items():
        child = (*path, key)
        existing = target.get(key)
        if not path and key in NAMED_ARRAYS and _by_name(existing, value):
            _merge_named(target, str(key), value, origins, source_origins)
        elif isinstance(value, dict) and isinstance(existing, dict):
            _merge_table(existing, value, child, origins, source_origins)
        elif (
            isinstance(value, dict)
            and value
            and not _indexes(value)
            and isinstance(existing, list)
            and existing
            and all(isinstance(item, dict) for item in existing)
        ):
            # simulation.-1.duration or simulation.x.duration: not an index of the array
            # (it would replace the whole array of tables by a table)
            wrong = next(k for k in value if not isinstance(k, int))
            raise CaseError(
                [
                    _problem(
                        f"the [[{key}]] entries are modified by index, not {wrong!r}",
                        source_origins.get((*child, wrong)) or source_origins.get(child),
                        child,
                        f"indexes start at 0 and end at {len(existing) - 1}, e.g. "
                        f"{'.'.join(map(str, child))}.0.KEY=...; write [[{key}]] to replace "
                        "every entry",
                    )
                ]
            )
        elif isinstance(key, str) and isinstance(value, dict) and _indexes(value):
            # a modifier into an array of tables: simulation.0.duration
            entries = existing if isinstance(existing, list) else []
            for index, item in value.items():
                if not 0 <= index < len(entries) or not isinstance(entries[index], dict):
                    hint = (
                        f"indexes start at 0 and end at {len(entries) - 1}"
                        if entries
                        else f"the case has no [[{key}]] entries to modify"
                    )
                    raise CaseError(
                        [
                            _problem(
                                f"{'.'.join(map(str, child))} has {len(entries)} entries; "
                                f"there is no entry {index}",
                                source_origins.get((*child, index)),
                                child,
                                hint,
                            )
                        ]
                    )
                _merge_table(entries[index], item, (*child, index), origins, source_origins)
        else:
            target[key] = copy.deepcopy(value)
            _drop(origins, child)
            for sub in (child, *(p for p in source_origins if p[: len(child)] == child)):
                if sub in source_origins:
                    origins[sub] = source_origins[sub]


# ----------------------------------------------------------- named arrays ([[actuator]])


def entry_name(entry: Any) -> Any:
    """The name of an ``[[actuator]]`` entry: its ``name``, else its ``kind`` (else ``None``)."""
    if not isinstance(entry, dict):
        return None
    return entry.get("name", entry.get("kind"))


def _names(entries: list[Any]) -> str:
    return ", ".join(str(entry_name(e)) for e in entries)


def _entries(value: Any) -> list[Any]:
    return value if isinstance(value, list) else [value]


def _addressing(existing: Any, value: Any) -> bool:
    """``value`` addresses entries of ``existing`` by name or index (``--set actuator.flap.KEY``
    or ``actuator.0.KEY``): a table of tables whose keys are all indexes or entry names."""
    if not isinstance(value, dict) or not value or existing is None:
        return False
    names = {entry_name(e) for e in _entries(existing)}
    return all(isinstance(v, dict) and (isinstance(k, int) or k in names) for k, v in value.items())


def _by_name(existing: Any, value: Any) -> bool:
    """Whether a named array's value merges entry by entry: an array on either side, or a
    value addressing entries by name or index. Two single tables merge as any table does."""
    return isinstance(existing, list) or isinstance(value, list) or _addressing(existing, value)


def _merge_named(
    target: dict[Any, Any],
    key: str,
    value: Any,
    origins: dict[KeyPath, Origin],
    source_origins: Mapping[KeyPath, Origin],
) -> None:
    """Merge ``value`` (a table, an array of tables, or entries addressed by name or index)
    into ``target[key]``, an array of named tables (``[[actuator]]``), entry by entry.

    A base's single table is its one-element array. Each derived entry merges into the base's
    entry of the same name (``name``, default the kind; a different kind under the same name
    is redeclared), and an entry of a new name is appended: so a derived file adds an actuator
    by writing it alone, and changes one by naming it. The result is an array (a single table
    over a single table merges as any table and stays one, see :func:`_merge_table`).
    """
    existing = target.get(key)
    entries: list[Any] = [] if existing is None else list(_entries(existing))
    if isinstance(existing, dict):  # the base's single table is entry 0 from now on
        for path in [p for p in origins if p[:1] == (key,) and len(p) > 1]:
            origins[(key, 0, *path[1:])] = origins.pop(path)
    target[key] = entries
    sources: list[tuple[Any, Any]]  # (entry, the source's key of it)
    if _addressing(existing, value):
        sources = list(value.items())
    elif isinstance(value, list):
        sources = list(enumerate(value))
    else:
        sources = [(None, value)]
    added: set[int] = set()
    for source_key, entry in sources:
        written = (key,) if source_key is None else (key, source_key)
        origin = source_origins.get(written) or source_origins.get((key,))
        if isinstance(source_key, int) and _addressing(existing, value):
            index = source_key
            if not 0 <= index < len(entries):
                raise CaseError(
                    [
                        _problem(
                            f"{key} has {len(entries)} entries; there is no entry {index}",
                            origin,
                            written,
                            f"indexes start at 0 and end at {len(entries) - 1}, or name the "
                            f"entry: {_names(entries)}",
                        )
                    ]
                )
        elif isinstance(source_key, str):  # addressed by name
            index = [entry_name(e) for e in entries].index(source_key)
        else:
            name = entry_name(entry)
            if name is None and entries and isinstance(entry, dict):
                raise CaseError(
                    [
                        _problem(
                            f"an [[{key}]] entry over the base's needs a name or a kind",
                            origin,
                            written,
                            f"the base's entries are {_names(entries)}"
                            f": write name = ... (or kind = ...) to say which one it changes, "
                            f"or --set {key}.NAME.KEY=...",
                        )
                    ]
                )
            # the base's entry of that name; two entries of one file with the same name are
            # both kept, for the loader to report the duplicate
            names = [entry_name(e) if i not in added else None for i, e in enumerate(entries)]
            index = names.index(name) if name is not None and name in names else len(entries)
            if index == len(entries):
                added.add(index)
        # the entry's origins, from where the source wrote them to where it lands
        moved = {
            (key, index, *p[len(written) :]): o
            for p, o in source_origins.items()
            if p[: len(written)] == written and (len(written) > 1 or p != (key,))
        }
        moved.setdefault((key, index), origin or Origin(COMMAND_LINE, None))
        if index < len(entries) and isinstance(entries[index], dict) and isinstance(entry, dict):
            _merge_table(entries[index], entry, (key, index), origins, moved)
        else:
            if index == len(entries):
                entries.append(None)
            entries[index] = copy.deepcopy(entry)
            _drop(origins, (key, index))
            origins.update(moved)


def _indexes(value: dict[Any, Any]) -> bool:
    return bool(value) and all(isinstance(k, int) for k in value)


def _drop(origins: dict[KeyPath, Origin], path: KeyPath) -> None:
    for key in [p for p in origins if p[: len(path)] == path]:
        del origins[key]


def _problem(message: str, origin: Origin | None, path: KeyPath, hint: str) -> Problem:
    origin = origin or Origin(COMMAND_LINE, None)
    return Problem(
        message,
        file=None if origin.option else origin.file,
        line=origin.line,
        key=".".join(map(str, path)),
        hint=hint,
        via=origin.via,
        option=origin.option,
    )


def modifier_layer(modifiers: Sequence[Modifier]) -> Layer:
    """The modifiers as one layer (applied in order: a later one wins)."""
    document: dict[Any, Any] = {}
    origins: dict[KeyPath, Origin] = {}
    for modifier in modifiers:
        path = modifier.path
        origin = Origin(COMMAND_LINE, None, option=modifier.origin)
        node = document
        for depth, part in enumerate(path[:-1]):
            nxt = node.get(part)
            if not isinstance(nxt, dict):
                nxt = node[part] = {}
            node = nxt
            origins.setdefault(path[: depth + 1], origin)
        node[path[-1]] = copy.deepcopy(modifier.value)
        for key in [p for p in origins if p[: len(path)] == path]:
            del origins[key]
        origins[path] = origin
        for sub in key_paths(modifier.value):
            origins[(*path, *sub)] = origin
    return Layer(COMMAND_LINE, None, document, origins)


def compose_layers(
    layers: Sequence[Layer],
    modifiers: Sequence[Modifier] = (),
    transforms: Sequence[Transform] = (),
) -> Composition:
    """Merge ``layers`` (the named file first, the root base last) and then ``modifiers``.

    ``schema`` is taken from the named file alone (each file declares its own).
    """
    root = layers[-1]
    own = {k: v for k, v in root.document.items() if k != "schema"}
    composition = Composition(
        copy.deepcopy(own),
        {p: o for p, o in root.origins.items() if p[:1] != ("schema",)},
        tuple(layer.label for layer in layers),
    )
    for layer in reversed(layers[:-1]):
        for transform in transforms:
            composition = transform(composition, layer)
        composition = merge(composition, layer)
    for modifier in modifiers:  # in order: each a layer of its own, a later one wins
        composition = merge(composition, modifier_layer([modifier]))
    top = layers[0]
    if "schema" in top.document:
        document = {"schema": top.document["schema"], **composition.document}
        origins = dict(composition.origins)
        if ("schema",) in top.origins:
            origins[("schema",)] = top.origins[("schema",)]
        composition = Composition(document, origins, composition.chain)
    return composition


def compose(
    path: str | Path,
    modifiers: Sequence[Modifier] = (),
    transforms: Sequence[Transform] = (),
) -> Composition:
    """Read the case file ``path`` and its ``extends`` chain; merge them, then ``modifiers``.

    Raises
    ------
    CaseError
        If a file of the chain cannot be read or parsed, or the chain is refused
        (see :func:`read_chain`).
    """
    path = Path(path)
    label = str(path)
    top = parse_layer(read_text(path, label), label, path)
    return compose_layers(read_chain(top), modifiers, transforms)


def compose_text(
    text: str,
    label: str = "<case>",
    path: Path | None = None,
    modifiers: Sequence[Modifier] = (),
    transforms: Sequence[Transform] = (),
) -> Composition:
    """:func:`compose` for source text; ``extends`` is relative to ``path``'s folder."""
    top = parse_layer(text, label, path)
    return compose_layers(read_chain(top), modifiers, transforms)
