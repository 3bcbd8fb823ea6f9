#!/usr/bin/env python3
"""The velocity a simulated walk reached, two ways, from a naowalk-sim trace.csv (issue 13, item 2: tracking and
off-axis drift). Prints one line: `torso vx vy vtheta feet vx vy vtheta` (m/s, m/s, rad/s; robot frame).

  robot_velocity.py trace.csv [from_s]       (default from 3 s, to the end of the trace)

torso: what the speed sweep and field-walk-lib.sh report — the ground-truth torso's displacements between rows,
  each turned into the robot frame at its yaw, summed over the stretch. Walking straight the sway cancels; turning,
  it does not: the torso swings 3 cm to the support side while the robot turns 0.5 rad per step, and that sway,
  correlated with the heading, reads as a drift of 0.05 m/s at 1.5 rad/s when the feet do not move off the spot.
feet: the robot frame a walk request is stated in, the point midway between the soles (trace sole_l/r_x, _y) with
  their mean yaw, sampled once per stride at the support exchange whose feet are the more parallel (a turn's
  closing step): each stride's displacement turned into the robot frame at its mean heading, summed, over the
  time between the first and last sample. The same stride phase every sample, so neither sway nor a swing foot
  in flight enters; a robot turning on a fixed spot reads 0 however its torso sways.
"""
import csv
import math
import sys


def robot_velocity(path, t_from=3.0):
    rows = [r for r in csv.DictReader(open(path)) if float(r['time']) >= t_from]
    f = lambda r, k: float(r[k])
    vx = vy = 0.0
    for a, b in zip(rows, rows[1:]):
        dx, dy = f(b, 'torso_x') - f(a, 'torso_x'), f(b, 'torso_y') - f(a, 'torso_y')
        h = 0.5 * (f(a, 'torso_yaw') + f(b, 'torso_yaw'))
        vx += math.cos(h) * dx + math.sin(h) * dy
        vy += -math.sin(h) * dx + math.cos(h) * dy
    T = f(rows[-1], 'time') - f(rows[0], 'time')
    torso = (vx / T, vy / T, (f(rows[-1], 'torso_yaw') - f(rows[0], 'torso_yaw')) / T)
    ex = [r for r in rows if r['exchange'] == '1']
    spread = [abs(f(r, 'sole_yaw_l') - f(r, 'sole_yaw_r')) for r in ex]
    even, odd = spread[0::2], spread[1::2]
    strides = ex[0::2] if sum(even) / max(1, len(even)) <= sum(odd) / max(1, len(odd)) else ex[1::2]
    poses = [(0.5 * (f(r, 'sole_l_x') + f(r, 'sole_r_x')), 0.5 * (f(r, 'sole_l_y') + f(r, 'sole_r_y')),
              0.5 * (f(r, 'sole_yaw_l') + f(r, 'sole_yaw_r')), f(r, 'time')) for r in strides]
    if len(poses) < 2:
        return torso, (float('nan'),) * 3
    # sole_l/r_x, _y are world coordinates, the yaws are in the start frame: the two differ by the torso's world
    # heading at t = 0, read from the standing feet of the trace's first row (right → left sole is the y axis).
    r0 = next(csv.DictReader(open(path)))
    yaw0 = math.atan2(-(f(r0, 'sole_l_x') - f(r0, 'sole_r_x')), f(r0, 'sole_l_y') - f(r0, 'sole_r_y')) - \
        0.5 * (f(r0, 'sole_yaw_l') + f(r0, 'sole_yaw_r'))
    sx = sy = 0.0
    for a, b in zip(poses, poses[1:]):
        dx, dy = b[0] - a[0], b[1] - a[1]
        h = 0.5 * (a[2] + b[2]) + yaw0
        sx += math.cos(h) * dx + math.sin(h) * dy
        sy += -math.sin(h) * dx + math.cos(h) * dy
    Ts = poses[-1][3] - poses[0][3]
    return torso, (sx / Ts, sy / Ts, (poses[-1][2] - poses[0][2]) / Ts)


if __name__ == '__main__':
    torso, feet = robot_velocity(sys.argv[1], float(sys.argv[2]) if len(sys.argv) > 2 else 3.0)
    print('torso %.3f %.3f %.3f feet %.3f %.3f %.3f' % (torso + feet))
