"""The public API as a whole: every public name is exercised by the tests, every save refuses a path it
cannot write, and hostile input never reaches Rust as a panic."""

from __future__ import annotations

import inspect
import pathlib

import pytest

import clamber
from clamber import errors

TESTS = pathlib.Path(__file__).parent


def public_names() -> set[str]:
    names = set()
    for name in clamber.__all__:
        obj = getattr(clamber, name)
        names.add(name)
        if inspect.isclass(obj) and not issubclass(obj, BaseException):
            names.update(m for m in dir(obj) if not m.startswith("__") and m not in ("_repr_svg_",))
    return names


def test_every_public_name_is_tested():
    source = "".join(p.read_text() for p in TESTS.glob("test_*.py") if p.name != "test_api.py")
    missing = sorted(n for n in public_names() if n not in source and n != "__version__")
    assert not missing, f"not exercised by any test: {missing}"
    assert clamber.__version__ == "0.1.0"


def test_every_save_refuses_a_missing_directory(tmp_path, paper1_plan):
    nowhere = tmp_path / "no" / "such"
    saves = [
        lambda: clamber.Robot().save(nowhere / "r.ron"),
        lambda: clamber.Problem.shipped("demo").terrain.save(nowhere / "t.ron"),
        lambda: clamber.Problem.shipped("demo").save(nowhere / "p.ron"),
        lambda: paper1_plan.save(nowhere / "plan.json"),
        lambda: paper1_plan.render(nowhere / "plan.svg"),
        lambda: clamber.Classifier.load("nn").save(nowhere / "m.json"),
    ]
    for save in saves:
        with pytest.raises(errors.FileError):
            save()


def test_register_without_a_registry_directory(monkeypatch, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("CLAMBER_MODELS", str(blocker / "models"))
    with pytest.raises(clamber.ClamberError):
        clamber.Classifier.load("nn").register()


def test_verify_with_a_bad_classifier_file(tmp_path, paper1_plan):
    (tmp_path / "m.json").write_text("{}")
    with pytest.raises(errors.ClassifierError):
        paper1_plan.verify(classifiers=[tmp_path / "m.json"])


HOSTILE = [
    lambda: clamber.Terrain([[1e308, 0, 90]]),
    lambda: clamber.Terrain([[0, 0, float("inf")]]),
    lambda: clamber.Terrain([[0, 0, 90]] * 3, ids=[0, 1, 2**40]),
    lambda: clamber.Terrain(None),
    lambda: clamber.Terrain([[]]),
    lambda: clamber.Robot(link_lengths=[0.0, 0.0]),
    lambda: clamber.Robot(link_lengths=[1e300, 1]),
    lambda: clamber.Robot(hip_angles_deg=[0, 90]),
    lambda: clamber.Robot(torque_limits=[-1, 8]),
    lambda: clamber.Robot(name=None),
    lambda: clamber.Problem(clamber.Robot(), clamber.Terrain([[0, 0, 90]]), [0, 0, 0, 0], 0),
    lambda: clamber.Problem(clamber.Robot(), clamber.Terrain([[0, 0, 90]]), [None] * 4, 0),
    lambda: clamber.Problem.from_dict({"name": 3}),
    lambda: clamber.Problem.from_dict([1, 2]),
    lambda: clamber.Problem.shipped("paper-1").replace(start_config=[float("nan")] * 11),
    lambda: clamber.random_problem(width=float("nan")),
    lambda: clamber.random_problem(holds=10**9),
    lambda: clamber.wall_problem(height=-3),
    lambda: clamber.wall_problem(density=1e9),
    lambda: clamber.plan("paper-1", settings={"prior": 2.0}),
    lambda: clamber.plan("paper-1", settings={"route": 5}),
    lambda: clamber.plan("paper-1", settings=[1]),
    lambda: clamber.plan("paper-1", seed=-1),
    lambda: clamber.plan("paper-1", time_limit=1e300),
    lambda: clamber.Plan.load(TESTS),
    lambda: clamber.Problem.load(TESTS),
    lambda: clamber.train(TESTS / "conftest.py"),
]


@pytest.mark.parametrize("call", HOSTILE, ids=range(len(HOSTILE)))
def test_hostile_input_is_refused_without_a_panic(call):
    try:
        call()
    except (clamber.ClamberError, TypeError, OverflowError):
        pass
    except BaseException as e:  # a PanicException is a BaseException
        pytest.fail(f"{type(e).__name__}: {e}")
