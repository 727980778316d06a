"""clamber's exceptions.

Every error clamber raises is a ``ClamberError``. Bad input (a file, a value, an option) is also a
``ValueError``, and says what was wrong in its ``field`` (the field or argument) and ``where`` (the file or
object); files that cannot be read or written are also ``OSError``. A plan that breaks a rule of the model
raises ``VerificationError`` from ``Plan.verify``. Ctrl-C during a long call raises ``Cancelled``, a
``KeyboardInterrupt``.
"""

from __future__ import annotations

from typing import Any, Optional


class ClamberError(Exception):
    """Base class of clamber's errors (but ``Cancelled``, which is a KeyboardInterrupt)."""


class InputError(ClamberError, ValueError):
    """Bad input: ``field`` names the field or argument, ``where`` the file or object, when known."""

    field: Optional[str] = None
    where: Optional[str] = None


class ProblemError(InputError):
    """A problem, robot or terrain that does not parse or breaks a rule of the model."""


class SettingsError(InputError):
    """A planner setting out of its range (``field`` is its key in ``default_settings()``)."""


class ClassifierError(InputError):
    """No classifier can be had: an unknown name, a bad model file, or one that cannot serve the robot."""


class PlanFileError(InputError):
    """A plan file that is not of the ``clamber-plan/1`` format."""


class LabelsError(InputError):
    """Labels files that cannot be used as given."""


class RenderError(InputError):
    """A picture that cannot be drawn (e.g. an animation of a plan without motions)."""


class FileError(ClamberError, OSError):
    """A file that cannot be read or written (``path`` names it)."""

    path: Optional[str] = None


class FileNotFound(FileError, FileNotFoundError):
    """A file that does not exist."""


class VerificationError(ClamberError):
    """A plan that breaks a rule of the model: ``rule`` names it in a word (``statics``, ``gap``, ...),
    ``motion`` is the motion where it breaks, or None."""

    rule: Optional[str] = None
    motion: Optional[int] = None


class GenerationError(ClamberError):
    """A generator could not make a problem from its parameters and seeds."""


class Stopped(ClamberError):
    """Long work (labelling) stopped before the end, by its time limit or its progress callback; the work
    done is kept and the same call resumes it."""


class Cancelled(KeyboardInterrupt):
    """Ctrl-C (KeyboardInterrupt) during a long call. For ``plan``, ``plan`` holds the cancelled run's
    ``Plan`` (status ``cancelled``)."""

    plan: Any = None


__all__ = [
    "ClamberError",
    "InputError",
    "ProblemError",
    "SettingsError",
    "ClassifierError",
    "PlanFileError",
    "LabelsError",
    "RenderError",
    "FileError",
    "FileNotFound",
    "VerificationError",
    "GenerationError",
    "Stopped",
    "Cancelled",
]
