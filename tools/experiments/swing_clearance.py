#!/usr/bin/env python3
"""swing_clearance.py TRACE [--from S] [--lift M] [--window S] — issue 13, item 4: does the swing sole touch the floor
between its lift-off and the planned touchdown window?

Reads naowalk-sim's trace.csv (columns time, time_to_exchange, clearance_l, clearance_r, fallen). A step runs from one
support exchange (time_to_exchange jumps up) to the next; its planned touchdown is its last time + time_to_exchange
(a step the timing rule stretched ends later). The swing sole is the one that rises higher in the step. Lift-off is
the first sample at which its lowest corner is more than --lift above the floor (default 1 mm: before that the sole
peels off the floor corner by corner); the window ends --window before the planned touchdown (default 0.05 s). A
step "touches" when the lowest corner comes to or below the floor (clearance <= 0) inside that window.

Prints one line: steps, touching steps, the lowest clearance in any window [mm], the median and lowest apex [mm];
then one line per touching step (at most 5)."""
import argparse
import csv
import statistics

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("trace")
ap.add_argument("--from", dest="t0", type=float, default=3.0, help="ignore steps before this time [s] (start-up)")
ap.add_argument("--lift", type=float, default=0.001, help="clearance that counts as lift-off [m]")
ap.add_argument("--window", type=float, default=0.05, help="end of the window before the planned touchdown [s]")
a = ap.parse_args()

steps, previous, start = {}, None, None
for r in csv.DictReader(open(a.trace)):
    if r["fallen"] not in ("0", "false", "False"):
        break
    t, tte = float(r["time"]), float(r["time_to_exchange"])
    if not (tte < 5.0):  # standing (open-ended) or not finite
        previous = None
        continue
    if previous is None or tte > previous + 0.05:
        start = t  # a support exchange: a new step
    previous = tte
    steps.setdefault(start, []).append((t, float(r["clearance_l"]), float(r["clearance_r"]), t + tte))

result = []  # (start, touchdown, lowest in window or None, its time, apex)
for start, rows in sorted(steps.items()):
    if start < a.t0 or len(rows) < 10:
        continue
    touchdown = rows[-1][3]
    foot = 1 if max(x[1] for x in rows) > max(x[2] for x in rows) else 2
    sole = [(x[0], x[foot]) for x in rows]
    apex = max(c for _, c in sole)
    lift = next((i for i, (_, c) in enumerate(sole) if c > a.lift), None)
    window = [(c, t) for t, c in sole[lift:] if t <= touchdown - a.window] if lift is not None else []
    lowest = min(window) if window else (None, None)
    result.append((start, touchdown, lowest[0], lowest[1], apex))

if not result:
    print("no steps")
    raise SystemExit(0)
measured = [r for r in result if r[2] is not None]
touching = [r for r in measured if r[2] <= 0.0]
apexes = [r[4] for r in result]
print("steps %d  touching %d  lowest %.2f mm  apex median %.1f mm (lowest %.1f)" % (
    len(result), len(touching), 1000 * min((r[2] for r in measured), default=float("nan")),
    1000 * statistics.median(apexes), 1000 * min(apexes)))
for start, touchdown, lowest, t, apex in touching[:5]:
    print("  step %.2f-%.2f: %.2f mm at %.2f s, %.3f s before the planned touchdown (apex %.1f mm)" % (
        start, touchdown, 1000 * lowest, t, touchdown - t, 1000 * apex))
