"""Type stubs of clamber's native module (re-exported by ``clamber``)."""

from __future__ import annotations

import os
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

PathLike = Union[str, os.PathLike[str]]
Stance = tuple[Optional[int], Optional[int], Optional[int], Optional[int]]

class Robot:
    """A robot: dimensions, joint limits, masses, torque limits. Every keyword defaults to LEMUR IIb's value."""

    def __init__(
        self,
        *,
        name: str = ...,
        chassis_radius: float = ...,
        hip_angles_deg: Sequence[float] = ...,
        link_lengths: Sequence[float] = ...,
        link_radius: float = ...,
        hip_limits_deg: Sequence[float] = ...,
        elbow_limits_deg: Sequence[float] = ...,
        chassis_mass: float = ...,
        link_mass: float = ...,
        torque_limits: Optional[Sequence[float]] = ...,
    ) -> None: ...
    @staticmethod
    def lemur2b() -> Robot:
        """LEMUR IIb, the robot of the paper and of the shipped problems and classifiers."""
    @staticmethod
    def load(path: PathLike) -> Robot:
        """Reads a robot file (``.ron`` or ``.json``)."""
    def save(self, path: PathLike) -> None:
        """Writes the robot file (``.ron`` or ``.json``, by extension)."""
    def replace(self, **changes: Any) -> Robot:
        """A copy with the given fields changed, validated."""
    def to_dict(self) -> dict[str, Any]:
        """The robot file's fields."""
    @property
    def name(self) -> str: ...
    @property
    def chassis_radius(self) -> float: ...
    @property
    def hip_angles_deg(self) -> list[float]: ...
    @property
    def link_lengths(self) -> list[float]: ...
    @property
    def link_radius(self) -> float: ...
    @property
    def hip_limits_deg(self) -> list[float]: ...
    @property
    def elbow_limits_deg(self) -> list[float]: ...
    @property
    def chassis_mass(self) -> float: ...
    @property
    def link_mass(self) -> float: ...
    @property
    def torque_limits(self) -> Optional[list[float]]: ...
    @property
    def total_mass(self) -> float: ...
    @property
    def max_reach(self) -> float: ...

class Terrain:
    """A wall: incline (degrees from horizontal), friction, and holds as rows ``[x, y, normal_deg]``."""

    def __init__(
        self,
        holds: npt.ArrayLike,
        incline_deg: float = 60.0,
        friction: float = 0.5,
        ids: Optional[Sequence[int]] = None,
    ) -> None: ...
    @staticmethod
    def load(path: PathLike) -> Terrain:
        """Reads a terrain file (``.ron`` or ``.json``)."""
    def save(self, path: PathLike) -> None:
        """Writes the terrain file."""
    def replace(
        self,
        holds: Optional[npt.ArrayLike] = None,
        incline_deg: Optional[float] = None,
        friction: Optional[float] = None,
        ids: Optional[Sequence[int]] = None,
    ) -> Terrain:
        """A copy with the given fields changed, validated."""
    def to_dict(self) -> dict[str, Any]:
        """The terrain file's fields."""
    @property
    def holds(self) -> npt.NDArray[np.float64]:
        """Shape ``(N, 3)``: ``[x, y, normal_deg]`` per hold."""
    @property
    def ids(self) -> npt.NDArray[np.int64]:
        """Shape ``(N,)``: the holds' numbers."""
    @property
    def incline_deg(self) -> float: ...
    @property
    def friction(self) -> float: ...
    def __len__(self) -> int: ...

