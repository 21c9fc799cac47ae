"""Where the suite writes files that the user did not name."""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from gpc_verify.core.errors import GpcError, SpecError


def default_output_dir() -> Path:
    """Where commands write files when no path is given: ``$GPC_VERIFY_OUT`` if set, else
    ``$XDG_CACHE_HOME/gpc-verify`` (``~/.cache/gpc-verify``) -- never the current directory,
    which may be a checkout that must stay clean."""
    env = os.environ.get("GPC_VERIFY_OUT")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "gpc-verify"


# --------------------------------------------------------------------------------------------
# files written whole or not at all
# --------------------------------------------------------------------------------------------


class OutputError(GpcError):
    """An output that cannot be produced (unwritable directory, full disk); the command exits 1."""


def check_destination(path: str | Path, option: str, *, force: bool = False) -> Path:
    """Check before any work that ``path`` can be written as a new file (or replaced, with ``force``).

    Refused: a symbolic link (never written through, dangling or not), an existing file without
    ``force``, a directory, an existing path that is not a regular file (``/dev/full``), a
    directory that does not exist or is not writable.

    Raises
    ------
    SpecError
        The path exists (``--force`` replaces a regular file) or is a symbolic link (exit 2).
    OutputError
        The destination cannot be written (exit 1).
    """
    p = Path(path)
    if p.is_symlink():
        raise SpecError(option, f"{p} is a symbolic link; refusing to write through it")
    if p.is_dir():
        raise SpecError(option, f"{p} is a directory; give a file name")
    if p.exists():
        if not p.is_file():
            raise OutputError(f"{option}: {p} is not a regular file (a device or pipe); refusing to replace it")
        if not force:
            raise SpecError(option, f"{p} exists; choose a new file name or pass --force to replace it "
                                    "(nothing is overwritten)")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError(f"{option}: directory {parent} does not exist (nothing was computed)")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{option}: directory {parent} is not writable (nothing was computed)")
    return p


@contextmanager
def atomic_path(path: str | Path, option: str, *, force: bool = False) -> Iterator[Path]:
    """A temporary path in the destination's directory (same suffix) that becomes ``path`` when the
    block ends without an exception; on any exception (``OSError``, ``KeyboardInterrupt``) the
    temporary file is removed and nothing is left at ``path``.

    Without ``force`` the final step is a hard link (fails if ``path`` appeared meanwhile: nothing
    is overwritten); with ``force`` it is a rename over the old regular file. The destination is
    re-checked with :func:`check_destination` first.

    Raises
    ------
    OutputError
        Writing or renaming failed (the message names the option and the reason).
    """
    p = check_destination(path, option, force=force)
    parent = p.parent if str(p.parent) else Path(".")
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".part" + p.suffix, dir=parent)
    except OSError as exc:
        raise OutputError(f"{option}: cannot write in {parent}: {exc.strerror or exc}") from None
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        _fsync(tmp)
        if force:
            os.replace(tmp, p)
        else:
            try:
                os.link(tmp, p)
            except FileExistsError:
                raise SpecError(option, f"{p} appeared while it was computed; nothing is overwritten") from None
            except OSError:        # file systems without hard links: check, then rename
                if p.exists() or p.is_symlink():
                    raise SpecError(option, f"{p} exists; nothing is overwritten") from None
                os.replace(tmp, p)
    except OSError as exc:
        raise OutputError(f"{option}: cannot write {p}: {exc.strerror or exc} (no file was left)") from None
    finally:
        with suppress(OSError):
            tmp.unlink()


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_atomic(path: str | Path, data: str | bytes, option: str, *, force: bool = False) -> Path:
    """Write ``data`` to ``path`` whole or not at all (:func:`atomic_path`); returns the path."""
    with atomic_path(path, option, force=force) as tmp:
        if isinstance(data, str):
            tmp.write_text(data, encoding="utf-8")
        else:
            tmp.write_bytes(data)
    return Path(path)


