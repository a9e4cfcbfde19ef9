#!/usr/bin/env python3
"""The paper's Fig. 4 from Python: J_E(t) = |A X - I|_F of the terminal network for the
time-varying inverse (kappa = 5, delta = 0.5) beside the asymptotic networks rho = 5, 8, 10,
on a log scale, and each network's settling time (|E|_F below 1e-6).

usage: PYTHONPATH=build/python python3 examples/python/fig4.py [DIAGRAMS] [OUT.png]
"""
import pathlib
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

import terminus


def main(diagrams="diagrams", out="fig4_inverse_errors.png"):
    diagrams = pathlib.Path(diagrams)
    runs = {"terminal, κ = 5, δ = 0.5": terminus.load(diagrams / "inverse_terminal.tdl").run()}
    asymptotic = terminus.load(diagrams / "inverse_asymptotic.tdl")
    for rho in (5, 8, 10):
        runs[f"asymptotic, ρ = {rho}"] = asymptotic.run() if rho == 5 else terminus.load(
            diagrams / "inverse_asymptotic.tdl", set={"rho": rho}).run()
    figure, ax = plt.subplots(figsize=(7, 4))
    settling = {}
    for label, result in runs.items():
        ax.semilogy(result.t, result["J_E"][:, 0, 0], label=label)
        settling[label] = result.summary["settling_times"][0]["measured"]
    ax.set_xlabel("t (s)")
    ax.set_ylabel("J_E = |A X - I|_F")
    ax.legend()
    ax.grid(True, alpha=0.3)
    figure.tight_layout()
    figure.savefig(out)
    for label, t in settling.items():
        print(f"{label:28s} settles at {t:.4f} s")
    return settling


if __name__ == "__main__":
    main(*sys.argv[1:])
