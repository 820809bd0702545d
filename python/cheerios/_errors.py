"""The exceptions of cheerios (the native module raises these)."""

from __future__ import annotations

from typing import List, Optional, Sequence, Tuple

__all__ = ["ScenarioError", "RunError", "AnalysisError"]


class ScenarioError(ValueError):
    """A scenario (file, dict, text or ``--set`` override) the program refuses.

    The same errors ``cheerios run`` / ``cheerios check`` report with exit code 2.

    Attributes:
        file: the file the scenario came from (``"<dict>"`` or ``"<string>"`` for a scenario
            given in Python), or None.
        problems: a list of ``(field, message)``: each dotted field at fault (for example
            ``"gel.stiffness"`` or ``"cylinders.list[1].x"``) and what was expected; field is
            None for errors about no one field (an unreadable file, a TOML syntax error).
        kind: ``"io"``, ``"parse"``, ``"schema"`` (unknown key, wrong type), ``"override"``
            (a bad ``--set``), ``"invalid"`` (a value out of range, an impossible geometry,
            an unstable time step) or ``"usage"``.
    """

    def __init__(
        self,
        message: str,
        file: Optional[str] = None,
        problems: Sequence[Tuple[Optional[str], str]] = (),
        kind: str = "invalid",
    ) -> None:
        super().__init__(message)
        self.file = file
        self.problems: List[Tuple[Optional[str], str]] = [tuple(p) for p in problems]  # type: ignore[misc]
        self.kind = kind

    @property
    def fields(self) -> List[str]:
        """The fields named by the problems (those about a field)."""
        return [f for f, _ in self.problems if f]

    def __reduce__(self):  # picklable, for multiprocessing
        return (type(self), (str(self), self.file, self.problems, self.kind))


class RunError(RuntimeError):
    """A run that started and could not go on (``cheerios run``'s exit code 1): for example a
    non-finite value or a cylinder leaving the gel. ``step`` and ``time`` say where, when
    known."""

    def __init__(self, message: str, step: Optional[int] = None, time: Optional[float] = None) -> None:
        super().__init__(message)
        self.step = step
        self.time = time

    def __reduce__(self):
        return (type(self), (str(self), self.step, self.time))


class AnalysisError(ValueError):
    """A run folder that cannot be analysed; ``file`` names the file at fault."""

    def __init__(self, message: str, file: Optional[str] = None) -> None:
        super().__init__(message)
        self.file = file

    def __reduce__(self):
        return (type(self), (str(self), self.file))
