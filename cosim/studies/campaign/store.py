"""A campaign folder as a small database: one writer at a time, rows that prove their origin.

The folder holds runs.csv (one row per run, the format users read), campaign.json (what
defines the campaign) and summary.json. Three mechanisms keep it whole whatever happens to
it (a kill at any byte, a torn or edited file, a second process, a lost campaign.json):

- **One writer.** campaign.lock, held with fcntl.flock for the campaign's whole life. The
  kernel drops the lock when its process dies (even by SIGKILL), so a dead owner never
  blocks a resume and no PID has to be guessed stale; the owner's PID, host and start time
  are written into the file only to say who holds it. A second campaign into the same
  folder is refused in one line while the first one runs.
- **Rows that prove their origin.** The last column, row_crc32, is the CRC-32 of the
  row's other fields and of the campaign's key (a hash of its configuration, runs count
  excepted). A row that is torn, glued to the next one, edited, or written by another
  campaign fails it and is dropped, and its run flown again; a folder whose campaign.json
  is lost is resumed only if its rows prove they are this campaign's. Every text cell is
  written on one line (one_line: an FMU's multi-line log as ' | '), so that a row is one
  line of the file: Python's csv module and pandas read runs.csv whatever ended the
  campaign, and a failed run's row keeps its CRC (a resume never flies it again unless
  --retry-failed).
- **Atomic files.** campaign.json, summary.json and a rewritten runs.csv go to a temporary
  file in the same folder, then os.replace: a reader sees the old file or the new one.
  runs.csv itself is append-only between rewrites, each row flushed as it is flown.
"""

from __future__ import annotations

import csv
import fcntl
import hashlib
import io
import json
import os
import re
import socket
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path

from ...errors import ConfigurationError, EntryCosimError

LOCK_NAME = "campaign.lock"
CRC_COLUMN = "row_crc32"


class CampaignWriteError(EntryCosimError, OSError):
    """runs.csv (or another file of the campaign) could not be written mid-campaign; the
    rows already on disk are kept and --resume completes the campaign."""


