"""Errors of the bag I/O: every failure reaches the caller as a ``BagError`` naming the path."""
from __future__ import annotations

from pathlib import Path


class BagError(Exception):
    """Base class; ``path`` is the bag directory (or file) concerned."""

    def __init__(self, path: str | Path, problem: str) -> None:
        self.path = Path(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}")

    def __reduce__(self) -> tuple:
        """Pickled as (path, problem): the bag writer process sends its errors back so."""
        return type(self), (self.path, self.problem)


class BagExistsError(BagError, FileExistsError):
    """The writer's target path exists already; it was left untouched."""


class BagNotFoundError(BagError, FileNotFoundError):
    """The path given to the reader does not exist."""


class NotABagError(BagError):
    """The path is not a rosbag2 directory (a file, an empty or unrelated directory)."""


class MissingMetadataError(NotABagError):
    """The directory holds storage files but no ``metadata.yaml``."""


class BagReadError(BagError):
    """The bag's files could not be read (permissions, I/O)."""


class CorruptBagError(BagReadError):
    """``metadata.yaml`` or a storage file is malformed, truncated or missing."""


class ForeignBagError(BagError):
    """The bag holds none of the suite's topics."""


class BagSchemaError(BagError):
    """A topic has an unexpected type, or its messages lack expected fields or shapes."""


class BagContentError(BagError):
    """The bag lacks what an analysis needs (states, torques, a valid ``/walker/config``)."""


class BagDecodeError(BagError):
    """A message could not be deserialised with the available definitions."""


class BagWriteError(BagError, ValueError):
    """Misuse of the writer: unknown topic, invalid message value or timestamp, closed bag."""
