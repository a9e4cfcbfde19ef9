#!/usr/bin/env python3
"""How long terminus takes to stop after SIGTERM, wherever the run is: radau5 on terminal
networks of 400 and 900 states (the Newton matrices' factorisations are the long part) and
ode4 on a diagram whose one block factors a dense 3000 x 3000 matrix. Each run gets SIGTERM
after several delays; the time to its exit, its exit code and its CSV are checked.

usage: interrupt_latency.py TERMINUS SOURCE_DIR
"""
import pathlib, shutil, signal, subprocess, sys, tempfile, time

NETWORK = """use "lib/znn.tdl"
A = (3 + sin(t)) * eye({n}) + cos(2*t) * ones({n}, {n}) / 30
X, E, J_E = znn(A, eye({n}), initial = zeros({n}, {n}), gain = 5, delta = 0.5)
log J_E
simulate stop = 10, solver = radau5
"""
DENSE = """A = (2 + sin(t)) * eye(3000) + ones(3000, 3000) / 3000
x = A \\ ones(3000, 1)
y = integrator(x(1), initial = 0)
log y
simulate stop = 1, solver = ode4, step = 0.01
"""
DELAYS = [3, 7.3, 12.1, 18.7, 25.2]


def main():
    terminus, source = sys.argv[1], pathlib.Path(sys.argv[2])
    work = pathlib.Path(tempfile.mkdtemp(prefix="terminus-interrupt-"))
    shutil.copytree(source / "diagrams" / "lib", work / "lib")
    cases = {"radau5, 400 states (20 x 20 inverse)": NETWORK.format(n=20),
             "radau5, 900 states (30 x 30 inverse)": NETWORK.format(n=30),
             "ode4, dense 3000 x 3000 solve": DENSE}
    worst = 0.0
    for name, text in cases.items():
        diagram = work / "case.tdl"
        diagram.write_text(text)
        for delay in DELAYS:
            out = work / "out.csv"
            run = subprocess.Popen([terminus, "run", str(diagram), "--out", str(out)],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            time.sleep(delay)
            sent = time.monotonic()
            run.send_signal(signal.SIGTERM)
            err = run.communicate()[1]
            latency = time.monotonic() - sent
            rows = out.read_text().splitlines()
            complete = all(len(r.split(",")) == 2 for r in rows)
            where = next((l for l in err.splitlines() if "interrupted at" in l), "no message")
            print(f"{name}: SIGTERM after {delay:4.1f} s, exit {run.returncode} {latency:.3f} s later; "
                  f"{len(rows) - 1} rows, {'all complete' if complete else 'INCOMPLETE'}; {where}")
            worst = max(worst, latency)
    print(f"worst: {worst:.3f} s")
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
