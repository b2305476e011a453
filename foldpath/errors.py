"""One exception family. The CLI prints ``str(error)`` in one line and exits 2."""

from __future__ import annotations


class FoldpathError(Exception):
    """Base of every error a user can act on; ``where`` names the file (or ID) concerned."""

    def __init__(self, message: str, where: str | None = None):
        self.message = message
        self.where = where
        super().__init__(f"{where}: {message}" if where else message)


class StructureError(FoldpathError):
    """A structure file that cannot be read or holds no usable chain."""


class SelectionError(FoldpathError):
    """A chain, model, residue range or region that does not exist or does not fit."""


class FetchError(FoldpathError):
    """An ID that cannot be found locally nor downloaded."""


class ParameterError(FoldpathError):
    """A parameter out of range or a results folder made with other parameters."""


class RunError(FoldpathError):
    """A run that could not be completed although its input is good (its worker processes kept
    dying); the CLI exits 1, not 2."""
