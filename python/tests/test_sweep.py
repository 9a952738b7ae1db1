"""`friq.sweep`, `friq.evaluate` and `friq.reduce` in process, on a process pool and on Ray
(`friq.ray.Executor`): the same seeds give the same figures and rules wherever the work ran;
each run of a sweep is the train, reduce and evaluate it stands for."""

import concurrent.futures
import json
import multiprocessing
import os
import subprocess
import time
import warnings
from pathlib import Path

import friq
import friq.ray
import pytest
import ray

from envs import CORRIDOR_FRB, Corridor

TESTS = Path(__file__).resolve().parent


def pool():
    """Two worker processes, spawned: a forked child of a process whose thread pool runs
    would inherit that pool's locks without its threads."""
    return concurrent.futures.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn"))


def figures(runs):
    """The runs without their CPU seconds, the one figure that depends on where they ran."""
    return [{k: v for k, v in r.items() if k != "cpu_seconds"} for r in runs]


@pytest.fixture(scope="module")
def corridor():
    return friq.parse(CORRIDOR_FRB, "corridor.frb")


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray instance of 2 CPUs whose workers import the tests' environments."""
    ray.init(
        num_cpus=2,
        include_dashboard=False,
        runtime_env={"env_vars": {"PYTHONPATH": os.pathsep.join([str(TESTS), os.environ.get("PYTHONPATH", "")])}},
    )
    yield
    ray.shutdown()


@pytest.fixture(scope="module")
def in_process(corridor):
    return friq.sweep(corridor, env=Corridor, seeds=[0, 1], settings={"alpha": [0.5, 0.3]})


def test_a_run_is_train_reduce_and_evaluate(corridor, in_process):
    assert [(r["seed"], r["settings"]) for r in in_process] == [
        (0, {"alpha": 0.5}),
        (0, {"alpha": 0.3}),
        (1, {"alpha": 0.5}),
        (1, {"alpha": 0.3}),
    ]
    run = in_process[3]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        learned = friq.train(corridor, env=Corridor(), seed=1, settings={"alpha": 0.3})
        reduced = friq.reduce(learned, env=Corridor(), settings={"alpha": 0.3})
        # A Python environment is never taken to start in one state: `report_episodes` starts.
        judged = friq.evaluate(reduced, env=Corridor(), episodes=100, seed=friq._sweep.JUDGE_SEED)
    assert run["name"] == "seed-1-alpha-0.3"
    assert (run["episodes"], run["stop_test_held"]) == (learned.episodes, learned.stop_test_held)
    assert run["rules_learned"] == len(learned) and run["rules_reduced"] == len(reduced)
    assert (run["judged_episodes"], run["successes"]) == (100, judged["successes"])
    assert run["success_rate"] == judged["success_rate"]
    assert run["mean_reward"] == judged["rewards"]["mean"]
    assert run["success_interval"] == tuple(judged["interval"])
    assert run["cpu_seconds"] > 0


def test_without_extract_the_learned_base_is_judged(corridor, in_process):
    learned_only = friq.sweep(corridor, env=Corridor, seeds=[1], settings={"alpha": 0.3}, extract=False)
    assert learned_only[0]["rules_reduced"] is None
    assert learned_only[0]["rules_learned"] == in_process[3]["rules_learned"]


@pytest.mark.parametrize(
    "seed, settings",
    [
        # A fixed start: one judged episode. Random starts: `report_episodes` of them.
        ("cartpole.frb", ["max_episodes=4", "gamma=0.9,0.8"]),
        ("cartpole-robust.frb", ["max_episodes=3", "report_episodes=5"]),
    ],
)
@pytest.mark.parametrize("extract", [False, True])
def test_a_sweep_gives_the_runs_of_friq_sweep_s_summary(cli, tmp_path, seed, settings, extract):
    path = TESTS.parents[1] / "rulebases" / seed
    sets = [a for s in settings for a in ("--set", s)]
    cli("sweep", path, "--seeds", "1..2", *sets, *(["--extract"] if extract else []), "-q", "-o", tmp_path, ok=(0, 2))
    values = {n: [float(x) for x in v.split(",")] for n, v in (s.split("=") for s in settings)}
    runs = friq.sweep(friq.load(path), seeds=[1, 2], settings=values, extract=extract)
    summary = json.loads((tmp_path / "summary.json").read_text())["runs"]
    for r in summary:
        r["success_interval"] = tuple(r["success_interval"])
    # The command line's order: the settings' values outermost; Python's: the seeds.
    by_name = {r["name"]: r for r in summary}
    assert len(by_name) == len(runs) and {r["name"] for r in runs} == set(by_name)
    assert {r["judged_episodes"] for r in runs} == ({1} if seed == "cartpole.frb" else {5})
    for run in runs:
        cli_run = by_name[run["name"]]
        assert set(run) == set(cli_run) - {"key"}
        assert figures([run]) == figures([{k: v for k, v in cli_run.items() if k != "key"}])


