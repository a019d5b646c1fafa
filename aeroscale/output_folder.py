"""Output folders that never lose a user's file: a manifest, a lock and staged, atomic writes.

- **Manifest** (``.aeroscale-manifest.json``): the names of the files a run wrote. A re-run
  replaces and removes only files listed there; anything else in the folder (a user's
  ``notes.txt``) is left alone, and a run refuses to overwrite a file it did not write. A
  folder without a manifest is replaced only when it is empty: a stray marker file proves
  nothing.
- **Lock** (``.NAME.aeroscale-lock`` beside the folder): held for the whole run with
  ``fcntl.flock``, so a second run into the same folder fails at once, naming the first (pid,
  host, start time). The kernel drops the lock when its process dies, so a lock file left by
  a killed run never blocks the next one.
- **Staging**: outputs are written into ``.NAME.HOST-PID.RANDOM.partial`` beside the folder
  and moved in by ``os.replace`` (a fresh folder in one rename). A failed or terminated run
  removes its own staging folder; the next run into the same folder removes any left by
  processes that are no longer alive.
"""

from __future__ import annotations

import contextlib
import datetime
import json
import os
import shutil
import socket
import stat
import tempfile
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path
from typing import Any

from aeroscale.errors import UsageError

MANIFEST = ".aeroscale-manifest.json"
MANIFEST_FORMAT = "aeroscale-output/1"
LOCK_SUFFIX = ".aeroscale-lock"
PARTIAL_SUFFIX = ".partial"

#: The file name of a folder's page (``aeroscale report FOLDER``, ``aeroscale run --report``).
REPORT = "report.html"
#: What a page of ``aeroscale report`` carries in its head (report/templates/base.html.j2).
GENERATOR = b'<meta name="generator" content="aeroscale '


def is_report_page(path: Path) -> bool:
    """A page an ``aeroscale report`` wrote (its generator marker in the first kilobytes);
    never a pipe or a device, which are not opened (a pipe's open would wait for a writer)."""
    try:
        if not stat.S_ISREG(path.stat().st_mode):
            return False
        with path.open("rb") as stream:
            return GENERATOR in stream.read(4096)
    except OSError:
        return False


def is_folder_report(path: Path) -> bool:
    """A folder's own ``report.html`` written by ``aeroscale report FOLDER``: a later
    ``aeroscale run --report`` into that folder replaces it although no manifest lists it."""
    return path.name == REPORT and is_report_page(path)


def real_folder(folder: Path) -> Path:
    """The folder itself when ``folder`` is a symbolic link to one: the staging folder and the
    lock go beside the real folder, so the final renames stay within one file system."""
    return folder.resolve() if folder.is_symlink() else folder


def lock_path(folder: Path) -> Path:
    return folder.with_name(f".{folder.name}{LOCK_SUFFIX}")


def read_manifest(folder: Path) -> list[str] | None:
    """The files an earlier run wrote into ``folder``, or ``None`` without a valid manifest
    (:func:`manifest_problem` says why)."""
    try:
        return _manifest_files(folder)
    except _NoManifest:
        return None


def manifest_problem(folder: Path) -> str | None:
    """Why ``folder`` has no valid manifest (``None`` if it has one). The manifest is read as
    an untrusted folder file (:mod:`aeroscale.folder_files`: size, depth, schema)."""
    try:
        _manifest_files(folder)
    except _NoManifest as exc:
        return str(exc)
    return None


class _NoManifest(Exception):
    pass


def _manifest_files(folder: Path) -> list[str]:
    from aeroscale.folder_files import (
        MANIFEST_SCHEMA,
        MAX_SMALL_BYTES,
        FolderFileError,
        read_folder_json,
    )

    path = Path(folder) / MANIFEST
    if not path.exists() and not path.is_symlink():
        raise _NoManifest(f"it has no {MANIFEST}")
    try:
        data = read_folder_json(path, MANIFEST_SCHEMA, MAX_SMALL_BYTES)
    except FolderFileError as exc:
        raise _NoManifest(f"its {MANIFEST} is damaged: {exc.detail}") from None
    if data["format"] != MANIFEST_FORMAT:
        raise _NoManifest(f"its {MANIFEST} is of another format ({data['format']!r})")
    files = data["files"]
    if not all(_plain_name(f) for f in files):
        raise _NoManifest(f"its {MANIFEST} names a file outside the folder")
    return list(files)


def _plain_name(name: Any) -> bool:
    """A manifest may only name files directly inside the folder (no '..', no '/')."""
    return (
        isinstance(name, str)
        and name not in ("", ".", "..")
        and "/" not in name
        and "\\" not in name
    )


