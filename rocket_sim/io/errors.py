"""The one error type of bad input files: it names the file, the key or line, and the problem."""


class InputError(ValueError):
    """Bad input. ``str(err)`` is a one-line message: 'FILE: KEY: PROBLEM'."""

    def __init__(self, path, where, problem):
        self.path, self.where, self.problem = str(path), where, problem
        super().__init__(f"{self.path}: {where}: {problem}" if where else f"{self.path}: {problem}")