@pytest.mark.parametrize(
    "settings, message",
    [
        ({"seed": [5, 6]}, "a sweep sets `seed` from its seeds"),
        ({"agents": [1, 1]}, "`agents` has the value 1 twice"),
        ({"alpha": [0.5, 2]}, "`alpha` must be in (0, 1], got 2"),
    ],
)
def test_settings_friq_sweep_refuses_are_refused_with_its_message(friq_bin, settings, message):
    path = TESTS.parents[1] / "rulebases" / "cartpole-robust.frb"
    (name, values), = settings.items()
    sets = f"{name}={','.join(map(str, values))}"
    done = subprocess.run([friq_bin, "sweep", path, "--seeds", "1", "--set", sets, "-o", "unused"], capture_output=True, text=True)
    assert done.returncode != 0 and message in done.stderr
    with pytest.raises(friq.FriqValueError) as e:
        friq.sweep(friq.load(path), seeds=[1], settings=settings, extract=False)
    assert str(e.value).splitlines()[0] == message
    assert isinstance(e.value, ValueError)


@pytest.mark.parametrize(
    "arguments, error, message",
    [
        ({"seeds": [-1]}, ValueError, "`seeds` must be from 0 to 2^53, got -1"),
        ({"seeds": [2**53 + 1]}, ValueError, "`seeds` must be from 0 to 2^53, got 9007199254740993"),
        ({"seeds": "12"}, TypeError, "`seeds` must be an iterable of ints"),
        ({"seeds": [1.7]}, TypeError, "`seeds` must be a whole number (an int), got 1.7 (float)"),
        ({"seeds": [1], "judge_seed": -5}, ValueError, "`judge_seed` must be from 0 to 2^53, got -5"),
        ({"seeds": [1], "executor": 42}, TypeError, "`executor` must be a `concurrent.futures.Executor`"),
        ({}, TypeError, "friq.sweep() needs `seeds`, the training seeds: e.g. `seeds=range(1, 11)`"),
        ({"seeds": []}, ValueError, "`seeds` is empty: give at least one training seed, e.g. `seeds=range(1, 11)`"),
        ({"seeds": range(0)}, ValueError, "`seeds` is empty"),
        ({"seeds": [3, 1, 3]}, ValueError, "seed 3 is in `seeds` twice: its runs would be the same runs again; give each seed once"),
    ],
)
def test_sweep_arguments_are_checked_by_name(corridor, arguments, error, message):
    with pytest.raises(error) as e:
        friq.sweep(corridor, env=Corridor, extract=False, **arguments)
    assert str(e.value).startswith(message)


@pytest.mark.parametrize(
    "arguments, error, message",
    [
        ({"episodes": -1}, ValueError, "`episodes` must be at least 1, got -1"),
        ({"episodes": 0}, ValueError, "`episodes` must be at least 1, got 0"),
        ({"episodes": 2.5}, TypeError, "`episodes` must be a whole number (an int), got 2.5 (float)"),
        ({"seed": -1}, ValueError, "`seed` must be from 0 to 2^53, got -1"),
        ({"executor": 42}, TypeError, "`executor` must be a `concurrent.futures.Executor`"),
    ],
)
def test_evaluate_arguments_are_checked_by_name(learned, arguments, error, message):
    with pytest.raises(error) as e:
        friq.evaluate(learned, env=Corridor, **arguments)
    assert str(e.value).startswith(message)


def test_reduce_refuses_an_executor_without_submit(learned):
    with pytest.raises(TypeError, match="`executor` must be a `concurrent.futures.Executor`"):
        friq.reduce(learned, env=Corridor, strategy="min-q", executor="threads")


def test_a_process_pool_gives_the_same_figures(corridor, in_process):
    with pool() as workers:
        pooled = friq.sweep(corridor, env=Corridor, seeds=[0, 1], settings={"alpha": [0.5, 0.3]}, executor=workers)
    assert figures(pooled) == figures(in_process)


def test_ray_tasks_and_actors_give_the_same_figures(corridor, in_process, local_ray):
    on_tasks = friq.sweep(corridor, env=Corridor, seeds=[0, 1], settings={"alpha": [0.5, 0.3]}, executor=friq.ray.Executor())
    actors = friq.ray.Executor(actors=2)
    on_actors = friq.sweep(corridor, env=Corridor, seeds=[0, 1], settings={"alpha": [0.5, 0.3]}, executor=actors)
    actors.shutdown()
    assert figures(on_tasks) == figures(in_process)
    assert figures(on_actors) == figures(in_process)


