#!/usr/bin/python3
"""bench_table.py: markdown tables of Google Benchmark JSON output (medians of repetitions).

usage: bench_table.py step_bench.json [neighbours_bench.json]
       bench_table.py --scaling scaling.json [more.json ...]   (scaling_step rows; fitted exponents)
"""
import json
import math
import sys


def medians(path):
    with open(path) as f:
        data = json.load(f)
    rows = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name", "median") != "median":
            continue
        rows[b["run_name"]] = b
    return rows


def solver_name(parts):
    # "solver:k" (0 direct, 1 pcg, 2 block-jacobi, 3 incomplete-cholesky); older files name it "pcg:k".
    k = parts.get("solver", parts.get("pcg", "0"))
    return {"0": "direct", "1": "pcg", "2": "block-jacobi", "3": "incomplete-cholesky"}[k]


def step_table(rows):
    systems = ["solve_predictor", "solve_corrector", "lubrication", "contacts", "repulsion",
               "pair_update_predictor", "pair_update_corrector", "neighbours", "stress",
               "predictor_move", "corrector_move"]
    print("| N | flow | threads | solver | ms/step | steps/s | strain/s | particle-steps/s | factorisations/step | pcg it/solve | factorise ms | triangular ms | pcg other ms | assemble ms | lubrication ms | pair updates ms | neighbours ms |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, b in rows.items():
        parts = dict(p.split(":") for p in name.split("/")[1:] if p.count(":") == 1)
        ms = b["real_time"] if b["time_unit"] == "ms" else b["real_time"] * 1e-6
        c = lambda k: 1e3 * b.get("s/step:" + k, 0.0)
        print(f"| {parts['N']} | {'extension' if parts['ext'] == '1' else 'shear'} | {parts['threads']} | "
              f"{solver_name(parts)} | {ms:.1f} | "
              f"{b['steps/s']:.2f} | {b['strain/s']:.3g} | {b['particle_steps/s']:.3g} | "
              f"{b.get('factorisations/step', 2.0):.2f} | {b.get('pcg_iterations/solve', 0.0):.1f} | {c('factorise'):.1f} | "
              f"{c('triangular'):.2f} | {c('pcg_other'):.2f} | {c('assemble'):.2f} | {c('lubrication'):.2f} | "
              f"{c('pair_update_predictor') + c('pair_update_corrector'):.2f} | {c('neighbours'):.2f} |")


def generic_table(rows):
    print("| benchmark | real time | counters |")
    print("|---|---|---|")
    for name, b in rows.items():
        counters = ", ".join(f"{k} {v:.3g}" for k, v in b.items()
                             if isinstance(v, float) and k.endswith("/s"))
        print(f"| {name} | {b['real_time']:.3g} {b['time_unit']} | {counters} |")


def fitted_exponent(ns, costs):
    """Least-squares slope of log(cost) against log(N)."""
    xs = [math.log(n) for n in ns]
    ys = [math.log(c) for c in costs]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)


def scaling_table(rows):
    """scaling_step rows: cost per unit strain = time per step / strain per step; peak memory is
    the process's, so run each solver in its own process for its memory."""
    print("| N | solver | ms per step | strain per step | s per unit strain | factorisations per step | "
          "iterations per solve | peak memory (MB) | memory per particle (kB) |")
    print("|---|---|---|---|---|---|---|---|---|")
    by_solver = {}
    for name, b in rows.items():
        if not name.startswith("scaling_step"):
            continue
        parts = dict(p.split(":") for p in name.split("/")[1:] if p.count(":") == 1)
        n = int(parts["N"])
        ms = b["real_time"] if b["time_unit"] == "ms" else b["real_time"] * 1e-6
        cost = 1e-3 * ms / b["strain_per_step"]
        solver = solver_name(parts)
        by_solver.setdefault(solver, []).append((n, cost))
        print(f"| {n} | {solver} | {ms:.1f} | {b['strain_per_step']:.3g} | {cost:.4g} | "
              f"{b['factorisations/step']:.2f} | {b['pcg_iterations/solve']:.1f} | {b['peak_rss_MB']:.0f} | "
              f"{1024 * b['peak_rss_MB'] / n:.0f} |")
    print()
    for solver, points in by_solver.items():
        points.sort()
        ns, costs = [p[0] for p in points], [p[1] for p in points]
        spans = [f"{ns[0]}-{ns[-1]}: {fitted_exponent(ns, costs):.2f}"]
        spans += [f"{ns[k]}-{ns[k + 1]}: {fitted_exponent(ns[k:k + 2], costs[k:k + 2]):.2f}" for k in range(len(ns) - 1)]
        print(f"* {solver}: fitted exponent of cost per unit strain, " + ", ".join(spans))


if __name__ == "__main__":
    if sys.argv[1] == "--scaling":
        merged = {}
        for path in sys.argv[2:]:
            merged.update(medians(path))
        scaling_table(merged)
        sys.exit(0)
    step_table(medians(sys.argv[1]))
    if len(sys.argv) > 2:
        print()
        generic_table(medians(sys.argv[2]))
