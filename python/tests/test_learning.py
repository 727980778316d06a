"""Classifiers and the learning pipeline from Python: shipped models, files, scores, labelling, training,
learning for a new robot, registration, and bad input."""

from __future__ import annotations

import pytest

import clamber
from clamber import errors


def test_shipped_classifiers_load_with_their_ranges():
    names = clamber.shipped_classifiers()
    assert names == ["nn", "nn-wall", "nn-robot", "nn-large", "svm"]
    for name in names:
        c = clamber.Classifier.load(name)
        assert c.name == name and c.robot.link_lengths == [0.2, 0.2] or name == "nn-robot"
    assert clamber.Classifier.load("nn-wall").walls == {"incline_deg": [30.0, 90.0], "friction": [0.3, 1.0]}
    assert clamber.Classifier.load("nn").walls is None
    assert clamber.Classifier.load("nn-robot").robots is not None


def test_classifier_load_bad_input(tmp_path):
    with pytest.raises(errors.ClassifierError, match="nn-huge"):
        clamber.Classifier.load("nn-huge")
    (tmp_path / "bad.json").write_text('{"format": "no"}')
    with pytest.raises(errors.ClassifierError):
        clamber.Classifier.load(tmp_path / "bad.json")


def test_default_classifier_follows_the_wall():
    assert clamber.Classifier.default_for(clamber.Problem.shipped("paper-1")).name == "nn"
    steep = clamber.wall_problem(height=1.0, incline_deg=75.0)
    assert clamber.Classifier.default_for(steep).name == "nn-wall"
    paper = clamber.Problem.shipped("paper-1")
    # A robot far from LEMUR IIb: no classifier serves it, and plan falls back on Basic-MSP and says so.
    far = clamber.Problem(clamber.Robot(link_lengths=[0.5, 0.5]), paper.terrain, paper.start_stance, paper.goal_hold)
    assert clamber.Classifier.default_for(far) is None
    plan = clamber.plan(far, settings={"max_expansions": 20})
    assert plan.planner == "basic-msp" and plan.classifier is None and plan.notes


def test_label_bad_input(tmp_path):
    robot = clamber.Robot()
    with pytest.raises(errors.InputError, match="count"):
        clamber.label(robot, 0, tmp_path / "l.jsonl")
    with pytest.raises(errors.InputError, match="resume"):
        clamber.label(robot, 10, tmp_path / "l.jsonl", resume=True)
    with pytest.raises(errors.InputError, match="time_limit"):
        clamber.label(robot, 10, tmp_path / "l.jsonl", time_limit=-2.0)
    with pytest.raises(TypeError):
        clamber.label("LEMUR", 10, tmp_path / "l.jsonl")


def test_label_progress_and_stop(tmp_path):
    seen = []
    out = tmp_path / "l.jsonl"
    outcome = clamber.label(clamber.Robot(), 600, out, budget=2000, progress=lambda d, n: seen.append((d, n)) or d < 1)
    assert outcome == {"complete": False, "timed_out": False} or outcome["complete"]
    if not outcome["complete"]:
        resumed = clamber.label(clamber.Robot(), 600, out, budget=2000, resume=True)
        assert resumed["complete"] and resumed["written"] == 600
    assert seen and seen[0][1] == 600


def test_train_evaluate_save_load(tmp_path, labels):
    lines = []
    model = clamber.train(labels, model="nn", epochs=5, folds=2, report=lines.append, name="tiny")
    assert model.name == "tiny" and any("cross-validation" in line for line in lines)
    scores = model.evaluate(labels)
    assert set(scores["pooled"]) >= {"eps_plus", "eps_minus", "accuracy", "auc"}
    assert scores["pooled"]["positives"] + scores["pooled"]["negatives"] == 400
    model.save(tmp_path / "tiny.json")
    again = clamber.Classifier.load(tmp_path / "tiny.json")
    assert again.evaluate([labels])["pooled"] == scores["pooled"]
    plan = clamber.plan("paper-4", classifier=again)
    assert plan.classifier == "tiny"
    if plan.found:
        plan.verify()


