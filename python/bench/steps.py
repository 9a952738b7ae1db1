"""Steps per second: a Gymnasium-API Python environment trained through the friq package
(in process) against the same environment over the process protocol
(`environment process "CMD"`), in the same run.

    python python/bench/steps.py [--repeat 3]

Both sides train the same seed on the same environment class with the same seeds, so they
learn the same rule-base (checked); the figure is environment steps over wall time, the best
of `--repeat` runs. `--serve` makes this script the process environment: it speaks friq's JSON
Lines protocol (README "Environment protocol") around the same class.
"""

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

from envs import CORRIDOR_FRB, Corridor  # noqa: E402


def serve():
    """The process side: friq's protocol around a Corridor."""
    env = Corridor()
    out = sys.stdout
    for line in sys.stdin:
        request = json.loads(line)
        op = request["op"]
        if op == "spec":
            reply = {"observation": {"dims": 1, "names": ["x"]}, "action": {"values": [-1, 0, 1]}}
        elif op == "reset":
            obs, _ = env.reset(seed=request["seed"])
            reply = {"obs": obs}
        elif op == "step":
            obs, reward, terminated, truncated, _ = env.step(request["action"])
            reply = {"obs": obs, "reward": reward, "terminated": terminated, "truncated": truncated}
        else:
            break
        out.write(json.dumps(reply) + "\n")
        out.flush()


def steps_of(log: Path) -> int:
    rows = log.read_text().splitlines()[1:]
    return sum(int(r.split(",")[1]) for r in rows)


def timed(train, out: Path):
    start = time.perf_counter()
    learned = train(out)
    seconds = time.perf_counter() - start
    steps = steps_of(out.with_name(out.stem + ".log.csv"))
    return learned, steps, seconds


def main():
    import warnings

    import friq

    # Both sides run all their episodes on purpose (the stop window is longer than the run).
    warnings.simplefilter("ignore", friq.NotSolvedWarning)

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--episodes", type=int, default=2000)
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix="friq-bench-"))
    settings = {"max_episodes": args.episodes, "stop_window": args.episodes + 1}
    seed_in_process = friq.parse(CORRIDOR_FRB, "corridor.frb")
    command = f'environment process "{sys.executable} {Path(__file__).resolve()} --serve"'
    process_text = CORRIDOR_FRB.replace('rulebase "corridor"\n', f'rulebase "corridor"\n{command}\n')
    (work / "corridor-process.frb").write_text(process_text)
    seed_process = friq.load(work / "corridor-process.frb")
    sides = {
        "package (in process)": lambda out: friq.train(
            seed_in_process, env=Corridor(), settings=settings, out=out
        ),
        "process protocol": lambda out: friq.train(seed_process, settings=settings, out=out),
    }
    best = {}
    learned = {}
    for i in range(args.repeat):
        for name, train in list(sides.items()):
            try:
                rb, steps, seconds = timed(train, work / f"{i}-{len(best)}.frb")
            except friq.FriqError as e:
                print(f"{name}: not measured: {str(e).splitlines()[0]}")
                del sides[name]
                continue
            learned[name] = [str(r) for r in rb.rules]
            rate = steps / seconds
            if rate > best.get(name, (0, 0, 0))[0]:
                best[name] = (rate, steps, seconds)
    same = len({tuple(v) for v in learned.values()}) == 1
    print(f"corridor, {args.episodes} episodes, best of {args.repeat}; same rules learned: {same}")
    print("| side | steps | seconds | steps/s |")
    print("|---|--:|--:|--:|")
    for name, (rate, steps, seconds) in best.items():
        print(f"| {name} | {steps} | {seconds:.3f} | {rate:,.0f} |")
    if "process protocol" in best:
        base = best["process protocol"][0]
        print(f"in process / process: {best['package (in process)'][0] / base:.1f}x")


if __name__ == "__main__":
    if "--serve" in sys.argv:
        serve()
    else:
        main()
