"""Files in and out, decided in one place: what an input path is (a regular file, or what else
it is), reading a TOML document into a one-line ``BadInput`` on any failure, the names a
run may give its outputs, and the atomic write every output goes through.

Every layer above may use it (scenario and campaign files, the gain cache, recordings,
figures), so a new input or output inherits the same checks.
"""

from __future__ import annotations

import errno
import os
import stat
import tomllib
import uuid
from collections.abc import Callable
from pathlib import Path

from moving_slide.errors import BadInput

NAME_MAX = 255  # bytes of one file-name component (ext4, xfs, btrfs, tmpfs, APFS, NTFS)
# the longest suffix a run adds to a scenario name: -<controller>-baseline-seed<2^63>.rrd,
# then the hidden partial name .<file>.<8 hex>.partial around it
LONGEST_SUFFIX = len("-mpc-tuned-baseline-seed9223372036854775807.rrd") + len("..12345678.partial")
MAX_NAME_BYTES = NAME_MAX - LONGEST_SUFFIX


def check_name(field: str, name: str) -> None:
    """A name that becomes part of file names: non-empty, printable, UTF-8, short enough that
    every file a run writes from it fits in one file-name component."""
    if not name or name.strip(".") == "" or any(c in name for c in "/\\\0"):
        raise BadInput(f"{field}: must be a non-empty string without '/' or '\\' (it names the "
                         f"recordings), got {name!r}")
    if not name.isprintable():
        raise BadInput(f"{field}: must hold printable characters only (it names the recordings), "
                         f"got {name!r}")
    try:
        size = len(name.encode("utf-8"))
    except UnicodeEncodeError:
        raise BadInput(f"{field}: must be valid UTF-8 (it names the recordings), got "
                         f"{name!r}") from None
    if size > MAX_NAME_BYTES:
        raise BadInput(f"{field}: {size} bytes, allowed <= {MAX_NAME_BYTES} (a file name holds "
                         f"{NAME_MAX} bytes and the recordings add up to {LONGEST_SUFFIX}), "
                         f"got {name[:40]!r}...")


def check_path_encodable(option: str, path: Path) -> None:
    """BadInput if ``path`` holds bytes that are not UTF-8 (a file name from another locale):
    the recording and the JSON output could not name it, so it is refused before any work."""
    try:
        str(path).encode("utf-8")
    except UnicodeEncodeError:
        raise BadInput(f"{option} {str(path)!r}: not a UTF-8 file name; rename it or use "
                         f"another path") from None


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"),
                       (stat.S_ISDIR, "a folder")):
        if test(mode):
            return name
    return "not a regular file"


def check_input_file(what: str, path: Path) -> Path:
    """``path`` if it is a readable regular file (symlinks followed); else BadInput saying
    what it is: missing, a folder, a FIFO, a device, a socket, a symlink loop, unreadable."""
    check_path_encodable(what, path)
    try:
        mode = os.stat(path).st_mode
    except OSError as error:
        if error.errno == errno.ELOOP:
            raise BadInput(f"{what} {str(path)!r} is a symlink loop") from None
        if error.errno in (errno.ENOENT, errno.ENOTDIR):
            dangling = " (a symlink to a missing file)" if os.path.islink(path) else ""
            raise BadInput(f"{what} {str(path)!r} does not exist{dangling}") from None
        raise BadInput(f"{what} {str(path)!r} cannot be read ({error.strerror})") from None
    if not stat.S_ISREG(mode):
        raise BadInput(f"{what} {str(path)!r} is {_kind(mode)}, expected a .toml file")
    if not os.access(path, os.R_OK):
        raise BadInput(f"{what} {str(path)!r} cannot be read (permission denied)")
    return path


def read_toml(what: str, path: Path) -> dict:
    """The parsed TOML document at ``path``; every failure is one ``BadInput`` line."""
    check_input_file(what, path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise BadInput(f"{what} {str(path)!r} cannot be read ({error.strerror})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise BadInput(f"{path}: not a UTF-8 text file (byte {error.start}: "
                         f"{data[error.start]:#04x})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise BadInput(f"{path}: TOML syntax error: {error}") from None
    except RecursionError:
        raise BadInput(f"{path}: values nested too deeply (a scenario nests at most a few "
                         f"levels)") from None


def write_atomically(path: Path, write: Callable[[Path], object]) -> Path:
    """Call ``write(temporary)`` for a hidden file beside ``path``, then rename it to ``path``:
    ``path`` holds the whole output or nothing. The temporary is removed on any failure of
    ``write``; if only the final rename fails, the OSError names where the whole file is."""
    path = Path(path)
    temporary = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.partial")
    try:
        write(temporary)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    try:
        os.replace(temporary, path)
    except OSError as error:
        raise OSError(error.errno, f"cannot rename the finished {temporary} to {path} "
                      f"({error.strerror}); the whole file is at {temporary}") from None
    return path


def write_text_atomically(path: Path, text: str) -> Path:
    """``text`` written to ``path`` through :func:`write_atomically`."""
    return write_atomically(path, lambda temporary: temporary.write_text(text, encoding="utf-8"))

