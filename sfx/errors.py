"""Named errors of sfx.

Every message names the field, the offending value and what would be valid, so a
mistake in a config or a scenario is fixed from the message alone.
"""

from __future__ import annotations

from collections.abc import Iterable


def _rebuild(cls: type, args: tuple, state: dict) -> SfxError:
    err = Exception.__new__(cls)
    err.args = args
    err.__dict__.update(state)
    return err


class SfxError(Exception):
    """Base class of every error sfx raises on purpose."""

    def __reduce__(self):  # picklable whatever the subclass' __init__ takes (joblib workers)
        return _rebuild, (type(self), self.args, dict(self.__dict__))


class InvalidConfig(SfxError, ValueError):
    """A config field has a value outside its valid range.

    Parameters
    ----------
    field : dotted path of the field, e.g. ``"budget.time_s"``.
    value : the value given.
    valid : what would be valid, in words.
    """

    def __init__(self, field: str, value: object, valid: str) -> None:
        self.field, self.value, self.valid = field, value, valid
        super().__init__(f"{field} = {value!r} is invalid: {valid}")


class UnknownName(SfxError, KeyError):
    """A name (scenario, estimator, planner, ...) is not in its registry."""

    def __init__(self, kind: str, name: object, valid: Iterable[str]) -> None:
        self.category, self.name, self.valid_names = kind, name, sorted(valid)
        super().__init__(
            f"unknown {kind} {name!r}; valid {kind}s are: {', '.join(self.valid_names)}"
        )

    @property
    def kind(self) -> str:
        """What was looked up (``"scenario"``, ``"planner"``, ...)."""
        return self.category

    def __str__(self) -> str:  # KeyError quotes its argument otherwise
        return str(self.args[0])


class StartInCollision(SfxError, ValueError):
    """The start configuration penetrates an obstacle."""

    def __init__(self, start: object, detail: str = "") -> None:
        super().__init__(
            f"start = {start!r} is in collision{': ' + detail if detail else ''}; "
            "a start must be collision-free (move the object or the obstacles)"
        )


class StartOutOfBounds(SfxError, ValueError):
    """The start configuration lies outside the C-space bounds."""

    def __init__(self, index: int, coordinate: str, value: float, low: float, high: float):
        super().__init__(
            f"start[{index}] ({coordinate}) = {value!r} is out of bounds: "
            f"valid range is [{low!r}, {high!r}]"
        )


class InvalidGoalRegion(SfxError, ValueError):
    """The goal region cannot serve as an escape goal (Sec. IV)."""

    def __init__(self, field: str, value: object, valid: str) -> None:
        self.field = field
        super().__init__(f"goal region {field} = {value!r} is invalid: {valid}")


class InvalidBudget(InvalidConfig):
    """A budget that is not a positive, finite number."""


class InvalidData(SfxError, ValueError):
    """A recorded-data file with a missing column, a bad value or an unknown name."""

    def __init__(self, file: str, column: str, row: object, value: object, valid: str):
        self.file, self.column, self.row = file, column, row
        super().__init__(
            f"{file}: column {column!r}, row {row}: {value!r} is invalid: expected {valid}"
        )
