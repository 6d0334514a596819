"""Whole-or-nothing file output: write beside the target, then rename over it."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import InvalidInputError


def check_output(option: str, path: str | Path, suffixes) -> Path:
    """Refuse an output path with another suffix, in a missing directory, or that is a directory.

    Args:
        option: How the caller names the output in messages (``"--out"``, ``"output"``).
        path: The output file.
        suffixes: Accepted suffixes, lower case (``(".csv", ".sto")``); case is ignored.

    Raises:
        InvalidInputError: naming the option, the path and what to change.
    """
    path = Path(path)
    if path.suffix.lower() not in suffixes:
        raise InvalidInputError(f"{option} {path} must end in {' or '.join(suffixes)}")
    if not path.parent.resolve().is_dir():
        raise InvalidInputError(
            f"{option} {path}: the directory {path.parent} does not exist; create it first"
        )
    if path.is_dir():
        raise InvalidInputError(f"{option} {path} is a directory; give a file name")
    return path


def write_atomic(path: str | Path, content: str | bytes) -> Path:
    """Write `content` to `path` so that the file is either complete or untouched.

    The text goes to a temporary file in the same directory, which is renamed over `path`
    once complete; on any error the temporary file is removed and `path` is left as it was.

    Raises:
        InvalidInputError: The directory of `path` does not exist.
    """
    path = Path(path)
    if not path.parent.resolve().is_dir():
        raise InvalidInputError(f"directory {path.parent} of the output {path.name} does not exist")
    binary = isinstance(content, bytes)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb" if binary else "w", **({} if binary else {"newline": "\n"})) as out:
            out.write(content)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private; give it a normal file's mode
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
