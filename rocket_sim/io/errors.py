"""The one error type of bad input files: it names the file, the key or line, and the problem; and the
YAML reader every YAML input goes through, so all report unreadable and malformed files alike."""
from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import yaml


class InputError(ValueError):
    """Bad input. ``str(err)`` is a one-line message: 'FILE: KEY: PROBLEM'."""

    def __init__(self, path, where, problem):
        # One line, whatever a library's message held (a YAML parser's spans several).
        problem = " ".join(str(problem).split())
        self.path, self.where, self.problem = str(path), where, problem
        super().__init__(f"{self.path}: {where}: {problem}" if where else f"{self.path}: {problem}")


class InputWarning(UserWarning):
    """Input taken, but not as written (a profile held down to the ground, thrust samples clipped):
    'FILE: KEY: WHAT WAS DONE'. The command line prints it on stderr as one line."""


def route_input_warnings(emit: Callable[[str], None]) -> None:
    """Show every InputWarning as ``emit(message)`` (one stderr line, a node's WARN), other warnings as
    Python shows them."""
    import warnings
    shown = warnings.showwarning

    def show(message, category, filename, lineno, file=None, line=None):
        if issubclass(category, InputWarning):
            emit(str(message))
        else:
            shown(message, category, filename, lineno, file, line)
    warnings.showwarning = show


def warn(path: str | Path, where: str, what: str) -> None:
    import warnings
    warnings.warn(InputWarning(f"{path}: {where}: {what}" if where else f"{path}: {what}"), stacklevel=3)


MAX_INPUT_BYTES = 200 * 1024 * 1024
"""The largest input file read (flight logs of hours at kHz rates are tens of MB)."""
MAX_YAML_NODES = 1_000_000
"""Scalars a YAML document may expand to: a rocket description has hundreds; an alias bomb billions."""


def check_input_file(path: str | Path, what: str, max_bytes: int = MAX_INPUT_BYTES) -> Path:
    """InputError unless ``path`` is a regular, readable file of at most ``max_bytes`` (a device such
    as /dev/zero or a named pipe would be read forever)."""
    import stat
    path = Path(path)
    try:
        info = path.stat()  # the OS's own reason (no such file, a symlink loop, permission) when it fails
    except OSError as exc:
        raise InputError(path, "", f"cannot read {what} ({exc.strerror})") from None
    if not stat.S_ISREG(info.st_mode):
        kind = "a directory" if stat.S_ISDIR(info.st_mode) else "not a regular file"
        raise InputError(path, "", f"cannot read {what} ({kind})")
    size = info.st_size
    if size > max_bytes:
        raise InputError(path, "", f"{what} is {size / 2**20:.0f} MiB, more than the {max_bytes / 2**20:.0f} MiB "
                                   f"a {what} may have")
    return path


def read_input(path: str | Path, what: str, errors: str = "strict", max_bytes: int = MAX_INPUT_BYTES) -> str:
    """The text of input file ``path`` (UTF-8), checked by check_input_file; ``errors="replace"`` for
    logs whose comments may hold other encodings."""
    path = check_input_file(path, what, max_bytes)
    try:
        return path.read_bytes().decode("utf-8", errors=errors)
    except OSError as exc:
        raise InputError(path, "", f"cannot read {what} ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise InputError(path, f"byte {exc.start}", f"{what} is not UTF-8 text") from None


def csv_columns(path: str | Path, text: str, what: str) -> dict[str, list[str]]:
    """The columns (header name -> list of the text of its cells) of a CSV input with a header line;
    blank lines and '#' comments skipped. InputError for no header or a row of the wrong length."""
    import csv
    rows = list(csv.reader(line for line in text.splitlines() if line.strip() and not line.startswith("#")))
    if not rows:
        raise InputError(path, "", f"empty {what}")
    header = [h.strip() for h in rows[0]]
    columns = {name: [] for name in header}
    for number, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise InputError(path, f"row {number}", f"has {len(row)} fields, the header has {len(header)}")
        for name, value in zip(header, row):
            columns[name].append(value)
    return columns


class _Loader(yaml.SafeLoader):
    """YAML as people write it: duplicate keys refused (the second one would silently win), every
    number of the YAML 1.2 core schema a number (``1.0e308``, ``368e-2``; PyYAML's YAML 1.1 reads them
    as strings)."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=True)
            if key in seen:
                raise yaml.constructor.ConstructorError(None, None, f"duplicate key '{key}'", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?$|^[-+]?\.(?:inf|Inf|INF)$|^\.(?:nan|NaN|NAN)$"),
    list("-+0123456789."))


def _expanded_size(data, budget):
    """Scalars ``data`` holds with aliases expanded, counting no further than ``budget``."""
    count, stack = 0, [data]
    while stack and count <= budget:
        item = stack.pop()
        count += 1
        if isinstance(item, dict):
            stack.extend(item.keys())
            stack.extend(item.values())
        elif isinstance(item, list):
            stack.extend(item)
    return count


def parse_yaml(path: str | Path, text: str) -> object:
    """The YAML document ``text`` read from ``path``; InputError naming the line if it is malformed."""
    try:
        data = yaml.load(text, Loader=_Loader)  # noqa: S506 (a SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark else ""
        raise InputError(path, where, f"malformed YAML ({getattr(exc, 'problem', None) or exc})") from None
    if _expanded_size(data, MAX_YAML_NODES) > MAX_YAML_NODES:
        raise InputError(path, "", f"the YAML expands to more than {MAX_YAML_NODES:,} values (aliases nested "
                                   "too deep)")
    return data


def read_yaml(path: str | Path, what: str) -> object:
    """The YAML document in file ``path``, a ``what`` (for the message if it cannot be read)."""
    return parse_yaml(path, read_input(path, what))
