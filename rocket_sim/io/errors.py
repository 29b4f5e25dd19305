"""The one error type of bad input files: it names the file, the key or line, and the problem; and the
YAML reader every YAML input goes through, so all report unreadable and malformed files alike."""
from pathlib import Path

import yaml


class InputError(ValueError):
    """Bad input. ``str(err)`` is a one-line message: 'FILE: KEY: PROBLEM'."""

    def __init__(self, path, where, problem):
        self.path, self.where, self.problem = str(path), where, problem
        super().__init__(f"{self.path}: {where}: {problem}" if where else f"{self.path}: {problem}")


def parse_yaml(path, text):
    """The YAML document ``text`` read from ``path``; InputError naming the line if it is malformed."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark else ""
        raise InputError(path, where, f"malformed YAML ({getattr(exc, 'problem', None) or exc})") from None


def read_yaml(path, what):
    """The YAML document in file ``path``, a ``what`` (for the message if it cannot be read)."""
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise InputError(path, "", f"cannot read {what} ({exc.strerror})") from None
    return parse_yaml(path, text)
