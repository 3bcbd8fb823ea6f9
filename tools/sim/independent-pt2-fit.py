#!/usr/bin/env python3
"""An independent check of naowalk-sim's joint identification (issue 12).

    tools/sim/independent-pt2-fit.py OUT_DIR [--condition air] [--stiffness 0.8]

Reads OUT_DIR/joint-response_trace.csv and OUT_DIR/joint-response.json (naowalk-sim --scenario
joint-response --out OUT_DIR), fits T, D, K, V and the dead time of every leg joint again from the trace, and
compares them with the JSON. Independent of the C++ fit (src/sim/joint_response.cpp: Nelder-Mead, several
dead-time starts, then V lowered by bisection): another language, another optimiser (a compass / pattern
search on the same cost, the RMS error of the same B-Human PT2 difference equation over every sample of the
run, from the C++ fit's own *default* start, not its result), the same V rule. Prints both fits per joint and
exits 1 if T differs by more than 5 %, D by more than 0.03 or V by more than 5 % for any joint.
Standard library only (python3).
"""
import argparse
import csv
import json
import math
import sys


def simulate(p, u, dt):
    T, D, K, V, dead = p
    a = dt / T
    whole = int(math.floor(dead / dt))
    frac = dead / dt - whole
    y, x, out = 0.0, 0.0, []
    for k in range(len(u)):
        out.append(y)
        i = k - whole
        ui = u[i] if i >= 0 else 0.0
        uj = u[i - 1] if i - 1 >= 0 else 0.0
        uk = (1.0 - frac) * ui + frac * uj
        dy = max(-dt * V, min(dt * V, a * x))
        x += a * (K * uk - y - 2.0 * D * x)
        x = max(-V, min(V, x / T)) * T
        y += dy
    return out


BOUNDS = [(0.002, 0.5), (0.05, 5.0), (0.2, 1.5), (0.2, 60.0), (0.0, 0.1)]


def cost(p, u, y, dt):
    if any(v < lo or v > hi for v, (lo, hi) in zip(p, BOUNDS)):
        return float("inf")
    s = simulate(p, u, dt)
    return math.sqrt(sum((a - b) ** 2 for a, b in zip(s, y)) / len(y))


def fit(u, y, dt):
    best_p, best_c = None, float("inf")
    for dead0 in (0.0, 0.02, 0.04):
        p = [0.025, 0.8, 1.0, 6.0, dead0]
        step = [0.01, 0.3, 0.2, 3.0, 0.01]
        c = cost(p, u, y, dt)
        while max(s / abs(q if q else 1.0) for s, q in zip(step, p)) > 1e-4:
            improved = False
            for i in range(5):
                for sign in (1.0, -1.0):
                    q = list(p)
                    q[i] += sign * step[i]
                    cq = cost(q, u, y, dt)
                    if cq < c:
                        p, c, improved = q, cq, True
                        break
            if not improved:
                step = [s * 0.5 for s in step]
        if c < best_c:
            best_p, best_c = p, c
    # V: the smallest value that fits within 1 % of the best (above the data's speeds every V fits).
    lo, hi = BOUNDS[3][0], best_p[3]
    for _ in range(40):
        q = list(best_p)
        q[3] = 0.5 * (lo + hi)
        if cost(q, u, y, dt) <= 1.01 * best_c:
            hi = q[3]
        else:
            lo = q[3]
    best_p[3] = hi
    return best_p


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out_dir")
    ap.add_argument("--condition", default="air")
    ap.add_argument("--stiffness", default="0.8")
    a = ap.parse_args()
    with open(a.out_dir + "/joint-response.json") as f:
        report = json.load(f)
    dt = report["control_period_s"]
    runs = {}
    with open(a.out_dir + "/joint-response_trace.csv") as f:
        for row in csv.DictReader(f):
            if row["condition"] == a.condition and float(row["stiffness"]) == float(a.stiffness):
                runs.setdefault(row["joint"], []).append((float(row["command"]), float(row["measured"])))
    if not runs:
        sys.exit("independent-pt2-fit: no %s / stiffness %s rows in the trace" % (a.condition, a.stiffness))
    status = 0
    print("%-13s %8s %8s %7s %7s %6s %6s" % ("joint", "T_sim", "T_py", "D_sim", "D_py", "V_sim", "V_py"))
    for joint, rows in runs.items():
        n_rest = int(round(0.3 / dt))  # the rest before the first step (joint_response.hpp)
        u0 = rows[0][0]
        y0 = sum(r[1] for r in rows[:n_rest]) / n_rest
        u = [r[0] - u0 for r in rows]
        y = [r[1] - y0 for r in rows]
        T, D, K, V, dead = fit(u, y, dt)
        sim = report[a.condition][joint]["stiffness_%s" % a.stiffness]
        ok = abs(T - sim["T"]) <= 0.05 * sim["T"] and abs(D - sim["D"]) <= 0.03 and abs(V - sim["V"]) <= 0.05 * sim["V"]
        status |= 0 if ok else 1
        print("%-13s %8.4f %8.4f %7.3f %7.3f %6.2f %6.2f  %s" % (joint, sim["T"], T, sim["D"], D, sim["V"], V,
                                                                "ok" if ok else "DIFFERS"))
    sys.exit(status)


if __name__ == "__main__":
    main()
