"""Planning from Python: every planner and classifier choice, results as arrays, files, verification,
rendering, cancellation, and bad input."""

from __future__ import annotations

import json
import os
import signal
import threading
import time

import numpy as np
import pytest

import clamber
from clamber import errors

from conftest import FIXTURES


@pytest.mark.parametrize("name", ["paper-1", "paper-2", "paper-3", "paper-4"])
def test_default_plan_of_each_paper_problem_verifies(name):
    plan = clamber.plan(name)
    assert plan.found and plan.status == "found" and plan.reason is None
    assert plan.planner == "route-msp" and plan.classifier == "nn"
    report = plan.verify()
    assert report["motions"] == len(plan) == plan.stats["path_length"]


@pytest.mark.parametrize("planner", ["basic-msp", "pruned-msp", "fuzzy-msp", "route-msp"])
def test_every_planner(planner):
    plan = clamber.plan("paper-2", planner=planner)
    assert plan.found and plan.planner == planner
    assert plan.classifier == (None if planner == "basic-msp" else "nn")
    plan.verify()


def test_planners_and_default_settings():
    assert clamber.planners() == ["basic-msp", "pruned-msp", "fuzzy-msp", "route-msp"]
    s = clamber.default_settings()
    assert s["max_graph"] == 10_000_000 and "route" in s and s["wall_clock_s"] is None


@pytest.mark.parametrize("classifier", ["nn-large", "svm", "nn-wall"])
def test_classifier_by_name(classifier):
    plan = clamber.plan("paper-4", classifier=classifier)
    assert plan.found and plan.classifier == classifier
    plan.verify()


def test_classifier_object_and_file(tmp_path):
    model = clamber.Classifier.load("nn-large")
    plan = clamber.plan("paper-1", classifier=model)
    assert plan.found and plan.classifier == "nn-large"
    model.save(tmp_path / "mine.json")
    by_file = clamber.plan("paper-1", classifier=tmp_path / "mine.json")
    assert by_file.found
    by_file.verify(classifiers=[tmp_path / "mine.json"])


def test_posterior_and_anytime():
    plan = clamber.plan("paper-2", posterior="calibrated", anytime=2)
    assert plan.found
    assert plan.to_dict()["planner"]["settings"]["posterior"] == "calibrated"


def test_bad_planner_posterior_classifier():
    with pytest.raises(errors.InputError) as e:
        clamber.plan("paper-1", planner="a-star")
    assert e.value.field == "planner" and "route-msp" in str(e.value)
    with pytest.raises(errors.InputError, match="posterior"):
        clamber.plan("paper-1", posterior="bayes")
    with pytest.raises(errors.ClassifierError, match="nn-huge"):
        clamber.plan("paper-1", classifier="nn-huge")
    with pytest.raises(errors.InputError, match="classifier"):
        clamber.plan("paper-1", classifier=3.5)


def test_bad_settings_name_the_key():
    with pytest.raises(errors.SettingsError) as e:
        clamber.plan("paper-1", settings={"max_graph": 0})
    assert e.value.field == "max_graph" and isinstance(e.value, ValueError)
    with pytest.raises(errors.InputError) as e:
        clamber.plan("paper-1", settings={"max_grpah": 10})
    assert e.value.field == "max_grpah"
    with pytest.raises(errors.InputError):
        clamber.plan("paper-1", settings={"max_graph": "many"})
    with pytest.raises(errors.InputError, match="route.segment_lenght"):
        clamber.plan("paper-1", settings={"route": {"segment_lenght": 1.0}})


def test_bad_time_limit_and_anytime():
    for t in (-1.0, 0.0, float("nan")):
        with pytest.raises(errors.InputError, match="time_limit"):
            clamber.plan("paper-1", time_limit=t)
    with pytest.raises(errors.InputError, match="anytime"):
        clamber.plan("paper-1", anytime=0)


def test_problem_argument_forms():
    by_path = clamber.plan(FIXTURES / "problems" / "paper-1.ron")
    by_name = clamber.plan("paper-1")
    assert by_path.to_json(times=False) == by_name.to_json(times=False)
    with pytest.raises(errors.InputError, match="problem"):
        clamber.plan(42)
    with pytest.raises(FileNotFoundError):
        clamber.plan(FIXTURES / "problems" / "missing.ron")


