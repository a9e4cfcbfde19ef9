#!/usr/bin/python3
"""radau5 with sparse Newton matrices (KLU, J by coloured tangent sweeps), in one run:

1. The stiff reaction-diffusion network of examples/sparse/reaction_diffusion.tdl at
   n = m^2 states: steps, time per step, time per factorisation (the run's factorisation
   seconds over its factorisations: E1, E2 and the coupled matrix alike), their ratio, and
   peak RSS; beside the dense Newton matrices where they still fit.
2. The terminal ZNN for a sparse M(t) x = b of examples/sparse/terminal_grid.tdl with 100 and
   400 unknowns: radau5 (rtol 1e-6, atol 1e-8) against ode4 at h = 1e-4, time and the
   largest |E|_F on [1, 2] (after settling).

Prints Markdown tables. usage: sparse_implicit.py TERMINUS SOURCE_DIR
"""
import csv, json, os, subprocess, sys, tempfile, time


terminus, source = sys.argv[1], sys.argv[2]


def run_rss(args):
    """Runs terminus and returns (JSON summary, wall s, peak RSS MB) from wait4."""
    begun = time.monotonic()
    with tempfile.TemporaryFile(mode="w+") as out:
        proc = subprocess.Popen([terminus, "run"] + args + ["--json"], stdout=out, stderr=subprocess.PIPE, text=True)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.monotonic() - begun
        out.seek(0)
        text = out.read()
    if status != 0:
        raise SystemExit(f"terminus {' '.join(args)} failed: {proc.stderr.read()}")
    return json.loads(text), wall, usage.ru_maxrss / 1024


rd = os.path.join(source, "examples/sparse/reaction_diffusion.tdl")
print("| n | Newton matrices | steps | factorisations | s per step | s per factorisation | ratio | run s | peak RSS MB |")
print("|---|---|---|---|---|---|---|---|---|")
cases = [(30, "dense"), (30, "sparse"), (40, "dense"), (40, "sparse"), (100, "sparse"), (316, "sparse")]
for m, form in cases:
    j, wall, rss = run_rss([rd, "--set", f"m={m}", "--sparse-newton-from", "0" if form == "dense" else "100"])
    s = j["statistics"]
    per_step = j["wall_time_s"] / s["steps"]
    per_factor = s["factorisation_seconds"] / s["factorisations"]
    print(f"| {m * m} | {form} | {s['steps']} | {s['factorisations']} | {per_step:.4g} | {per_factor:.4g} | "
          f"{per_step / per_factor:.2f} | {j['wall_time_s']:.3f} | {rss:.0f} |")

print()
print("| unknowns | solver | steps | evaluations | run s | max abs(E) on [1, 2] |")
print("|---|---|---|---|---|---|")
tg = os.path.join(source, "examples/sparse/terminal_grid.tdl")
with tempfile.TemporaryDirectory() as tmp:
    for m in (10, 20):
        for solver in (["--solver", "radau5"], ["--solver", "ode4", "--step", "1e-4"]):
            path = os.path.join(tmp, "j.csv")
            j, wall, rss = run_rss([tg, "--set", f"m={m}", "--out", path] + solver)
            with open(path) as f:
                rows = list(csv.DictReader(f))
            worst = max(float(r["J"]) for r in rows if float(r["t"]) >= 1.0)
            s = j["statistics"]
            print(f"| {m * m} | {solver[1]} | {s['steps']} | {s['derivative_evaluations']} | {j['wall_time_s']:.3f} | {worst:.3g} |")