class Problem:
    """A robot on a terrain, its start stance and configuration, and the hold to reach; validated completely."""

    def __init__(
        self,
        robot: Robot,
        terrain: Terrain,
        start_stance: Sequence[Optional[int]],
        goal_hold: int,
        start_config: Optional[Sequence[float]] = None,
        name: str = "problem",
    ) -> None: ...
    @staticmethod
    def load(path: PathLike) -> Problem:
        """Reads a problem file and checks it completely, as ``clamber plan`` does; a plan file gives its problem."""
    @staticmethod
    def shipped(name: str) -> Problem:
        """A shipped problem by name (``shipped_problems()``)."""
    @staticmethod
    def open(name_or_path: PathLike) -> Problem:
        """A problem file's path (or a plan file's, for its problem), or a shipped problem's name."""
    @classmethod
    def from_dict(cls, value: dict[str, Any]) -> Problem:
        """A problem from its file's fields (``to_dict``'s form)."""
    def save(self, path: PathLike) -> None:
        """Writes the problem file, robot and terrain inline."""
    def replace(
        self,
        robot: Optional[Robot] = None,
        terrain: Optional[Terrain] = None,
        start_stance: Optional[Sequence[Optional[int]]] = None,
        goal_hold: Optional[int] = None,
        start_config: Optional[Sequence[float]] = None,
        name: Optional[str] = None,
    ) -> Problem:
        """A copy with the given fields changed, validated."""
    def to_dict(self) -> dict[str, Any]:
        """The problem file's fields."""
    def svg(self) -> str:
        """An SVG picture of the terrain, start stance and goal."""
    def _repr_svg_(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def terrain(self) -> Terrain: ...
    @property
    def start_stance(self) -> Stance: ...
    @property
    def start_config(self) -> Optional[npt.NDArray[np.float64]]:
        """Shape ``(11,)``: chassis ``x, y, theta``, then hip and elbow angles per limb; or None."""
    @property
    def goal_hold(self) -> int: ...

def shipped_problems() -> list[str]:
    """The shipped problems' names."""

def random_problem(
    seed: int = 1,
    robot: Optional[Robot] = None,
    name: Optional[str] = None,
    steps: Optional[int] = None,
    tries: int = 20,
    budget: int = 2000,
    time_limit: Optional[float] = None,
    *,
    holds: int = ...,
    width: float = ...,
    height: float = ...,
    min_spacing: float = ...,
    normal_spread_deg: float = ...,
    incline_deg: float = ...,
    friction: float = ...,
    ladder_rung: Optional[float] = ...,
) -> Problem:
    """A random problem (``clamber terrain``); with ``steps``, one whose goal is first reached after exactly that many motions.

    ``time_limit`` caps the search for such a goal in seconds; ``Stopped`` is raised when it runs out."""

def wall_problem(
    seed: int = 1,
    robot: Optional[Robot] = None,
    name: Optional[str] = None,
    *,
    width: float = ...,
    height: float = ...,
    density: float = ...,
    min_spacing: float = ...,
    normal_spread_deg: float = ...,
    incline_deg: float = ...,
    friction: float = ...,
    route_rung: Optional[float] = ...,
    gap: Optional[tuple[float, float]] = ...,
) -> Problem:
    """A tall wall of random holds (``clamber terrain --wall``), optionally with a guaranteed route."""

class Motion:
    """One one-step motion: its stance and waypoints."""

    @property
    def stance(self) -> Stance: ...
    @property
    def waypoints(self) -> npt.NDArray[np.float64]:
        """Shape ``(k, 11)``."""
    def __len__(self) -> int: ...

class Plan:
    """A planning run's result, as its plan file (``clamber-plan/1``) records it."""

    @staticmethod
    def load(path: PathLike) -> Plan:
        """Reads a plan file strictly."""
    def save(self, path: PathLike, times: bool = True) -> None:
        """Writes the plan file (JSON); ``times=False`` makes it byte-identical for a seed."""
    def to_json(self, times: bool = True) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def status(self) -> str:
        """``found``, ``not_found`` or ``cancelled``."""
    @property
    def found(self) -> bool: ...
    @property
    def reason(self) -> Optional[str]:
        """Why no plan was found: a budget, or ``no route: ...`` when the goal cannot be grasped from any hold a climb from the
        start could reach; ``cancelled`` for a cancelled run. Plans read from a file say it too (files record it)."""
    @property
    def partial(self) -> Optional[dict[str, Any]]:
        """Of a plan not found: the highest climb made (``motions``, ``stance``, ``highest``, ``height``)."""
    @property
    def no_route(self) -> Optional[dict[str, Any]]:
        """Of a wall without a route: ``span``, ``reached``, ``highest``, ``height``, ``goal``, ``goal_height``, ``gap``."""
    @property
    def notes(self) -> list[str]: ...
    @property
    def planner(self) -> str: ...
    @property
    def classifier(self) -> Optional[str]: ...
    @property
    def seed(self) -> int: ...
    @property
    def settings(self) -> dict[str, Any]: ...
    @property
    def stats(self) -> dict[str, Any]: ...
    @property
    def problem(self) -> Problem: ...
    @property
    def motions(self) -> list[Motion]: ...
    @property
    def stances(self) -> npt.NDArray[np.int64]:
        """Shape ``(motions, 4)``: hold numbers, -1 for the free limb."""
    @property
    def configurations(self) -> npt.NDArray[np.float64]:
        """Shape ``(waypoints, 11)``: every waypoint in order."""
    @property
    def ends(self) -> npt.NDArray[np.float64]:
        """Shape ``(motions, 11)``: the configuration at the end of each motion."""
    @property
    def goal_stance(self) -> Optional[Stance]: ...
    def verify(
        self,
        problem: Optional[Problem] = None,
        classifiers: Sequence[PathLike] = (),
        reference: bool = False,
    ) -> dict[str, Any]:
        """Checks every rule of the model; raises ``VerificationError`` naming the broken rule. Returns
        ``motions``, ``waypoints`` and ``partial`` (True when what was checked is the partial climb of a plan
        not found)."""
    def replan(
        self,
        at: int,
        without: Sequence[int] = (),
        moved: Optional[dict[int, tuple[float, float]]] = None,
        seed: Optional[int] = None,
        time_limit: Optional[float] = None,
        classifier: Union[None, str, PathLike, Classifier] = None,
        repair_max_effort_s: Optional[float] = None,
    ) -> Plan:
        """A new plan from motion ``at`` on the wall with holds gone (``without``) or elsewhere (``moved``)."""
    def svg(self) -> str: ...
    def animation(self, seconds: float = 20.0) -> str: ...
    def html(self) -> str:
        """The interactive player: one offline HTML page."""
    def render(self, path: PathLike) -> None:
        """Writes ``.svg`` (picture) or ``.html`` (player)."""
    def _repr_html_(self) -> str: ...
    def __len__(self) -> int: ...

def plan(
    problem: Union[Problem, PathLike],
    planner: str = "route-msp",
    classifier: Union[None, str, PathLike, Classifier] = None,
    posterior: str = "binary",
    seed: int = 1,
    time_limit: Optional[float] = None,
    anytime: Optional[int] = None,
    settings: Optional[dict[str, Any]] = None,
    progress: Optional[Callable[[dict[str, Any]], Optional[bool]]] = None,
) -> Plan:
    """Plans as ``clamber plan`` does; Ctrl-C raises ``Cancelled`` (its ``plan`` the cancelled run's)."""

def default_settings() -> dict[str, Any]:
    """The planner settings ``plan`` uses unless told otherwise."""

def planners() -> list[str]:
    """The planners' names."""

class Classifier:
    """A transition-feasibility classifier: a model file, shipped or trained."""

    @staticmethod
    def load(name_or_path: PathLike) -> Classifier:
        """A shipped classifier by name, or a model file."""
    @staticmethod
    def default_for(problem: Problem) -> Optional[Classifier]:
        """The classifier ``plan`` uses for ``problem`` when none is named."""
    def save(self, path: PathLike) -> None: ...
    def register(self) -> str:
        """Registers the model for its robot; ``plan`` then uses it by default."""
    def evaluate(self, labels: Union[PathLike, Sequence[PathLike]]) -> dict[str, Any]:
        """Scores on labels files, as ``clamber eval`` reports them."""
    @property
    def name(self) -> str: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def incline_deg(self) -> float: ...
    @property
    def friction(self) -> float: ...
    @property
    def walls(self) -> Optional[dict[str, Any]]: ...
    @property
    def robots(self) -> Optional[dict[str, Any]]: ...
    @property
    def evaluation(self) -> Optional[dict[str, Any]]: ...
    @property
    def provenance(self) -> str: ...

def shipped_classifiers() -> list[str]:
    """The shipped classifiers' names."""

def label(
    robot: Robot,
    count: int,
    out: PathLike,
    seed: int = 1,
    incline_deg: float = 60.0,
    friction: float = 0.5,
    budget: Optional[int] = None,
    resume: bool = False,
    time_limit: Optional[float] = None,
    progress: Optional[Callable[[int, int], Optional[bool]]] = None,
) -> dict[str, Any]:
    """Labels random transitions into a JSON Lines file (``clamber data``)."""

def train(
    labels: Union[PathLike, Sequence[PathLike]],
    model: str = "nn",
    seed: int = 1,
    folds: int = 5,
    max_examples: Optional[int] = None,
    epochs: Optional[int] = None,
    hidden: Optional[Sequence[int]] = None,
    learning_rate: Optional[float] = None,
    c: Optional[float] = None,
    gamma: Optional[float] = None,
    positive_weight: float = 1.0,
    search: int = 0,
    name: Optional[str] = None,
    report: Optional[Callable[[str], None]] = None,
) -> Classifier:
    """Trains a classifier on labels files (``clamber train``)."""

def learn(
    robot: Robot,
    work_dir: PathLike,
    count: int = 100000,
    seed: int = 1,
    incline_deg: float = 60.0,
    friction: float = 0.5,
    walls: Optional[int] = None,
    incline_range: Optional[Sequence[float]] = None,
    friction_range: Optional[Sequence[float]] = None,
    budget: Optional[int] = None,
    folds: int = 3,
    time_limit: Optional[float] = None,
    register: bool = False,
    report: Optional[Callable[[str], None]] = None,
    progress: Optional[Callable[[int, int], Optional[bool]]] = None,
) -> Classifier:
    """From a robot to a classifier for it (``clamber learn``)."""
