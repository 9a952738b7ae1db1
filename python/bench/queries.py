"""Batch queries against a Python loop over rows, in the same run.

    python python/bench/queries.py [--rows 20000] [--repeat 5]

For each rule-base, `rb.q_values(X)` and `rb.policy(X)` on an (n, d) array of random states
(one call, answered in Rust) against `[rb.q_values(x) for x in X]` and
`[rb.policy(x) for x in X]` (one call per row), the best of `--repeat` runs each; both give
the same numbers (checked). The figure is the loop's time over the batch's.
"""

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]


def best(f, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return min(times)


def states_for(rb, n, rng):
    """Random states spread over the rules' positions, padded by a fifth."""
    cols = []
    for k in range(len(rb.state_names)):
        values = [r.states[k] for r in rb.rules if r.states[k] is not None] or [0.0]
        lo, hi = min(values), max(values)
        pad = (hi - lo) * 0.2 or 1.0
        cols.append(rng.uniform(lo - pad, hi + pad, n))
    return np.column_stack(cols)


def rulebases(friq):
    """The README's Python example's 2-rule CartPole-v1 controller; the shipped cart-pole
    seed, the controller MIN_Q extracts from it and what training learns from it
    (`friq extract rulebases/cartpole.frb`)."""
    v1 = friq.load(ROOT / "python" / "examples" / "cartpole-v1.frb")
    v1 = friq.reduce(friq.train(v1, env="CartPole-v1"), env="CartPole-v1", strategy="forward-selection")
    seed = friq.load(ROOT / "rulebases" / "cartpole.frb")
    learned = friq.train(seed, seed=0)
    reduced = friq.reduce(learned, strategy="min-q")
    return [
        ("CartPole-v1 controller", v1),
        ("cart-pole, MIN_Q", reduced),
        ("cart-pole seed", seed),
        ("cart-pole, learned", learned),
    ]


def main():
    import friq

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=20000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    rng = np.random.default_rng(1)
    print(f"{args.rows} random states, best of {args.repeat}; seconds")
    print("| rule-base | rules | query | Python loop | batch | µs/row, loop | µs/row, batch | loop / batch |")
    print("|---|--:|---|--:|--:|--:|--:|--:|")
    for name, rb in rulebases(friq):
        X = states_for(rb, args.rows, rng)
        for query in ("q_values", "best_action", "policy"):
            f = getattr(rb, query)
            loop = np.array([f(x) for x in X])
            batch = f(X)
            batch = np.column_stack(batch) if query == "best_action" else batch
            if not np.array_equal(loop, batch):
                sys.exit(f"{name} {query}: the batch differs from the loop")
            t_loop = best(lambda: [f(x) for x in X], args.repeat)
            t_batch = best(lambda: f(X), args.repeat)
            print(
                f"| {name} | {len(rb)} | `{query}` | {t_loop:.4f} | {t_batch:.4f} | "
                f"{1e6 * t_loop / args.rows:.2f} | {1e6 * t_batch / args.rows:.2f} | {t_loop / t_batch:.1f}× |"
            )


if __name__ == "__main__":
    main()