def test_same_seed_same_plan_other_seed_other_run():
    a = clamber.plan("paper-3", seed=5).to_json(times=False)
    assert a == clamber.plan("paper-3", seed=5).to_json(times=False)
    assert a != clamber.plan("paper-3", seed=6).to_json(times=False)


def test_not_found_within_budget_is_not_infeasible():
    plan = clamber.plan("paper-1", settings={"max_expansions": 1})
    assert not plan.found and plan.status == "not_found"
    assert "ran out" in plan.reason and len(plan) == 0 and plan.partial is None
    with pytest.raises(errors.VerificationError) as e:
        plan.verify()
    assert e.value.rule == "no_plan"
    # With a little more budget the relay climbs a little: not a plan, but a partial climb that verifies. Which
    # seeds climb at this budget changes with the searches' draws (seed 1 did until witnesses were first
    # looked for where the motions start; `clamber plan paper-1 --max-expansions 3 --seed S --json`).
    plan = clamber.plan("paper-1", seed=3, settings={"max_expansions": 3})
    assert not plan.found and "ran out" in plan.reason and len(plan) == 0
    assert plan.partial is not None and plan.verify()["partial"]


def test_a_wall_without_a_route_is_diagnosed_and_drawn():
    plan = clamber.plan(str(FIXTURES / "problems" / "gap-6m.ron"))
    assert plan.status == "not_found" and plan.reason.startswith("no route: ")
    assert plan.partial is None
    no_route = plan.no_route
    assert abs(no_route["span"] - 1.1) < 1e-9 and no_route["gap"][0] < 2.0 < 3.5 <= no_route["gap"][1]
    assert no_route["goal"] == plan.problem.goal_hold and len(no_route["reached"]) > 10
    assert "no route: no hold above 1.99 m can be grasped" in plan.svg()
    with pytest.raises(errors.VerificationError) as e:
        plan.verify()
    assert e.value.rule == "no_plan"


def test_a_search_space_emptied_ends_the_run_before_its_time_limit():
    # A ladder whose rung broke: its goal passes the reachability diagnosis, and every search empties its
    # frontier. The run ends then (in milliseconds), not at its limit, whose "time limit ran out" it would say.
    plan = clamber.plan(str(FIXTURES / "problems" / "broken-ladder.ron"), time_limit=300)
    assert plan.status == "not_found" and plan.no_route is None
    assert plan.reason.startswith("the search space was exhausted")


def test_a_plan_read_from_its_file_says_why_it_was_not_found(tmp_path):
    for problem, settings in [("broken-ladder.ron", {}), ("gap-6m.ron", {}), ("paper-1.ron", {"max_expansions": 1})]:
        plan = clamber.plan(str(FIXTURES / "problems" / problem), settings=settings)
        assert plan.status == "not_found"
        plan.save(tmp_path / "p.json")
        again = clamber.Plan.load(tmp_path / "p.json")
        assert again.reason == plan.reason, problem
    found = clamber.plan("paper-1")
    found.save(tmp_path / "f.json")
    assert clamber.Plan.load(tmp_path / "f.json").reason is None


def test_a_failed_run_keeps_its_partial_climb_and_reports_its_height(tmp_path):
    wall = clamber.wall_problem(height=3.0, density=7.0, min_spacing=0.12, seed=5)
    events = []
    plan = clamber.plan(wall, settings={"max_expansions": 50000}, progress=events.append)
    assert plan.status == "not_found" and plan.no_route is None
    partial = plan.partial
    assert partial is not None and len(partial["motions"]) >= 2 and partial["height"] > 0.3
    assert plan.verify()["partial"] is True
    heights = [e["height_m"] for e in events if e["height_m"] is not None]
    assert all(h <= partial["height"] + 1e-12 for h in heights)
    plan.save(tmp_path / "partial.json")
    assert clamber.Plan.load(tmp_path / "partial.json").partial == partial


