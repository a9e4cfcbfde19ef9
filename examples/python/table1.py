#!/usr/bin/env python3
"""The paper's Table 1 from Python: the repetitive motion planning of the PUMA560 (section 4),
the worst joint's theta_i(6) - theta*_i(0) after one period, for the asymptotic networks
rho = 5, 8, 10 and the terminal network kappa = 5, solved exactly (eq. (37) as written) and
without the dW/dt Y term (with_dM = 0), which reproduces the paper's own table.

usage: PYTHONPATH=build/python python3 examples/python/table1.py [DIAGRAMS]
"""
import pathlib
import sys

import numpy as np

import terminus


def worst_joint(result, theta_star):
    return float(np.max(np.abs(result["theta"][-1, :, 0] - theta_star)))


def main(diagrams="diagrams"):
    diagrams = pathlib.Path(diagrams)
    columns = [("ρ = 5", "puma560_rmp_asymptotic", {"rho": 5}), ("ρ = 8", "puma560_rmp_asymptotic", {"rho": 8}),
               ("ρ = 10", "puma560_rmp_asymptotic", {"rho": 10}), ("terminal, κ = 5", "puma560_rmp", {})]
    table = {}
    for variant, with_dM in (("exact, eq. (37) as written", 1), ("without the dW/dt·Y term", 0)):
        for label, name, params in columns:
            model = terminus.load(diagrams / f"{name}.tdl", set={**params, "with_dM": with_dM})
            theta_star = model.params["theta_star"][:, 0]
            table[variant, label] = worst_joint(model.run(), theta_star)
    print("| network (rad, worst joint) | " + " | ".join(label for label, _, _ in columns) + " |")
    print("|---" * (len(columns) + 1) + "|")
    for variant in ("exact, eq. (37) as written", "without the dW/dt·Y term"):
        print(f"| {variant} | " + " | ".join(f"{table[variant, label]:.1e}" for label, _, _ in columns) + " |")
    return table


if __name__ == "__main__":
    main(*sys.argv[1:])