def test_train_an_svm(labels):
    model = clamber.train(labels, model="svm", folds=2)
    assert model.evaluate(labels)["pooled"]["accuracy"] > 0.5


def test_train_bad_input(tmp_path, labels):
    with pytest.raises(errors.InputError, match="model"):
        clamber.train(labels, model="forest")
    with pytest.raises(errors.InputError, match="folds"):
        clamber.train(labels, folds=1)
    with pytest.raises(errors.InputError, match="positive_weight"):
        clamber.train(labels, positive_weight=0.0)
    with pytest.raises(clamber.ClamberError):
        clamber.train(tmp_path / "none.jsonl")
    with pytest.raises(errors.InputError, match="labels"):
        clamber.train([])
    (tmp_path / "bad.jsonl").write_text("not json\n")
    with pytest.raises(errors.LabelsError):
        clamber.train(tmp_path / "bad.jsonl")


def test_evaluate_bad_input(tmp_path):
    with pytest.raises(clamber.ClamberError):
        clamber.Classifier.load("nn").evaluate(tmp_path / "none.jsonl")
    with pytest.raises(errors.InputError):
        clamber.Classifier.load("nn").evaluate(7)


def test_learn_for_a_new_robot_and_register(tmp_path, monkeypatch):
    monkeypatch.setenv("CLAMBER_MODELS", str(tmp_path / "registry"))
    robot = clamber.Robot(name="heavier", link_mass=0.33)
    model = clamber.learn(robot, tmp_path / "work", count=200, folds=2, budget=5000)
    assert model.robot == robot and model.evaluation is not None
    path = model.register()
    assert str(path).startswith(str(tmp_path / "registry"))
    problem = clamber.Problem.shipped("paper-1").replace(robot=robot)
    plan = clamber.plan(problem)
    assert plan.classifier == model.name and str(path) in plan.notes[0]
    if plan.found:
        assert plan.verify()["motions"] == len(plan)


def test_learn_bad_input(tmp_path):
    robot = clamber.Robot()
    with pytest.raises(errors.InputError, match="folds"):
        clamber.learn(robot, tmp_path, count=10, folds=1)
    with pytest.raises(errors.InputError, match="walls"):
        clamber.learn(robot, tmp_path, count=10, walls=0)
    with pytest.raises(errors.InputError, match="time_limit"):
        clamber.learn(robot, tmp_path, count=10, time_limit=0.0)


def test_error_classes():
    for name in errors.__all__:
        cls = getattr(errors, name)
        assert issubclass(cls, clamber.ClamberError) != (cls is errors.Cancelled)
    assert issubclass(errors.Cancelled, KeyboardInterrupt)
    assert issubclass(errors.InputError, ValueError) and issubclass(errors.FileError, OSError)


def test_provenance_records_how_a_model_was_made(labels):
    assert clamber.train(labels, epochs=2, folds=2).provenance == "clamber (Python): train"
    assert clamber.Classifier.load("nn").provenance


def test_replan_with_a_classifier_in_memory(labels):
    model = clamber.train(labels, epochs=5, folds=2, name="mine")
    plan = clamber.plan("paper-1", classifier=model)
    assert plan.found and plan.classifier == "mine"
    at = 2
    held = set(plan.stances[at - 1]) | set(plan.stances[at])
    hold = next(int(h) for row in plan.stances[at:] for h in row if h >= 0 and h not in held and h != plan.problem.goal_hold)
    # The plan records `mine`, which is neither shipped nor registered: name it, or hand it over.
    with pytest.raises(errors.ClassifierError, match="mine"):
        plan.replan(at, without=[hold])
    new = plan.replan(at, without=[hold], classifier=model)
    assert new.classifier == "mine"
    if new.found:
        new.verify()
    assert plan.replan(at, without=[hold], classifier="nn").classifier == "nn"