def test_arrays_of_a_wall_plan(wall3m_plan):
    plan = wall3m_plan
    m = len(plan)
    assert plan.stances.shape == (m, 4) and plan.stances.dtype == np.int64
    assert (plan.stances == -1).sum(axis=1).max() == 1  # a 3-hold stance has one free limb
    assert plan.ends.shape == (m, 11)
    w = sum(len(motion) for motion in plan.motions)
    assert plan.configurations.shape == (w, 11)
    np.testing.assert_array_equal(plan.motions[-1].waypoints[-1], plan.ends[-1])
    assert plan.ends[-1, 1] > plan.problem.start_config[1] + 2.0  # the chassis climbed the wall
    assert plan.goal_stance is not None and plan.problem.goal_hold in plan.goal_stance
    assert plan.motions[0].stance == tuple(None if h < 0 else int(h) for h in plan.stances[0])
    assert all(isinstance(motion, clamber.Motion) for motion in plan.motions)
    assert repr(plan.motions[0]).startswith("Motion(stance=")


def test_plan_files_round_trip(tmp_path, paper1_plan):
    path = tmp_path / "plan.json"
    paper1_plan.save(path)
    again = clamber.Plan.load(path)
    assert again.to_json() == paper1_plan.to_json()
    assert again.verify()["motions"] == len(paper1_plan)
    paper1_plan.save(tmp_path / "bare.json", times=False)
    assert "time_s" not in json.loads((tmp_path / "bare.json").read_text())["stats"]


def test_plan_load_bad_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        clamber.Plan.load(tmp_path / "none.json")
    (tmp_path / "bad.json").write_text("{ not json")
    with pytest.raises(errors.PlanFileError):
        clamber.Plan.load(tmp_path / "bad.json")
    d = clamber.plan("paper-1").to_dict()
    d["surprise"] = 1
    (tmp_path / "extra.json").write_text(json.dumps(d))
    with pytest.raises(errors.PlanFileError, match="surprise"):
        clamber.Plan.load(tmp_path / "extra.json")


def test_verify_names_the_broken_rule(tmp_path, paper1_plan):
    d = paper1_plan.to_dict()
    d["motions"][3]["waypoints"][5][0] += 0.2  # a jump of the chassis in the middle of motion 3
    (tmp_path / "broken.json").write_text(json.dumps(d))
    with pytest.raises(errors.VerificationError) as e:
        clamber.Plan.load(tmp_path / "broken.json").verify()
    assert e.value.rule in ("step", "infeasible", "statics") and e.value.motion == 3
    assert isinstance(e.value, clamber.ClamberError) and not isinstance(e.value, ValueError)


def test_verify_against_a_changed_problem(paper1_plan):
    problem = paper1_plan.problem
    holds = problem.terrain.holds.copy()
    used = paper1_plan.stances[4][paper1_plan.stances[4] >= 0][-1]
    index = list(problem.terrain.ids).index(used)
    holds[index, 0] += 0.05  # a hold of the plan is not where the map said
    moved = problem.replace(terrain=problem.terrain.replace(holds=holds))
    with pytest.raises(errors.VerificationError):
        paper1_plan.verify(problem=moved)
    assert paper1_plan.verify(problem=problem, reference=True)["motions"] == len(paper1_plan)
    with pytest.raises(TypeError):
        paper1_plan.verify(problem="paper-1")


def test_rendering(tmp_path, paper1_plan):
    svg = paper1_plan.svg()
    assert svg.startswith("<svg")
    html = paper1_plan.html()
    assert html.lstrip().lower().startswith("<!doctype html")
    assert paper1_plan.animation(seconds=5.0).startswith("<svg")
    frame = paper1_plan._repr_html_()
    assert frame.startswith("<iframe srcdoc=") and "&quot;" in frame
    paper1_plan.render(tmp_path / "p.svg")
    paper1_plan.render(tmp_path / "p.html")
    assert (tmp_path / "p.svg").read_text() == svg and (tmp_path / "p.html").read_text() == html
    with pytest.raises(errors.InputError, match="svg or .html"):
        paper1_plan.render(tmp_path / "p.png")
    with pytest.raises(errors.RenderError):
        paper1_plan.animation(seconds=-1.0)
    with pytest.raises(errors.RenderError):
        clamber.plan("symmetric").animation()


def test_progress_callback_hears_of_the_run_and_can_cancel_it():
    events = []
    plan = clamber.plan("wall-3m", progress=events.append)
    assert plan.found
    if events:
        assert set(events[0]) == {"elapsed_s", "plans", "best_motions", "height_m", "climb_motions"}
    # A 48 m wall plans in about 1.5 s (the shipped 12 m wall in under 0.5 s, too quick to cancel reliably).
    tall = clamber.wall_problem(height=48.0, seed=1)
    started = time.monotonic()
    cancelled = clamber.plan(tall, progress=lambda e: e["elapsed_s"] < 0.3)
    assert cancelled.status == "cancelled" and cancelled.reason == "cancelled"
    assert time.monotonic() - started < 1.5


