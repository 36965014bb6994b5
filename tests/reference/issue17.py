#!/usr/bin/env python3
"""An independent reference for issue 17's CLI fixtures, written from the specification (the
README's method section and `sonarmap analyze --help`), not from sonarmap's code: the sweep
method with the range threshold rule and the bridge, the mean / arc / beam estimates, the range
calibration and `sonarmap calibrate`'s fit.

    python3 tests/reference/issue17.py            # rewrite the tests/fixtures/i17-* cases
    python3 tests/reference/issue17.py CASE_DIR   # print the expected output of one case

It reads the plain `angle,distance` dialect only (0 = no echo, beyond 400 cm = no echo).
"""
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
FIXTURES = os.path.join(HERE, "..", "fixtures")


def fmt(v, decimals=3):
    s = f"{v:.{decimals}f}"
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    return "0" if s == "-0" else s


def polar(r, a):
    return (r * math.cos(math.radians(a)), r * math.sin(math.radians(a)))


def bearing(x, y):
    b = math.degrees(math.atan2(y, x))
    return b + 360.0 if b < 0 else b


def parse_args(words):
    o = {"command": "analyze", "threshold": 10.0, "min_weight": 1, "estimate": "mean", "rule": "fixed",
         "bridge": 0, "beam": 15.0, "scale": 1.0, "offset": 0.0, "targets": []}
    it = iter(words)
    for w in it:
        if w in ("analyze", "calibrate"):
            o["command"] = w
        elif w == "--threshold":
            o["threshold"] = float(next(it))
        elif w == "--min-weight":
            o["min_weight"] = int(next(it))
        elif w == "--estimate":
            o["estimate"] = next(it)
        elif w == "--threshold-rule":
            o["rule"] = next(it)
        elif w == "--bridge":
            o["bridge"] = int(next(it))
        elif w == "--beam-width":
            o["beam"] = float(next(it))
        elif w == "--range-scale":
            o["scale"] = float(next(it))
        elif w == "--range-offset":
            o["offset"] = float(next(it))
        elif w == "--target":
            t = next(it)
            r, _, b = t.partition("@")
            o["targets"].append((float(r), float(b) if b else None))
        else:
            raise SystemExit(f"reference: unsupported option {w}")
    return o


def readings(text, o):
    """(angle, range or None) per reading, after the units (cm), no echo and calibration."""
    out = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#") or line[0].isalpha():
            continue
        a, r = line.split(",")[:2]
        a = float(a)
        r = None if r.strip() in ("0", "-") else float(r)
        if r is not None and r > 400.0:
            r = None
        if r is not None and not (o["scale"] == 1.0 and o["offset"] == 0.0):
            r = o["scale"] * r + o["offset"]
            if r <= 0:
                r = None
        out.append((a, r))
    return out


def sweeps(rs):
    """Index ranges of the sweeps: split where the angle turns back."""
    out, start, direction = [], 0, 0
    for i in range(1, len(rs)):
        d = rs[i][0] - rs[i - 1][0]
        step = 1 if d > 0 else (-1 if d < 0 else 0)
        if step == 0:
            continue
        if direction != 0 and step != direction:
            out.append((start, i))
            start, direction = i, 0
        else:
            direction = step
    if start < len(rs):
        out.append((start, len(rs)))
    return out


def threshold(q, p, o):
    t = o["threshold"]
    if o["rule"] == "fixed":
        return t
    (qx, qy, qi), (px, py, pi) = q, p
    r = math.hypot(qx, qy)
    angle = math.atan2(abs(qx * py - qy * px), qx * px + qy * py)
    step = min(angle / max(abs(pi - qi), 1), math.radians(10.0))
    grown = r * math.sin(step) / math.sin(math.radians(30.0) - step) + 3.0
    return max(t, grown)