# --------------------------------------------------------------------------------------------
# the command line's last line of defence
# --------------------------------------------------------------------------------------------


def safe_streams() -> None:
    """Make stdout and stderr unable to fail on a character their encoding lacks
    (``PYTHONIOENCODING=ascii``): such characters are written as escapes instead."""
    for stream in (sys.stdout, sys.stderr):
        reconfigure = getattr(stream, "reconfigure", None)
        if reconfigure is None:
            continue
        enc = (getattr(stream, "encoding", None) or "").lower().replace("-", "")
        if enc not in ("utf8", "utf16", "utf32"):
            with suppress(ValueError, OSError):
                reconfigure(errors="backslashreplace")


def guarded_main(run: Callable[[], int]) -> int:
    """Run a command: an interrupt is exit 130 with one line, an unwritable output (``OSError``,
    :class:`OutputError`) exit 1 with one line; never a traceback for either."""
    try:
        return run()
    except KeyboardInterrupt:
        print("gpc-verify: interrupted (no partial output was kept)", file=sys.stderr)
        return 130
    except OutputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:
        with suppress(OSError):
            sys.stderr.close()
        return 1
    except OSError as exc:
        name = f" ({exc.filename})" if getattr(exc, "filename", None) else ""
        print(f"error: the command could not complete: {exc.strerror or exc}{name}", file=sys.stderr)
        return 1


def check_directory_destination(directory: str | Path, names: tuple[str, ...], option: str) -> Path:
    """Check before any work that ``names`` can be written as new files into ``directory`` (which
    may not exist yet: then its parent must be a writable directory). A name that exists, also as
    a dangling symbolic link, is refused (exit 2); an unwritable place is an :class:`OutputError`."""
    d = Path(directory)
    if d.is_symlink() and not d.is_dir():
        raise SpecError(option, f"{d} is a symbolic link that does not lead to a directory")
    if d.exists() and not d.is_dir():
        raise SpecError(option, f"{d} exists and is not a directory")
    taken = [n for n in names if (d / n).exists() or (d / n).is_symlink()]
    if taken:
        raise SpecError(option, f"{d / taken[0]} exists; choose a new directory (nothing is overwritten)")
    base = d if d.is_dir() else next((p for p in d.parents if p.exists()), Path("."))
    if not base.is_dir() or not os.access(base, os.W_OK | os.X_OK):
        raise OutputError(f"{option}: {base} is not a writable directory (nothing was computed)")
    return d


def write_files_atomic(directory: str | Path, names: tuple[str, ...], write: Callable[[Path], object],
                       option: str) -> list[Path]:
    """``write(tmpdir)`` writes ``names`` into a fresh temporary directory; they are then linked
    into ``directory`` as new names (never over an existing file or through a symbolic link). On
    any failure nothing is left: neither the files linked so far nor a directory created here."""
    d = check_directory_destination(directory, names, option)
    created = not d.exists()
    linked: list[Path] = []
    tmp: Path | None = None
    done = False
    try:
        d.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=".gpc-verify-", dir=d))
        write(tmp)
        for n in names:
            os.link(tmp / n, d / n)
            linked.append(d / n)
        done = True
        return linked
    except BaseException as exc:
        for p in linked:
            with suppress(OSError):
                p.unlink()
        if isinstance(exc, FileExistsError):
            raise SpecError(option, f"{exc.filename or d} appeared while it was computed; nothing is "
                                    "overwritten") from None
        if isinstance(exc, OSError):
            raise OutputError(f"{option}: cannot write into {d}: {exc.strerror or exc} (no file was left)") from None
        raise
    finally:
        if tmp is not None:
            import shutil

            shutil.rmtree(tmp, ignore_errors=True)
        if created and not done:  # the files linked so far are gone: so is the directory
            with suppress(OSError):
                d.rmdir()
