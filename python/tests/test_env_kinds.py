"""`env=` is a Gymnasium id, a class, a zero-argument creator or an object, in every function
that runs episodes: train, reduce, evaluate and report."""

import friq
import gymnasium
import pytest

from conftest import ROOT
from envs import CORRIDOR_FRB, Corridor

CARTPOLE_V1 = ROOT / "python" / "examples" / "cartpole-v1.frb"

# Gymnasium's Pendulum-v1, which friq does not build in: observation (cos θ, sin θ, θ'),
# action Box(-2, 2, (1,)).
PENDULUM_FRB = """\
rulebase "pendulum"
settings {
    alpha = 0.5
    gamma = 0.9
    dq_insert_above = 1
    dq_insert_below = -1
    stop_tolerance = 1
    max_steps = 200
    max_episodes = 2
    success_above = -2000
    seed = 0
    compat = clean
}
state cos { universe -1 .. 1 step 0.01
  scaling 1
  resolution 0.25
  term left = -1
  term right = 1 }
state sin { universe -1 .. 1 step 0.01
  scaling 1
  resolution 0.25
  term low = -1
  term high = 1 }
state spin { universe -8 .. 8 step 0.01
  scaling 0.1
  resolution 1
  term left = -8
  term right = 8 }
action torque { universe -2 .. 2 step 0.01
  scaling 1
  resolution 1
  term back = -2
  term none = 0
  term ahead = 2 }
if cos is left and sin is low and spin is left then back (q = 0)
if cos is right and sin is high and spin is right then ahead (q = 0)
"""


def rules(rb):
    return [(str(r), r.q) for r in rb.rules]


class Counted(Corridor):
    """A corridor class that counts its instances."""

    made = 0

    def __init__(self):
        super().__init__()
        Counted.made += 1


@pytest.fixture
def corridor():
    return friq.parse(CORRIDOR_FRB, "corridor.frb")


def test_a_class_a_creator_and_an_object_learn_alike(corridor):
    by_object = friq.train(corridor, env=Corridor(), seed=3)
    Counted.made = 0
    by_class = friq.train(corridor, env=Counted, seed=3)
    # One for learning, one of its own for the greedy run after it: never a copy.
    assert Counted.made == 2
    by_creator = friq.train(corridor, env=lambda: Corridor(), seed=3)
    assert rules(by_object) == rules(by_class) == rules(by_creator)
    # Reduction and evaluation take them too; trials run in parallel make their own objects.
    reduced = friq.reduce(by_object, env=Counted, strategy="half-group-removal")
    assert rules(reduced) == rules(friq.reduce(by_object, env=Corridor(), strategy="half-group-removal"))
    assert friq.evaluate(reduced, env=Counted, episodes=10) == friq.evaluate(reduced, env=Corridor(), episodes=10)


@pytest.mark.filterwarnings("ignore::friq.NotSolvedWarning")
def test_an_id_friq_does_not_build_in_is_gymnasium_make():
    seed = friq.parse(PENDULUM_FRB, "pendulum.frb")
    by_id = friq.train(seed, env="Pendulum-v1")
    by_object = friq.train(seed, env=gymnasium.make("Pendulum-v1"))
    assert len(by_id) > len(seed)
    assert rules(by_id) == rules(by_object)
    assert friq.evaluate(by_id, env="Pendulum-v1", episodes=3) == friq.evaluate(
        by_id, env=lambda: gymnasium.make("Pendulum-v1"), episodes=3
    )


@pytest.mark.filterwarnings("ignore::friq.NotSolvedWarning")
def test_a_built_in_id_runs_in_rust():
    """`CartPole-v1` is friq's Gymnasium-exact preset: no Python per step, the same rules."""
    seed = friq.load(CARTPOLE_V1)
    by_id = friq.train(seed, env="CartPole-v1", max_episodes=20, settings={"stop_window": 21})
    by_object = friq.train(seed, env=gymnasium.make("CartPole-v1"), max_episodes=20, settings={"stop_window": 21})
    assert by_id.environment == "CartPole-v1" and by_object.environment is None
    assert rules(by_id) == rules(by_object)


@pytest.mark.parametrize(
    "env, error, message",
    [
        (3, TypeError, "`env` must be an environment id .* got a `int`"),
        ("NoSuchTask-v0", friq.FriqError, r"making the environment failed: `make\('NoSuchTask-v0'\)` raised `NameNotFound`"),
    ],
)
def test_bad_envs(corridor, env, error, message):
    with pytest.raises(error, match=message):
        friq.train(corridor, env=env)


def test_report_judges_a_python_environment(corridor, tmp_path):
    learned = friq.train(corridor, env=Corridor(), seed=0)
    unjudged = open(friq.report(learned, tmp_path / "none")).read()
    assert "**Not judged**" in unjudged
    text = open(friq.report(learned, tmp_path / "env", env=Corridor)).read()
    assert "**Not judged**" not in text
    assert "- Success rate: " in text and "## Rule usage" in text



@pytest.mark.filterwarnings("ignore::friq.NotSolvedWarning")
def test_report_draws_the_surface_of_a_gymnasium_object(tmp_path):
    seed = friq.load(CARTPOLE_V1)
    learned = friq.train(seed, env=gymnasium.make("CartPole-v1"), max_episodes=20)
    text = open(friq.report(learned, tmp_path, env=gymnasium.make("CartPole-v1"))).read()
    assert "- Success rate: " in text and "## Rule usage" in text and "## Policy surface" in text
    assert (tmp_path / "surface.svg").is_file()
