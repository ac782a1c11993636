"""Plug-ins by name: registered in code, or declared by an installed package.

A :class:`Registry` holds the factories of one kind of plug-in (tokenizers, sweep tasks). A
factory is registered by the decorator :meth:`Registry.register`, when its module is imported,
or declared in an installed package's metadata under the registry's entry-point group
(``[project.entry-points."<group>"]``, ``name = "module:factory"``), which is looked up only
when a name is not registered yet: a package's plug-ins are found without importing it first.
Each name gets one instance, made by calling its factory with no arguments.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib.metadata import entry_points
from typing import Generic, TypeVar

from cogarch.errors import CogarchError, ConfigError

__all__ = ["Registry"]

T = TypeVar("T")


class Registry(Generic[T]):
    """The plug-ins of one kind. ``group``: the entry-point group that declares them;
    ``kind`` and ``setting`` name them in the error for an unknown name (``"<setting>:
    unknown <kind> 'x' (known: ...)"``), an ``error`` (a :class:`~cogarch.errors.CogarchError`
    subclass)."""

    def __init__(
        self, group: str, kind: str, setting: str, error: type[CogarchError] = ConfigError
    ) -> None:
        self.group = group
        self.kind = kind
        self.setting = setting
        self.error = error
        self._factories: dict[str, Callable[[], T]] = {}
        self._instances: dict[str, T] = {}

    def register(self, name: str) -> Callable[[Callable[[], T]], Callable[[], T]]:
        """Decorator: make a factory (a class or function of no arguments) the plug-in
        ``name``, replacing an earlier one of that name."""

        def decorate(factory: Callable[[], T]) -> Callable[[], T]:
            self._factories[name] = factory
            self._instances.pop(name, None)
            return factory

        return decorate

    def names(self) -> tuple[str, ...]:
        """Every name registered or declared by an installed package, sorted."""
        declared = {point.name for point in entry_points(group=self.group)}
        return tuple(sorted(set(self._factories) | declared))

    def factory(self, name: str) -> Callable[[], T]:
        """The factory of ``name``: registered, else declared (then loaded and kept); the
        registry's error naming the known ones if there is none."""
        if name not in self._factories:
            point = next((p for p in entry_points(group=self.group) if p.name == name), None)
            if point is None:
                known = ", ".join(self.names()) or "none"
                raise self.error(f"{self.setting}: unknown {self.kind} {name!r} (known: {known})")
            self._factories[name] = point.load()
        return self._factories[name]

    def get(self, name: str) -> T:
        """The plug-in ``name``: one instance per name, made on first use."""
        if name not in self._instances:
            self._instances[name] = self.factory(name)()
        return self._instances[name]