def test_progress_callback_that_raises_stops_the_run():
    def fail(_event):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        clamber.plan(clamber.wall_problem(height=48.0, seed=1), progress=fail)


def test_anytime_improvements_reach_the_callback():
    events = []
    plan = clamber.plan("paper-3", anytime=3, progress=events.append)
    assert plan.found
    assert events and events[-1]["plans"] >= 1 and events[-1]["best_motions"] >= len(plan)


@pytest.mark.skipif(not hasattr(signal, "SIGINT"), reason="needs SIGINT")
def test_ctrl_c_cancels_a_tall_wall_plan_promptly():
    fired = {}
    tall = clamber.wall_problem(height=48.0, seed=1)  # about 1.5 s to plan

    def interrupt():
        time.sleep(0.5)
        fired["at"] = time.monotonic()
        os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=interrupt).start()
    with pytest.raises(clamber.Cancelled) as e:
        clamber.plan(tall)
    latency = time.monotonic() - fired["at"]
    assert latency < 0.5, latency
    assert isinstance(e.value, KeyboardInterrupt)
    assert e.value.plan.status == "cancelled"


def test_planning_releases_the_interpreter():
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            time.sleep(0.005)

    counter = threading.Thread(target=count)
    counter.start()
    clamber.plan("paper-3", planner="fuzzy-msp")
    done.set()
    counter.join()
    assert len(ticks) > 10


def test_replan_after_a_hold_is_gone(wall3m_plan):
    plan, at = wall3m_plan, 10
    held = set(plan.stances[at - 1]) | set(plan.stances[at])
    goal = plan.problem.goal_hold
    hold = next(int(h) for row in plan.stances[at : at + 5] for h in row if h >= 0 and h not in held and h != goal)
    new = plan.replan(at, without=[hold])
    assert new.found and new.verify()["motions"] == len(new)
    assert hold not in new.problem.terrain.ids
    np.testing.assert_array_equal(new.problem.start_config, plan.ends[at - 1])
    assert new.notes[0].startswith("replanned from motion 10: ")
    how = new.notes[0].split(": ")[1].split(",")[0].split(" (")[0]
    assert how in ("substituted", "rejoined", "bridged", "replanned"), new.notes[0]
    assert ("(joining the plan at its motion" in new.notes[0]) == (how != "replanned"), new.notes[0]
    moved = plan.replan(at, moved={hold: tuple(plan.problem.terrain.holds[list(plan.problem.terrain.ids).index(hold), :2] + 0.03)})
    assert moved.found and moved.verify()
    # A microsecond of effort for a detour: the rest is planned again, and verifies.
    capped = plan.replan(at, without=[hold], repair_max_effort_s=1e-6)
    assert capped.found and capped.verify()
    assert not capped.notes[0].startswith("replanned from motion 10: rejoined"), capped.notes[0]


def test_replan_bad_input(wall3m_plan):
    plan = wall3m_plan
    with pytest.raises(errors.InputError) as e:
        plan.replan(len(plan))
    assert e.value.field == "at"
    with pytest.raises(errors.InputError, match="99999"):
        plan.replan(3, without=[99999])
    with pytest.raises(errors.InputError, match="goal"):
        plan.replan(3, without=[plan.problem.goal_hold])
    with pytest.raises(errors.InputError, match="moved"):
        plan.replan(3, moved={5: (float("nan"), 0.0)})
    with pytest.raises(errors.InputError, match="both removed and moved") as e:
        h = next(int(i) for i in plan.problem.terrain.ids if i != plan.problem.goal_hold)
        plan.replan(3, without=[h], moved={h: (0.5, 0.5)})
    assert e.value.field == "moved"
    with pytest.raises(errors.InputError, match="time_limit"):
        plan.replan(3, time_limit=-1.0)
    with pytest.raises(errors.InputError, match="repair_max_effort_s"):
        plan.replan(3, repair_max_effort_s=0.0)
    with pytest.raises(errors.InputError, match="plan"):
        clamber.plan("symmetric").replan(0)