def campaign_key(description: dict) -> str:
    """A hash of what defines a campaign's rows (everything but its number of runs, which
    a resume may raise): rows of two campaigns with the same key are interchangeable."""
    d = {k: v for k, v in description.items() if k not in ("runs", "campaign_key")}
    text = json.dumps(d, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def atomic_write_text(path: Path, text: str) -> None:
    """Write path through a temporary file in its folder and os.replace (never half a file;
    the temporary file is removed if the write fails)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "w", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def prepare_out_folder(out_dir: str | Path) -> Path:
    """The output folder, created if missing; a one-line error for a path that cannot be one
    (an existing file, a file among its parents, no permission)."""
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ConfigurationError(f"--out {out}: is a file; give a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigurationError(f"--out {out}: cannot be created ({exc.strerror})") from None
    if not os.access(out, os.W_OK | os.X_OK):
        raise ConfigurationError(f"--out {out}: cannot be written (permission denied)")
    return out


def missing_parents(folder: str | Path) -> list[Path]:
    """The folder and those of its parents that do not exist yet, deepest first (what
    creating it creates, so that a command that fails can remove exactly those)."""
    out, p = [], Path(folder).absolute()
    while not p.exists() and p != p.parent:
        out.append(p)
        p = p.parent
    return out


def remove_empty(folders: list[Path]) -> None:
    """Remove these folders (deepest first) where they are empty."""
    for f in folders:
        try:
            f.rmdir()
        except OSError:
            return


# -- one writer ---------------------------------------------------------------------------------

class CampaignLock:
    """The folder's campaign.lock, held (fcntl.flock, exclusive) from acquire to release."""

    def __init__(self, folder: Path):
        self.path = Path(folder) / LOCK_NAME
        self.fd: int | None = None

    def acquire(self) -> "CampaignLock":
        for _ in range(10):
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                owner = _owner_text(fd)
                os.close(fd)
                raise ConfigurationError(
                    f"--out {self.path.parent}: a campaign is being written there ({owner}); "
                    "wait for it to end, or choose another --out") from None
            except OSError as exc:
                os.close(fd)
                raise ConfigurationError(f"--out {self.path.parent}: cannot lock "
                                         f"{self.path.name} ({exc.strerror})") from None
            # The previous owner may have removed the file between our open and our lock:
            # then we hold a lock on a file nobody else sees; take the one on disk instead.
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if not same:
                os.close(fd)
                continue
            owner = {"pid": os.getpid(), "host": socket.gethostname(),
                     "since": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
            os.ftruncate(fd, 0)
            os.write(fd, (json.dumps(owner) + "\n").encode())
            self.fd = fd
            return self
        raise ConfigurationError(f"--out {self.path.parent}: cannot take {self.path.name}")

    def release(self) -> None:
        if self.fd is None:
            return
        try:
            self.path.unlink(missing_ok=True)  # still ours: we hold the lock
        finally:
            os.close(self.fd)
            self.fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()


def _owner_text(fd: int) -> str:
    try:
        owner = json.loads(os.pread(fd, 4096, 0).decode())
        return f"PID {owner['pid']} on {owner['host']} since {owner['since']}"
    except (ValueError, KeyError, TypeError, OSError):
        return "by another process"


# -- rows ---------------------------------------------------------------------------------------

def _crc(key: str, body: str) -> str:
    value = zlib.crc32((key + "\n" + body).encode())
    return f"{value:08x}"


# what breaks a line for one reader or another: CR, LF (csv, the CRC check's split on b"\n")
# and the other separators of str.splitlines (editors, pandas' python engine)
_BREAKS = re.compile("\r\n|[\r\n\v\f\x1c\x1d\x1e\x85\u2028\u2029]")
_CONTROL = re.compile("[\x00-\x08\x0e-\x1f\x7f]")


def one_line(text: str) -> str:
    """text as one line of a CSV cell: each line break as ' | ', other control characters
    (a NUL from an FMU's log) as a space."""
    return _CONTROL.sub(" ", _BREAKS.sub(" | ", text))


def format_row(row: dict, columns: list[str], key: str) -> str:
    """The CSV line of row (columns: without the CRC column), ending in CRLF as csv writes;
    every text cell on one line (one_line), so that the row is one line of the file whatever
    an FMU's log put in it, and its CRC holds when it is read back."""
    buf = io.StringIO()
    cells = []
    for c in columns:
        v = row.get(c)
        cells.append("" if v is None else one_line(v) if isinstance(v, str) else v)
    csv.writer(buf, lineterminator="").writerow(cells)
    body = buf.getvalue()
    return f"{body},{_crc(key, body)}\r\n"


def write_all(fh, text: str) -> None:
    """Write text to an unbuffered binary file, all of it (a raw write may be partial)."""
    data = memoryview(text.encode("utf-8"))
    while data:
        data = data[fh.write(data):]


def header(columns: list[str]) -> str:
    return ",".join(list(columns) + [CRC_COLUMN]) + "\r\n"


@dataclass
class Found:
    """What a pass over a runs.csv found besides its rows: how many lines were damaged
    (torn, glued, edited or another campaign's), how many complete lines it has, whether
    it has to be rewritten before appending, whether it exists."""

    damaged: int = 0
    complete_lines: int = 0
    rewrite: bool = False
    exists: bool = False


@dataclass
class OnDisk(Found):
    """What a runs.csv holds, all in memory: its rows that prove to be this campaign's
    (dicts of strings, with their line), and what Found says (for a small file; a campaign
    reads its file with iter_rows, one line at a time)."""

    rows: list[dict] = field(default_factory=list)
    lines: list[bytes] = field(default_factory=list)


def iter_rows(path: Path, columns: list[str], key: str, found: Found):
    """(position, row, line) of each row of path that proves to be this campaign's, one line
    at a time: position counts the complete lines after the header (damaged ones too), row
    is a dict of strings, line ends in CRLF. Fills found as it goes (rewrite once it has
    been read to the end). Refuses (ConfigurationError) a file whose header is not this
    campaign's columns: it is another file, not a damaged one."""
    path = Path(path)
    if not path.exists():
        return
    if path.is_dir():
        raise ConfigurationError(f"{path}: is a folder, not a campaign's runs.csv")
    found.exists = True
    head = header(columns).rstrip("\r\n").encode()
    n = len(columns)
    with open(path, "rb") as fh:
        first = fh.readline()
        if not first.endswith(b"\n"):  # no complete line: empty, or a header torn while written
            if first and not head.startswith(first.rstrip(b"\r")):
                raise ConfigurationError(f"{path}: is not a runs.csv of this campaign (its "
                                         "first line is not the campaign's columns); use "
                                         "another --out")
            found.rewrite = True
            return
        if first[:-1].rstrip(b"\r") != head:
            raise ConfigurationError(f"{path}: its columns do not match this campaign's"
                                     f"{_column_difference(first[:-1], columns)}; use another "
                                     "--out folder (a runs.csv of another version or campaign "
                                     "is not continued)")
        for raw in fh:
            if not raw.endswith(b"\n"):  # after the last newline: torn
                found.damaged += 1
                break
            body = raw[:-1].rstrip(b"\r")
            pos = found.complete_lines
            found.complete_lines += 1
            row = _parse(body, columns, n, key)
            if row is None:
                found.damaged += 1
            else:
                yield pos, row, body + b"\r\n"
    found.rewrite = found.damaged > 0


def read_rows(path: Path, columns: list[str], key: str) -> OnDisk:
    """The rows of path, all in memory (see OnDisk, iter_rows)."""
    out = OnDisk()
    for _pos, row, line in iter_rows(path, columns, key, out):
        out.rows.append(row)
        out.lines.append(line)
    return out


def _column_difference(line: bytes, columns: list[str]) -> str:
    """' (missing: a, b; not expected: c)' of a header line against the columns, or ''."""
    try:
        have = next(csv.reader([line.rstrip(b"\r").decode("utf-8")]))
    except (UnicodeDecodeError, csv.Error, StopIteration):
        return ""
    want = list(columns) + [CRC_COLUMN]
    missing = [c for c in want if c not in have]
    extra = [c for c in have if c not in want]
    parts = ([f"missing: {', '.join(missing)}"] if missing else []) + (
        [f"not expected: {', '.join(extra)}"] if extra else [])
    return f" ({'; '.join(parts)})" if parts else " (same columns in another order)"


def _parse(raw: bytes, columns: list[str], n: int, key: str) -> dict | None:
    body, sep, crc = raw.rpartition(b",")
    try:
        text = body.decode("utf-8")
        if not sep or crc.decode("ascii") != _crc(key, text):
            return None
        fields = next(csv.reader([text]))
    except (UnicodeDecodeError, csv.Error, StopIteration):
        return None
    if len(fields) != n or not fields[0].isdigit():
        return None
    return dict(zip(columns, fields))


def rewrite_keeping(path: Path, columns: list[str], key: str, positions) -> None:
    """runs.csv as its header and the lines at these positions (iter_rows', increasing),
    atomically, streamed: the file is read again line by line, never held whole."""
    path = Path(path)
    keep = iter(positions)
    want = next(keep, None)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as out:
            out.write(header(columns).encode())
            for pos, _row, line in iter_rows(path, columns, key, Found()):
                if want is not None and pos == want:
                    out.write(line)
                    want = next(keep, None)
            out.flush()
            os.fsync(out.fileno())
        if want is not None:
            raise ValueError(f"{path}: no row at line position {want} to keep")
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
