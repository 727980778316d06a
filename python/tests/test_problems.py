"""Problems, robots, terrains and the generators: building, files, validation, bad input."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

import clamber
from clamber import errors

from conftest import FIXTURES


def test_shipped_problems_lists_the_papers_and_walls():
    names = clamber.shipped_problems()
    assert names[:4] == ["paper-1", "paper-2", "paper-3", "paper-4"]
    assert "wall-12m" in names


def test_shipped_problem_has_its_fields():
    p = clamber.Problem.shipped("paper-1")
    assert p.name == "paper-1"
    assert p.robot.name == "LEMUR IIb"
    assert p.start_stance == (0, 1, 2, 3)
    assert isinstance(p.goal_hold, int) and p.goal_hold in p.terrain.ids
    assert p.start_config.shape == (11,)
    assert len(p.terrain) == p.terrain.holds.shape[0] == p.terrain.ids.shape[0]


def test_unknown_shipped_problem_names_the_shipped_ones():
    with pytest.raises(errors.ProblemError) as e:
        clamber.Problem.shipped("paper-9")
    assert "paper-1" in str(e.value) and isinstance(e.value, ValueError)


def test_load_equals_shipped():
    assert clamber.Problem.load(FIXTURES / "problems" / "paper-2.ron") == clamber.Problem.shipped("paper-2")


def test_load_missing_file_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError) as e:
        clamber.Problem.load(tmp_path / "none.ron")
    assert isinstance(e.value, clamber.ClamberError)
    assert e.value.path.endswith("none.ron")


def test_load_malformed_file_names_the_file(tmp_path):
    bad = tmp_path / "bad.ron"
    bad.write_text("(name: \"x\", robot: ")
    with pytest.raises(errors.ProblemError) as e:
        clamber.Problem.load(bad)
    assert e.value.where.endswith("bad.ron")


def test_load_unknown_extension(tmp_path):
    bad = tmp_path / "problem.txt"
    bad.write_text("{}")
    with pytest.raises(errors.ProblemError, match="unknown file format"):
        clamber.Problem.load(bad)


def test_open_takes_a_name_or_a_path():
    assert clamber.Problem.open("paper-3") == clamber.Problem.open(FIXTURES / "problems" / "paper-3.ron")
    with pytest.raises(errors.ProblemError):
        clamber.Problem.open("no-such-problem")


def test_a_plan_file_loads_as_the_problem_it_records(tmp_path):
    problem = clamber.Problem.shipped("paper-4")
    clamber.plan(problem).save(tmp_path / "plan.json")
    assert clamber.Problem.load(tmp_path / "plan.json") == problem
    assert clamber.Problem.open(tmp_path / "plan.json") == problem


@pytest.mark.parametrize("ext", ["ron", "json"])
def test_save_and_load_round_trip(tmp_path, ext):
    p = clamber.Problem.shipped("demo")
    path = tmp_path / f"demo.{ext}"
    p.save(path)
    assert clamber.Problem.load(path) == p


def test_save_into_missing_directory_is_a_file_error(tmp_path):
    with pytest.raises(errors.FileError):
        clamber.Problem.shipped("demo").save(tmp_path / "no" / "such" / "dir.ron")


def test_dict_round_trip_and_bad_dict():
    p = clamber.Problem.shipped("paper-4")
    d = p.to_dict()
    assert d["goal_hold"] == p.goal_hold
    assert clamber.Problem.from_dict(d) == p
    del d["goal_hold"]
    with pytest.raises(errors.InputError, match="goal_hold"):
        clamber.Problem.from_dict(d)


def test_problem_from_python_values_equals_the_shipped_one():
    shipped = clamber.Problem.shipped("paper-1")
    t = shipped.terrain
    terrain = clamber.Terrain(np.asarray(t.holds), incline_deg=t.incline_deg, friction=t.friction, ids=list(t.ids))
    p = clamber.Problem(
        clamber.Robot(),
        terrain,
        start_stance=[0, 1, 2, 3],
        goal_hold=shipped.goal_hold,
        start_config=list(shipped.start_config),
        name="paper-1",
    )
    assert p == shipped
    plan = clamber.plan(p)
    assert plan.found and plan.verify()["motions"] == len(plan)


def test_problem_rejects_a_start_stance_of_three_holds():
    p = clamber.Problem.shipped("paper-1")
    with pytest.raises(ValueError):
        p.replace(start_stance=[0, 1, 2, None])
    with pytest.raises(errors.InputError, match="start_stance"):
        p.replace(start_stance=[0, 1, 2])
    with pytest.raises(errors.InputError, match="start_stance"):
        p.replace(start_stance=[0, 1, 2, -4])


def test_problem_rejects_a_goal_off_the_terrain():
    p = clamber.Problem.shipped("paper-1")
    with pytest.raises(errors.ProblemError):
        p.replace(goal_hold=999)
    with pytest.raises(errors.InputError, match="goal_hold"):
        p.replace(goal_hold=-1)


def test_problem_rejects_an_infeasible_start_configuration():
    p = clamber.Problem.shipped("paper-1")
    config = list(p.start_config)
    config[0] += 0.5  # the chassis far from its hands
    with pytest.raises(errors.ProblemError):
        p.replace(start_config=config)
    with pytest.raises(errors.ProblemError):
        p.replace(start_config=config[:5])


def test_problem_replace_keeps_the_rest():
    p = clamber.Problem.shipped("paper-1")
    q = p.replace(name="renamed")
    assert q.name == "renamed" and q.goal_hold == p.goal_hold and q != p


def test_problem_svg():
    p = clamber.Problem.shipped("paper-1")
    svg = p.svg()
    assert svg.startswith("<svg") and svg == p._repr_svg_()


def test_robot_defaults_are_lemur2b():
    r = clamber.Robot()
    assert r == clamber.Robot.lemur2b()
    assert r.link_lengths == [0.2, 0.2] and r.torque_limits == [8.0, 8.0]
    assert math.isclose(r.total_mass, r.chassis_mass + 8 * r.link_mass)
    heavier = clamber.Robot(link_mass=0.5)
    assert heavier.link_mass == 0.5 and heavier != r
    assert r.replace(link_mass=0.5) == heavier


def test_robot_bad_values_name_the_field():
    with pytest.raises(errors.ProblemError) as e:
        clamber.Robot(link_mass=-1.0)
    assert e.value.field == "link_mass"
    with pytest.raises(errors.InputError) as e:
        clamber.Robot(link_mas=0.3)
    assert e.value.field == "link_mas"
    with pytest.raises(errors.InputError):
        clamber.Robot(link_lengths="long")


def test_robot_files(tmp_path):
    r = clamber.Robot(name="heavy", chassis_mass=5.0)
    r.save(tmp_path / "heavy.ron")
    assert clamber.Robot.load(tmp_path / "heavy.ron") == r
    assert clamber.Robot.load(FIXTURES / "robots" / "lemur2b.ron") == clamber.Robot()
    assert r.to_dict()["chassis_mass"] == 5.0
    with pytest.raises(FileNotFoundError):
        clamber.Robot.load(tmp_path / "none.ron")


def test_terrain_from_numpy():
    holds = np.array([[0.0, 0.0, 90.0], [0.3, 0.1, 80.0], [-0.2, 0.5, 100.0]])
    t = clamber.Terrain(holds, incline_deg=70.0, friction=0.6)
    assert len(t) == 3 and t.holds.shape == (3, 3)
    np.testing.assert_allclose(t.holds, holds)
    assert list(t.ids) == [0, 1, 2]
    assert t.to_dict()["friction"] == 0.6
    assert t.replace(friction=0.7).friction == 0.7


def test_terrain_bad_arrays():
    with pytest.raises(errors.InputError, match="holds"):
        clamber.Terrain(np.zeros((4, 2)))
    with pytest.raises(errors.InputError, match="holds"):
        clamber.Terrain(np.zeros(4))
    with pytest.raises(errors.InputError, match="holds"):
        clamber.Terrain([["a", "b", "c"]])
    with pytest.raises(errors.InputError, match="ids"):
        clamber.Terrain(np.zeros((2, 3)), ids=[0])
    with pytest.raises(errors.InputError, match="ids"):
        clamber.Terrain([[0, 0, 90], [1, 0, 90]], ids=[0, -1])


def test_terrain_bad_values():
    with pytest.raises(errors.ProblemError):
        clamber.Terrain([[0, 0, 90]], friction=-1.0)
    with pytest.raises(errors.ProblemError):
        clamber.Terrain([[float("nan"), 0, 90]])
    with pytest.raises(errors.ProblemError):
        clamber.Terrain([[0, 0, 90], [1, 0, 90]], ids=[5, 5])


def test_terrain_files(tmp_path):
    t = clamber.Problem.shipped("paper-1").terrain
    t.save(tmp_path / "t.json")
    assert clamber.Terrain.load(tmp_path / "t.json") == t
    with pytest.raises(FileNotFoundError):
        clamber.Terrain.load(tmp_path / "none.json")


def test_random_problem_is_seeded():
    a = clamber.random_problem(seed=4, holds=25)
    assert a == clamber.random_problem(seed=4, holds=25)
    assert a != clamber.random_problem(seed=5, holds=25)
    assert len(a.terrain) == 25


def test_random_problem_with_steps():
    p = clamber.random_problem(seed=1, steps=2, holds=20)
    plan = clamber.plan(p)
    assert plan.found and len(plan) >= 2


def test_random_problem_with_steps_stops_at_its_time_limit():
    # A recipe of tools/sweep.py whose exhaustive search takes minutes.
    slow = dict(holds=21, width=0.85, height=0.96, min_spacing=0.16, normal_spread_deg=23.0)
    t = time.monotonic()
    with pytest.raises(errors.Stopped, match="seed 3127"):
        clamber.random_problem(seed=3127, steps=8, tries=10, budget=50_000, time_limit=0.3, **slow)
    assert time.monotonic() - t < 10
    with pytest.raises(errors.InputError) as e:
        clamber.random_problem(steps=4, time_limit=0)
    assert e.value.field == "time_limit"
    # A limit that does not run out changes nothing.
    assert clamber.random_problem(seed=1, steps=2, holds=20, time_limit=3600) == clamber.random_problem(
        seed=1, steps=2, holds=20
    )


def test_random_problem_bad_parameters():
    with pytest.raises(errors.InputError) as e:
        clamber.random_problem(holds=1)
    assert e.value.field == "holds"
    with pytest.raises(errors.InputError, match="holdz"):
        clamber.random_problem(holdz=20)
    with pytest.raises(errors.InputError, match="steps"):
        clamber.random_problem(steps=3)


def test_wall_problem():
    w = clamber.wall_problem(seed=2, height=2.0, route_rung=0.2)
    assert w == clamber.wall_problem(seed=2, height=2.0, route_rung=0.2)
    top = max(w.terrain.holds[:, 1])
    assert top > 2.0
    with pytest.raises(errors.InputError):
        clamber.wall_problem(width=0.1)
    # No random holds and no route: only the start's holds, so no goal above them.
    with pytest.raises(errors.InputError, match="above 0"):
        clamber.wall_problem(density=0.0)
    assert clamber.wall_problem(seed=2, height=1.0, density=0.0, route_rung=0.2).terrain.holds.shape[0] > 4
    with pytest.raises(errors.InputError, match="dencity"):
        clamber.wall_problem(dencity=3)


def test_robot_getters_match_its_file():
    r = clamber.Robot.lemur2b()
    d = r.to_dict()
    for field in ["chassis_radius", "hip_angles_deg", "link_radius", "hip_limits_deg", "elbow_limits_deg"]:
        assert getattr(r, field) == d[field], field
    assert math.isclose(r.max_reach, sum(r.link_lengths))