def joins(q, p, o):
    t = threshold(q, p, o)
    return (p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 <= t * t


def labels(ps, o):
    """The sweep method: each particle against the chain's last member; the bridge sets aside
    up to N particles when one of the next N rejoins."""
    out, nxt, last, i = [], 0, 0, 0
    while i < len(ps):
        if i == 0:
            out.append(0)
            nxt, i = 1, 1
            continue
        if joins(ps[last], ps[i], o):
            out.append(out[last])
            last, i = i, i + 1
            continue
        j = next((k for k in range(i + 1, min(i + o["bridge"], len(ps) - 1) + 1) if joins(ps[last], ps[k], o)), None)
        if j is None:
            out.append(nxt)
            nxt, last, i = nxt + 1, i, i + 1
            continue
        for k in range(i, j):
            if k > i and joins(ps[k - 1], ps[k], o):
                out.append(out[k - 1])
            else:
                out.append(nxt)
                nxt += 1
        out.append(out[last])
        last, i = j, j + 1
    return out


def arc_point(members):
    rs = sorted(math.hypot(x, y) for x, y, _ in members)
    m = len(rs)
    median = rs[m // 2] if m % 2 else (rs[m // 2 - 1] + rs[m // 2]) / 2
    ux = sum(x / math.hypot(x, y) for x, y, _ in members if math.hypot(x, y) > 0)
    uy = sum(y / math.hypot(x, y) for x, y, _ in members if math.hypot(x, y) > 0)
    n = math.hypot(ux, uy)
    return None if n == 0 else (median * ux / n, median * uy / n)


def beam_point(ps, lab, sizes, idx, arc, o):
    median = math.hypot(*arc)
    if median == 0:
        return arc
    ux, uy = arc[0] / median, arc[1] / median

    def rel(p):
        return math.degrees(math.atan2(ux * p[1] - uy * p[0], ux * p[0] + uy * p[1]))

    bs = [(rel(ps[i]), i) for i in idx]
    lo = min(bs, key=lambda t: t[0])
    hi = max(bs, key=lambda t: t[0])
    own = lab[idx[0]]

    def hidden(e, b, beyond):
        for n in (e - 1, e + 1):
            if 0 <= n < len(ps):
                q = ps[n]
                if (lab[n] != own and sizes[lab[n]] >= 2 and abs(q[2] - ps[e][2]) == 1
                        and math.hypot(q[0], q[1]) < median - 3.0 and (rel(q) - b) * beyond > 0):
                    return True
        return False

    h = o["beam"] / 2
    lo_h, hi_h = hidden(lo[1], lo[0], -1), hidden(hi[1], hi[0], 1)
    if lo_h and not hi_h:
        th = hi[0] - h
    elif hi_h and not lo_h:
        th = lo[0] + h
    else:
        return arc
    c, s = math.cos(math.radians(th)), math.sin(math.radians(th))
    return (median * (ux * c - uy * s), median * (ux * s + uy * c))


def clusters(text, o):
    """Per sweep: (sweep number, the sweep's particles, [(id, members' indices, centroid)])."""
    rs = readings(text, o)
    out = []
    for k, (a, b) in enumerate(sweeps(rs)):
        ps = [polar(r, ang) + (i,) for i, (ang, r) in enumerate(rs[a:b], start=a) if r is not None]
        lab = labels(ps, o)
        sizes = [lab.count(l) for l in range(max(lab) + 1)] if lab else []
        cl = []
        for l in range(len(sizes)):
            idx = [i for i, x in enumerate(lab) if x == l]
            mem = [ps[i] for i in idx]
            mean = (sum(p[0] for p in mem) / len(mem), sum(p[1] for p in mem) / len(mem))
            arc = arc_point(mem) or mean
            cen = {"mean": mean, "arc": arc}.get(o["estimate"]) or beam_point(ps, lab, sizes, idx, arc, o)
            spread = max(math.hypot(p[0] - mean[0], p[1] - mean[1]) for p in mem)
            cl.append((l + 1, idx, cen, spread, arc))
        out.append((k + 1, ps, cl))
    return out


def analyze(text, o):
    lines = ["sweep,cluster,x_cm,y_cm,range_cm,bearing_deg,weight,spread_cm"]
    for sweep, _, cl in clusters(text, o):
        for cid, idx, (x, y), spread, _ in cl:
            if len(idx) >= o["min_weight"]:
                lines.append(",".join([str(sweep), str(cid), fmt(x), fmt(y), fmt(math.hypot(x, y)),
                                       fmt(bearing(x, y)), str(len(idx)), fmt(spread)]))
    return "\n".join(lines) + "\n"


def calibrate(text, o):
    pairs = []
    for _, ps, cl in clusters(text, o):
        found = []
        for _, idx, _, _, arc in cl:
            if len(idx) < o["min_weight"]:
                continue
            rs = sorted(math.hypot(ps[i][0], ps[i][1]) for i in idx)
            n = len(rs)
            mid = rs[n // 4:max(n - n // 4, n // 4 + 1)]
            found.append((bearing(*arc), sum(mid) / len(mid)))
        for k, (t, tb) in enumerate(o["targets"]):
            def off(b):
                d = (b - (b if tb is None else tb)) % 360.0
                return min(d, 360.0 - d)

            def key(f):
                if tb is None:
                    return abs(f[1] - t)
                (x1, y1), (x2, y2) = polar(f[1], f[0]), polar(t, tb)
                return math.hypot(x1 - x2, y1 - y2)

            near = [f for f in found if off(f[0]) <= 10.0]
            if near:
                pairs.append((k, min(near, key=key)[1], t))
    if len({p[2] for p in pairs}) == 1:
        s = sum(m * t for _, m, t in pairs) / sum(m * m for _, m, _ in pairs)
        off_cm = 0.0
    else:
        mb = sum(m for _, m, _ in pairs) / len(pairs)
        tb_ = sum(t for _, _, t in pairs) / len(pairs)
        s = sum((m - mb) * (t - tb_) for _, m, t in pairs) / sum((m - mb) ** 2 for _, m, _ in pairs)
        off_cm = tb_ - s * mb
    rms = math.sqrt(sum((s * m + off_cm - t) ** 2 for _, m, t in pairs) / len(pairs))
    scale, offset = s * o["scale"], s * o["offset"] + off_cm
    out = [f"--range-scale {fmt(scale, 6)} --range-offset {fmt(offset)}"]
    for k, (t, tb) in enumerate(o["targets"]):
        mine = [m for kk, m, _ in pairs if kk == k]
        at = "" if tb is None else f" at {fmt(tb)}°"
        out.append(f"# target {k + 1}: {fmt(t)} cm{at}, found in {len(mine)} sweeps, "
                   f"measured {fmt(sum(mine) / len(mine))} cm on average")
    out.append(f"# residual {fmt(rms)} cm (root mean square, after the fit)")
    return "\n".join(out) + "\n"


def expected(case):
    text = open(os.path.join(case, "input.txt")).read()
    words = []
    if os.path.exists(os.path.join(case, "command")):
        words.append(open(os.path.join(case, "command")).read().strip())
    words += open(os.path.join(case, "args")).read().split()
    o = parse_args(words)
    return (calibrate if o["command"] == "calibrate" else analyze)(text, o)


# --- The cases' inputs, made here deterministically (no random numbers). ---

def wobble(i):
    """A fixed pseudo-noise in [-1, 1]: the same on every machine."""
    return ((i * 7919) % 201 - 100) / 100.0


def sweep_lines(start, stop, step, rng):
    a, out = start, []
    while (a - stop) * step <= 0:
        r = rng(a)
        out.append(f"{a},{0 if r is None else fmt(r, 1)}")
        a += step
    return out


def cases():
    stray = {93: 7, 105: 9, 112: 58}

    def wall(a):  # a wall at ~70 cm seen from 120° down to 60°, with stray echoes
        if a in stray:
            return stray[a]
        return 70 + round(wobble(a), 0)

    wall_log = sweep_lines(120, 60, -1, wall) + sweep_lines(61, 120, 1, wall)
    far = lambda a: 295 + 3.5 * wobble(a) if 80 <= a <= 97 else (96.7 if 60 <= a <= 70 else (110.7 if 71 <= a <= 73 else None))
    hidden = lambda a: 60 + 0.3 * wobble(a) if 70 <= a <= 88 else (120 + 0.4 * wobble(a) if 89 <= a <= 97 else None)
    hidden2 = lambda a: 130 + 0.4 * wobble(a) if 40 <= a <= 47 else (65 + 0.3 * wobble(a) if 48 <= a <= 70 else None)

    def short(a):  # two objects read 1.5 % short and truncated, at 80 cm (45°) and 200 cm (110°)
        if 38 <= a <= 52:
            return math.floor(80 * 0.985 + 0.6 * wobble(a * 3))
        if 103 <= a <= 117:
            return math.floor(200 * 0.985 + 0.9 * wobble(a * 5))
        return None

    short_log = []
    for k in range(4):
        rng = (lambda a, k=k: short(a + 0) if short(a) is None else math.floor((80 if a < 90 else 200) * 0.985 + wobble(a * 3 + k * 11)))
        short_log += sweep_lines(0, 180, 1, rng) if k % 2 == 0 else sweep_lines(179, 1, -1, rng)
    return {
        "i17-bridge": ("--threshold 5 --min-weight 3 --bridge 1", wall_log),
        "i17-no-bridge": ("--threshold 5 --min-weight 3", wall_log),
        "i17-range-rule": ("--threshold 6 --threshold-rule range --estimate arc", sweep_lines(55, 100, 1, far)),
        "i17-range-rule-fixed": ("--threshold 6 --estimate arc", sweep_lines(55, 100, 1, far)),
        "i17-beam": ("--estimate beam --min-weight 2", sweep_lines(60, 100, 1, hidden) + sweep_lines(100, 30, -1, hidden2)),
        "i17-beam-width": ("--estimate beam --beam-width 20 --bridge 2 --threshold-rule range", sweep_lines(60, 100, 1, hidden)),
        "i17-range-calibration": ("--range-scale 1.015 --range-offset 0.5 --estimate arc --min-weight 3", short_log),
        "i17-calibrate": ("--min-weight 3 --target 80@45 --target 200@110", short_log),
        "i17-calibrate-one": ("--min-weight 3 --range-scale 1.01 --target 200", short_log),
    }


def main():
    if len(sys.argv) > 1:
        sys.stdout.write(expected(sys.argv[1]))
        return
    for name, (args, lines) in cases().items():
        case = os.path.join(FIXTURES, name)
        os.makedirs(case, exist_ok=True)
        with open(os.path.join(case, "input.txt"), "w") as f:
            f.write("angle,distance\n" + "\n".join(lines) + "\n")
        with open(os.path.join(case, "args"), "w") as f:
            f.write(args + "\n")
        if name.startswith("i17-calibrate"):
            with open(os.path.join(case, "command"), "w") as f:
                f.write("calibrate\n")
        with open(os.path.join(case, "stdout.csv"), "w") as f:
            f.write(expected(case))
        print("wrote", case)


if __name__ == "__main__":
    main()
