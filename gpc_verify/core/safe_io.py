"""Reading input files that may be hostile: regular files only, bounded size, never a device.

Every file the suite reads on a user's behalf (spec files, paper files, certificates, report.json)
is data that reviewers exchange. :func:`read_regular_file` opens it without blocking (a FIFO
cannot stall the command), checks on the open descriptor that it is a regular file (a symlink to
``/dev/zero`` or a directory is refused before a byte is read) and reads at most ``max_bytes``.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from gpc_verify.core.errors import SpecError


def read_regular_file(path: str | Path, field: str, max_bytes: int, what: str = "file") -> bytes:
    """The bytes of a regular file of at most ``max_bytes`` bytes.

    Parameters
    ----------
    path : str or Path
        The file (a symlink is followed, but its target must be a regular file).
    field : str
        The name an error message starts with (``certificate``, ``--from``, ``paper``).
    max_bytes : int
        Files larger than this are refused without being read.
    what : str
        What the file is, for the message (``a certificate is a small JSON file``).

    Raises
    ------
    SpecError
        Missing, unreadable, not a regular file, or too large; the message names ``field``.
    """
    p = Path(path)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(p, flags)
    except FileNotFoundError:
        raise SpecError(field, f"cannot read {p}: no such file") from None
    except IsADirectoryError:
        raise SpecError(field, f"{p} is a directory, not a {what}") from None
    except OSError as exc:
        raise SpecError(field, f"cannot read {p}: {exc.strerror or exc}") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise SpecError(field, f"{p} is a directory, not a {what}")
        if not stat.S_ISREG(st.st_mode):
            raise SpecError(field, f"{p} is not a regular file (a device, pipe or socket); refusing to read it")
        if st.st_size > max_bytes:
            raise SpecError(field, f"{p} has {st.st_size} bytes, more than the limit of {max_bytes} for a {what}")
        chunks: list[bytes] = []
        total = 0
        while total <= max_bytes:
            chunk = os.read(fd, min(1 << 20, max_bytes + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
        if total > max_bytes:   # the file grew while it was read
            raise SpecError(field, f"{p} has more than {max_bytes} bytes, the limit for a {what}")
        return b"".join(chunks)
    except OSError as exc:
        raise SpecError(field, f"cannot read {p}: {exc.strerror or exc}") from None
    finally:
        os.close(fd)


def read_text(path: str | Path, field: str, max_bytes: int, what: str = "file") -> str:
    """:func:`read_regular_file`, decoded as UTF-8 (a ``SpecError`` naming the byte otherwise)."""
    data = read_regular_file(path, field, max_bytes, what)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SpecError(field, f"{path} is not UTF-8 text (byte {exc.start}: {data[exc.start:exc.start + 1]!r})"
                        ) from None
