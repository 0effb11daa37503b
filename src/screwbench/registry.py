"""A registry: the one list of the interchangeable parts of a family (robots, experiments,
control strategies, fixtures, output writers), looked up by the name a scenario uses.

An unknown name raises `UnknownNameError` naming the parameter, the valid names and the closest
one, so the user sees the fix. Entries are registered as values under the name they carry
(their `name` attribute: a name is spelled once, in its class), or as factories under a given
name (called on lookup, for entries that read files: the entry's own `name` must match, which
the registry test checks).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Generic, TypeVar

from screwbench.errors import UnknownNameError

T = TypeVar("T")


class Registry(Generic[T]):
    """Name -> entry, in registration order.

    Args:
        kind: what an entry is, for messages ("robot", "experiment").
        param: the scenario key that names an entry ("robot", "controller.strategy").
        error: the `UnknownNameError` subclass raised for an unknown name.
    """

    def __init__(
        self, kind: str, param: str, error: type[UnknownNameError] = UnknownNameError
    ) -> None:
        self.kind = kind
        self.param = param
        self.error = error
        self._entries: dict[str, Callable[[], T]] = {}

    def add(self, entry: T) -> T:
        """Register a value under its own `name` (a class attribute); returns it."""
        self.add_factory(name_of(entry), lambda: entry)
        return entry

    def add_factory(self, name: str, factory: Callable[[], T]) -> Callable[[], T]:
        """Register a factory: `get(name)` calls it (for entries that read files)."""
        if name in self._entries:
            raise ValueError(f"{self.kind} {name!r} registered twice")  # a bug, not bad input
        self._entries[name] = factory
        return factory

    @contextmanager
    def registered(self, entry: T) -> Iterator[T]:
        """`entry` registered (under its `name`) inside the block only (a plugin tried out, a
        test)."""
        self.add(entry)
        try:
            yield entry
        finally:
            del self._entries[name_of(entry)]

    def get(self, name: str) -> T:
        """The entry registered as `name`.

        Raises:
            UnknownNameError: (or the registry's subclass) naming the valid names.
        """
        try:
            factory = self._entries[name]
        except (KeyError, TypeError):
            raise self.error(self.param, self.kind, name, self.names()) from None
        return factory()

    def check(self, name: str, param: str | None = None) -> None:
        """Raise the registry's error if `name` is not registered (under `param` if given)."""
        if name not in self._entries:
            raise self.error(param or self.param, self.kind, name, self.names())

    def entries(self) -> Iterator[T]:
        """Every entry, in registration order."""
        return (self.get(name) for name in self._entries)

    def names(self) -> tuple[str, ...]:
        return tuple(self._entries)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)


def name_of(entry: object) -> str:
    """The registry name an entry carries (its class's `name`)."""
    name = getattr(entry, "name", None)
    if not isinstance(name, str) or not name:
        raise TypeError(f"{entry!r} has no name to register it by")  # a bug, not bad input
    return name
