#!/usr/bin/env python3
"""What model.run costs beyond the integration, for the paper's figure-2 network (ode4,
h = 1e-4, 10^5 steps): the run's own integration time (its summary's wall_time_s) against
the time model.run takes in Python, and against `terminus run` on the same diagram (its
summary's wall_time_s and the whole process). Five runs each, by turns; the medians.

usage: PYTHONPATH=build/python python_overhead.py TERMINUS SOURCE_DIR
"""
import json, pathlib, statistics, subprocess, sys, tempfile, time

import terminus


def main():
    cli, source = sys.argv[1], pathlib.Path(sys.argv[2])
    path = str(source / "diagrams" / "inverse_terminal.tdl")
    model = terminus.load(path)
    inner, outer, cli_inner, cli_outer = [], [], [], []
    with tempfile.TemporaryDirectory() as work:
        for _ in range(5):
            start = time.perf_counter()
            result = model.run()
            outer.append(time.perf_counter() - start)
            inner.append(result.summary["wall_time_s"])
            start = time.perf_counter()
            r = subprocess.run([cli, "run", path, "--json", "--out", f"{work}/run.csv"], capture_output=True, text=True, check=True)
            cli_outer.append(time.perf_counter() - start)
            cli_inner.append(json.loads(r.stdout)["wall_time_s"])
    m = statistics.median
    print(f"figure-2 network, ode4, h = 1e-4, {len(result.t)} samples; medians of 5 runs (s)")
    print(f"  model.run: {m(outer):.4f} in Python, {m(inner):.4f} integrating: overhead {100 * (m(outer) / m(inner) - 1):.2f}%")
    print(f"  terminus run: {m(cli_outer):.4f} the process, {m(cli_inner):.4f} integrating")
    print(f"  model.run against terminus run's integration: {100 * (m(outer) / m(cli_inner) - 1):+.2f}%")


if __name__ == "__main__":
    main()
