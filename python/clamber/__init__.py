"""clamber: learning-assisted multi-step motion planning for legged climbing robots.

The Python face of the Rust library (Hauser, Bretl and Latombe, *Learning-Assisted Multi-Step Planning*,
ICRA 2005, implemented and extended). Plan a shipped wall and check the plan::

    import clamber
    plan = clamber.plan("wall-3m")
    assert plan.found
    plan.verify()

Problems (``Problem``, ``Robot``, ``Terrain``, ``random_problem``, ``wall_problem``), planning (``plan``),
plans (``Plan``, ``Motion``), classifiers and learning (``Classifier``, ``label``, ``train``, ``learn``)
and the errors (``clamber.errors``). The repository's ``docs/python.md`` is the guide.
"""

from . import errors
from ._clamber import (
    Classifier,
    Motion,
    Plan,
    Problem,
    Robot,
    Terrain,
    __version__,
    default_settings,
    label,
    learn,
    plan,
    planners,
    random_problem,
    shipped_classifiers,
    shipped_problems,
    train,
    wall_problem,
)
from .errors import (
    Cancelled,
    ClamberError,
    ClassifierError,
    InputError,
    ProblemError,
    SettingsError,
    VerificationError,
)

__all__ = [
    "Classifier",
    "Motion",
    "Plan",
    "Problem",
    "Robot",
    "Terrain",
    "__version__",
    "default_settings",
    "errors",
    "label",
    "learn",
    "plan",
    "planners",
    "random_problem",
    "shipped_classifiers",
    "shipped_problems",
    "train",
    "wall_problem",
    "Cancelled",
    "ClamberError",
    "ClassifierError",
    "InputError",
    "ProblemError",
    "SettingsError",
    "VerificationError",
]
