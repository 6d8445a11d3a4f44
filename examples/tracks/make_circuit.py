"""Writes circuit.csv: vdsim's example track, a closed circuit made here from
straights and arcs (no measured data): a 400 m straight, a 90 deg left, a
hairpin, a 90 deg right, a back straight with a chicane, and a 180 deg
left onto the start. Rows x_m, y_m, w_tr_right_m, w_tr_left_m every 2 m
(the race-track database's format). Run: python3 make_circuit.py > circuit.csv
"""
import math

STEP = 2.0


def straight(x, y, psi, length):
    n = max(1, round(length / STEP))
    return [(x + length * k / n * math.cos(psi), y + length * k / n * math.sin(psi), psi) for k in range(n)], (
        x + length * math.cos(psi), y + length * math.sin(psi), psi)


def arc(x, y, psi, radius, angle):
    """An arc turning by `angle` (rad, positive left) of `radius` m."""
    side = 1.0 if angle > 0 else -1.0
    cx, cy = x - side * radius * math.sin(psi), y + side * radius * math.cos(psi)
    n = max(1, round(radius * abs(angle) / STEP))
    pts = []
    for k in range(n + 1):
        a = psi + angle * k / n
        pts.append((cx + side * radius * math.sin(a), cy - side * radius * math.cos(a), a))
    return pts[:-1], pts[-1]


def main():
    pose = (40.0, 0.0, 0.0)
    # (kind, arguments, right width, left width)
    pieces = [
        ("s", (400.0,), 5.5, 5.5),
        ("a", (40.0, math.pi / 2), 5.5, 5.5),
        ("s", (120.0,), 5.5, 5.5),
        ("a", (20.0, math.pi), 5.5, 5.5),  # the hairpin
        ("s", (40.0,), 5.5, 5.5),
        ("a", (30.0, -math.pi / 2), 5.5, 5.5),
        ("s", (370.0,), 5.5, 5.5),  # the back straight, the chicane on it
        ("a", (45.0, math.pi), 5.5, 5.5),
    ]
    rows = []
    for kind, args, wr, wl in pieces:
        x, y, psi = pose
        pts, pose = straight(x, y, psi, *args) if kind == "s" else arc(x, y, psi, *args)
        rows += [(px, py, wr, wl) for px, py, _ in pts]
    out = []
    for x, y, wr, wl in rows:
        # The chicane: the back straight (y = 90, heading west) moved 8 m to
        # the right and back by a smooth bump between x = 300 and x = 240.
        if abs(y - 90.0) < 1e-6 and 240.0 < x < 300.0:
            y -= 8.0 * math.sin(math.pi * (300.0 - x) / 60.0) ** 2
        out.append(f"{x:.4f},{y:.4f},{wr:.2f},{wl:.2f}")
    print("# vdsim example circuit, made by examples/tracks/make_circuit.py (straights, a hairpin, a chicane)")
    print("# x_m,y_m,w_tr_right_m,w_tr_left_m")
    print("\n".join(out))


main()