def check_output_folder(folder: Path) -> None:
    """Refuse an output path aeroscale may not write into.

    Raises
    ------
    UsageError
        If ``folder`` is a file, sits inside a file, or is an existing non-empty folder with no
        manifest of an earlier run.
    """
    folder = Path(folder)
    if not folder.name or folder.name in (".", ".."):
        raise UsageError(f"{folder}: name the output folder itself (e.g. -o runs/my-case)")
    try:
        _check_output_path(folder)
    except OSError as exc:  # a name too long for the file system, no permission
        raise UsageError(
            f"{folder}: cannot be an output folder: {exc.strerror or exc}; choose another -o"
        ) from None
    except ValueError:  # a NUL byte (only a program can pass one; a shell cannot)
        raise UsageError(f"{folder!r}: a path cannot hold a NUL byte; choose another -o") from None


def _check_output_path(folder: Path) -> None:
    for parent in folder.parents:
        if parent.exists() and not parent.is_dir():
            raise UsageError(f"{parent}: is a file, so {folder} cannot be created")
    if folder.is_symlink() and not folder.exists():
        raise UsageError(f"{folder}: is a symbolic link to nothing; choose another -o")
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"{folder}: exists and is not a folder; choose another -o")
    why = manifest_problem(folder) if folder.is_dir() else None
    if why is not None and _listing(folder):
        raise UsageError(
            f"{folder}: exists and is not an aeroscale output folder ({why}), so nothing in "
            "it is replaced (choose another -o, or empty it)"
        )


def check_output_file(
    target: Path,
    option: str,
    command: str,
    *,
    inputs: Iterable[Path] = (),
    force: bool = False,
    ours: Callable[[Path], bool] | None = None,
    home: Path | None = None,
) -> None:
    """Refuse a named output file (``report -o``, ``scale -o``) that would replace data.

    The one guard of every command that writes a file by name:

    - an **input** of the command (``inputs``, compared as files, so a symbolic or hard link
      to one is the same file) or an output folder's manifest is never replaced, not even
      with ``--force``: the command reads it, and the folder would no longer be one;
    - a file a manifest lists (``results.json`` of a run folder, a study's ``study.csv``) is
      refused unless ``--force``, as is any other existing file that ``ours`` does not
      recognise as written by this command (``ours=None``: none is). The one exception is a
      file ``ours`` recognises in ``home``, the folder the command writes about (a run's
      ``report.html``, written by ``run --report``, replaced by ``report``).

    Raises
    ------
    UsageError
        Naming ``option`` and the reason, with the hint ``--force`` where it would help.
    """
    target = Path(target)
    shown = f"{option} {target}" if option.startswith("-") else str(target)
    if target.is_dir():
        raise UsageError(f"{shown}: is a folder; name the file to write")
    if not target.exists():
        if target.is_symlink():
            raise UsageError(f"{shown}: is a symbolic link to nothing; name a new file")
        return
    for source in inputs:
        if _same_file(target, Path(source)):
            alias = "" if str(source) == str(target) else f"{source}, "
            raise UsageError(
                f"{shown}: is {alias}an input of 'aeroscale {command}'; name a new file "
                "(--force does not replace an input)"
            )
    if target.name == MANIFEST:
        raise UsageError(
            f"{shown}: is the manifest of the output folder {target.parent}; name a new file "
            "(--force does not replace it)"
        )
    if force:
        return
    listed = read_manifest(target.parent) or []
    recognised = ours is not None and ours(target)
    at_home = home is not None and _same_file(target.parent, Path(home))
    if target.name in listed and not (recognised and at_home):
        raise UsageError(
            f"{shown}: is {target.name} of the aeroscale output folder {target.parent} (its "
            f"{MANIFEST} lists it), so it is not replaced (name a new file, or add --force)"
        )
    if not recognised:
        what = f"'aeroscale {command}'"
        raise UsageError(
            f"{shown}: the file exists and was not written by {what}, so it is not replaced "
            "(name a new file, or add --force to replace it)"
        )


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _listing(folder: Path) -> list[str]:
    try:
        return sorted(p.name for p in folder.iterdir())
    except OSError as exc:
        raise UsageError(f"{folder}: cannot be read: {exc.strerror}") from exc


@contextlib.contextmanager
def output_lock(folder: Path) -> Iterator[None]:
    """Hold the folder's lock for a whole run; clean stale partial folders once it is held.

    Raises
    ------
    UsageError
        At once, if another live run holds the lock (exit code 4).
    """
    import fcntl

    check_output_folder(Path(folder))
    folder = real_folder(Path(folder))
    created = _make_parents(folder.parent)
    path = lock_path(folder)
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            _remove_created(created)
            raise UsageError(f"{folder}: cannot lock the output folder: {exc.strerror}") from exc
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _read_holder(fd)
            os.close(fd)
            raise UsageError(
                f"{folder}: another aeroscale run is writing to it ({holder}); wait for it to "
                "finish or choose another -o"
            ) from None
        try:  # the holder before us may have removed the file as we opened it: retry
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        started = datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds")
        os.ftruncate(fd, 0)
        os.write(fd, f"pid {os.getpid()} on {socket.gethostname()}, started {started}\n".encode())
        remove_stale_partials(folder)
        yield
    finally:
        with contextlib.suppress(OSError):
            os.unlink(path)
        os.close(fd)
        if not folder.exists():
            _remove_created(created)