def test_the_ray_executor_is_a_futures_executor(local_ray):
    executor = friq.ray.Executor()
    assert isinstance(executor, concurrent.futures.Executor)
    assert executor.max_workers == 2
    assert list(executor.map(pow, [2, 3], [3, 2])) == [8, 9]
    executor.shutdown()
    with pytest.raises(RuntimeError, match="after `shutdown`"):
        executor.submit(pow, 2, 2)


def test_ray_shutdown_waits_for_the_submitted_work_and_frees_the_actors_cpus(local_ray):
    actors = friq.ray.Executor(actors=2)
    futures = [actors.submit(time.sleep, 1) for _ in range(3)]
    actors.shutdown(wait=True)
    assert all(f.done() for f in futures)
    assert [f.result() for f in futures] == [None] * 3
    # Both CPUs are free again: a task-mode executor's work runs.
    assert friq.ray.Executor().submit(pow, 2, 3).result(timeout=60) == 8


def test_ray_shutdown_without_wait_kills_the_actors_at_once(local_ray):
    actors = friq.ray.Executor(actors=1)
    future = actors.submit(time.sleep, 30)
    actors.shutdown(wait=False)
    with pytest.raises(ray.exceptions.RayActorError):
        future.result(timeout=60)


def test_an_environment_object_is_refused_with_an_executor(corridor):
    with pytest.raises(TypeError, match="cannot be shared by an executor's workers"):
        with concurrent.futures.ThreadPoolExecutor(1) as threads:
            friq.sweep(corridor, env=Corridor(), seeds=[0], executor=threads)


@pytest.fixture(scope="module")
def learned(corridor):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return friq.train(corridor, env=Corridor(), seed=0)


def test_evaluate_split_over_workers_gives_the_figures_of_one_process(learned, local_ray):
    alone = friq.evaluate(learned, env=Corridor(), episodes=25, seed=4)
    with pool() as workers:
        pooled = friq.evaluate(learned, env=Corridor, episodes=25, seed=4, executor=workers)
    on_ray = friq.evaluate(learned, env=Corridor, episodes=25, seed=4, executor=friq.ray.Executor())
    # Three parts on threads: how the starts are split changes nothing.
    with concurrent.futures.ThreadPoolExecutor(3) as threads:
        on_threads = friq.evaluate(learned, env=Corridor, episodes=25, seed=4, executor=threads)
    assert pooled == alone and on_ray == alone and on_threads == alone
    assert 0 < alone["successes"] <= 25


class Counting(concurrent.futures.ThreadPoolExecutor):
    """Threads that count what was submitted to them."""

    def __init__(self, workers):
        super().__init__(workers)
        self.submitted = 0

    def submit(self, fn, /, *args, **kwargs):
        self.submitted += 1
        return super().submit(fn, *args, **kwargs)


@pytest.mark.parametrize("strategy", ["min-q", "half-group-removal", "forward-selection"])
def test_reduce_judged_on_workers_gives_the_rules_of_one_process(learned, local_ray, strategy):
    settings = {"reduction_episodes": 8}
    alone = friq.reduce(learned, env=Corridor, strategy=strategy, settings=settings)
    assert len(alone) < len(learned)
    with Counting(2) as threads:
        on_threads = friq.reduce(learned, env=Corridor, strategy=strategy, settings=settings, executor=threads)
    # Every candidate's 8 starts went to the workers, in two parts.
    assert threads.submitted >= 2 and threads.submitted % 2 == 0
    with pool() as workers:
        pooled = friq.reduce(learned, env=Corridor, strategy=strategy, settings=settings, executor=workers)
    on_ray = friq.reduce(
        learned, env=Corridor, strategy=strategy, settings=settings, executor=friq.ray.Executor(actors=2)
    )
    assert on_threads.to_frb() == pooled.to_frb() == on_ray.to_frb() == alone.to_frb()


def test_a_judge_that_fails_names_the_worker_s_exception(learned):
    class Broken(Corridor):
        def step(self, action):
            raise RuntimeError("the plant is down")

    with concurrent.futures.ThreadPoolExecutor(2) as threads:
        with pytest.raises(friq.FriqError, match="judging a candidate on the executor failed") as e:
            friq.reduce(learned, env=Broken, strategy="min-q", executor=threads)
    assert "the plant is down" in str(e.value.__cause__)


def test_reduce_refuses_an_environment_object_with_an_executor(learned):
    with pytest.raises(TypeError, match="cannot be shared by an executor's workers"):
        with concurrent.futures.ThreadPoolExecutor(1) as threads:
            friq.reduce(learned, env=Corridor(), strategy="min-q", executor=threads)


def test_the_parts_of_an_evaluation():
    from friq._judging import parts

    assert parts(5, 2) == [(0, 3), (3, 2)]
    assert parts(2, 8) == [(0, 1), (1, 1)]
    assert parts(7, 1) == [(0, 7)]