def _read_holder(fd: int) -> str:
    try:
        text = os.pread(fd, 400, 0).decode("utf-8", "replace").strip()
    except OSError:
        text = ""
    return text or "pid unknown"


def _make_parents(parent: Path) -> list[Path]:
    missing = [p for p in (parent, *parent.parents) if not p.exists()]
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"{parent}: cannot create the output folder: {exc.strerror}") from exc
    return missing  # deepest first


def _remove_created(created: list[Path]) -> None:
    for path in created:
        with contextlib.suppress(OSError):
            path.rmdir()  # only if still empty


def _host() -> str:
    """This machine's short name (no dots: they separate the parts of a staging name)."""
    return socket.gethostname().split(".")[0] or "host"


def _process_alive(host: str, pid: int) -> bool:
    if host != _host():
        return True  # another machine's process: never presume it dead
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_partials(folder: Path) -> list[Path]:
    """Remove staging and trash folders of ``folder`` left by processes no longer alive."""
    removed = []
    prefix = f".{folder.name}."
    try:
        siblings = list(folder.parent.iterdir())
    except OSError:
        return []
    for path in siblings:
        name = path.name
        if not name.startswith(prefix) or not path.is_dir() or path.is_symlink():
            continue
        tag = name[len(prefix) :].split(".", 1)[0]  # HOST-PID of the writer
        host, _, pid = tag.rpartition("-")
        if not (name.endswith(PARTIAL_SUFFIX) or ".old" in name) or not pid.isdigit():
            continue
        if int(pid) != os.getpid() and _process_alive(host, int(pid)):
            continue
        shutil.rmtree(path, ignore_errors=True)
        removed.append(path)
    return removed


def _created_mode(mode: int) -> int:
    """``mode`` less the process's umask: what ``open`` or ``mkdir`` would have given (mkstemp
    and mkdtemp give 0600 and 0700, not what a user expects of an output)."""
    umask = os.umask(0)
    os.umask(umask)
    return mode & ~umask


def write_atomically(path: Path, write: Callable[[Path], object], suffix: str = ".part") -> None:
    """Call ``write(temporary)`` on a hidden sibling of ``path`` and rename it onto ``path``:
    a failed or interrupted write leaves the previous file (or none), never half of one.
    The file gets the mode ``open`` would have given it."""
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.close(handle)
    try:
        write(Path(temporary))
        os.chmod(temporary, _created_mode(0o666))
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def staging_folder(folder: Path) -> Path:
    """A new, private staging folder beside ``folder``, named after this process."""
    tag = f"{_host()}-{os.getpid()}"
    staging = Path(
        tempfile.mkdtemp(prefix=f".{folder.name}.{tag}.", suffix=PARTIAL_SUFFIX, dir=folder.parent)
    )
    staging.chmod(_created_mode(0o777))
    return staging


def install(
    staging: Path,
    folder: Path,
    names: list[str],
    ours: Callable[[Path], bool] | None = None,
) -> None:
    """Move the staged files ``names`` into ``folder``.

    A fresh (or empty) folder is the staging folder renamed into place. Into an earlier run's
    folder, each file is moved in by ``os.replace``; files the earlier manifest lists and this
    run did not write are removed; every other file is left alone. A file the manifest does
    not list is replaced only when ``ours`` recognises it as aeroscale's own (a
    ``report.html`` that ``aeroscale report FOLDER`` wrote, by its generator marker). The
    manifest is written last, so a folder whose manifest lists a file holds that file complete.
    """
    write_manifest(staging, names)
    if not folder.exists() or not _listing(folder):
        with contextlib.suppress(FileNotFoundError):
            folder.rmdir()
        os.replace(staging, folder)
        return
    previous = read_manifest(folder)
    if previous is None:  # checked before the run; the folder changed since
        raise UsageError(f"{folder}: is no longer an aeroscale output folder; nothing replaced")
    clash = [
        n
        for n in names
        if (folder / n).exists() and n not in previous and not (ours and ours(folder / n))
    ]
    if clash:
        raise UsageError(
            f"{folder}: {', '.join(clash)} exists and was not written by aeroscale, so it is "
            "not replaced (move it, or choose another -o)"
        )
    for name in names:
        os.replace(staging / name, folder / name)
    for name in previous:
        if name not in names and name != MANIFEST:
            with contextlib.suppress(FileNotFoundError, IsADirectoryError):
                (folder / name).unlink()
    os.replace(staging / MANIFEST, folder / MANIFEST)
    shutil.rmtree(staging, ignore_errors=True)


def write_manifest(staging: Path, names: list[str]) -> None:
    document = {
        "format": MANIFEST_FORMAT,
        "written_by": f"aeroscale (pid {os.getpid()} on {socket.gethostname()})",
        "written_at": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "files": sorted(names),
    }
    (staging / MANIFEST).write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")
