#!/usr/bin/env python3
"""An independent reference for issue 18's CLI fixtures (`sonarmap track`), written from the
specification (the README's method section and `sonarmap track --help`), not from sonarmap's
code. Its assignment is brute force over every matching (sonarmap's is the Hungarian method);
the clustering is issue17.py's reference.

    python3 tests/reference/issue18.py            # rewrite the tests/fixtures/i18-* cases
    python3 tests/reference/issue18.py CASE_DIR   # print the expected output of one case

The spec, in short. Each sweep's shown clusters are detections (estimate, weight, time = the
mean of the members' reading times, reading k at (k + 1) * 30 ms). Measurement covariance at
range r from the vantage point: sigma_r = 2 + 0.01 r, sigma_c = r * W / sqrt(12) (W in rad),
turned to the bearing. Filter: constant velocity, random acceleration 0.5 cm/s^2, a new
object's velocity sigma 50 cm/s; a still prediction keeps the position and adds (1 cm/s * dt)^2.
Gate d^2 <= 9.21 with S = P + R; cost d^2 + ln(max(det S, 1)); most pairs, then cheapest. A
detection is background when the previous sweep (same vantage point; one in these cases) heard,
within W/4 of its bearing, a range within 3 sigma_r + 10 cm of its own. Pass 1 all objects
(velocity prediction only for objects seen twice and at least 15 cm/s; such a moving prediction
pays 9.21 more for a background detection); then a leftover inside the gate of a pass-1 matched
object's detection (under that detection's R) joins it; pass 2 the newborn ones left with the
full prediction, against the leftover echoes: the leftovers that are not side-lobe ghosts,
grouped (transitively) when one lies in the other's gate under its R plus (50 cm/s * their time
apart)^2 on each axis, each group at its weight-mean place and time with R there, background
ones not allowed; a group taken goes whole to its newborn, named by its heaviest piece (whose R
updates the filter); then leftovers join pass-2 matches the same way, and one inside the gate
of a detection that made a new object this sweep joins that (which then restarts at their
weighted mean);
decay 0.5 per miss, gone at 3 misses; a tentative object gone at its first miss or 2 sweeps
unseen; a goer unseen 4 sweeps gone (2 if seen twice only); an object unseen 2 sweeps whose
place echoed, inside the gate (R + its P) of a detection another object took, gone; two still
objects within one detection's gate (R at the older one's fused place) merge into the older; side-lobe ghosts (same range within 3 sigma_r + 2 cm,
within 35 deg, at most half the weight, within 120 cm) are not remembered.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import issue17  # noqa: E402  (the clustering reference)

HERE = os.path.dirname(os.path.abspath(__file__))
FIXTURES = os.path.join(HERE, "..", "fixtures")
fmt = issue17.fmt

ACCEL, START_V, STILL_V, GATE = 0.5, 50.0, 1.0, 9.21
DECAY, MISSES, TENTATIVE, COAST, MOVING, MOVING_AFTER = 0.5, 3, 2, 4, 15.0, 3


def parse(words):
    rest, reading_ms = [], 30.0
    it = iter(words)
    for w in it:
        if w == "--reading-ms":
            reading_ms = float(next(it))
        elif w != "track":
            rest.append(w)
    o = issue17.parse_args(rest)
    o["reading_s"] = reading_ms / 1000.0
    return o


def meas_cov(r_vec, beam):
    dx, dy = r_vec
    r = max(math.hypot(dx, dy), 5.0)
    c, s = dx / r, dy / r
    sr = 2.0 + 0.01 * r
    sc = r * math.radians(beam) / math.sqrt(12.0)
    vr, vc = sr * sr, sc * sc
    return (vr * c * c + vc * s * s, (vr - vc) * c * s, vr * s * s + vc * c * c)


def det(m):
    return m[0] * m[2] - m[1] * m[1]


def d2(z, mean, m):
    a, b, d = m
    dt = det(m)
    if not (dt > 0):
        return math.inf
    ia, ib, id_ = d / dt, -b / dt, a / dt
    x, y = z[0] - mean[0], z[1] - mean[1]
    return ia * x * x + 2 * ib * x * y + id_ * y * y


class Obj:
    pass


def predicted(o, t):
    dt = max(t - o.t, 0.0)
    x = [o.x[0] + dt * o.x[2], o.x[1] + dt * o.x[3], o.x[2], o.x[3]]
    F = [[1, 0, dt, 0], [0, 1, 0, dt], [0, 0, 1, 0], [0, 0, 0, 1]]
    P = [[sum(F[i][k] * sum(o.P[k][l] * F[j][l] for l in range(4)) for k in range(4)) for j in range(4)]
         for i in range(4)]
    q = ACCEL * ACCEL
    pp, pv, vv = dt ** 4 / 4 * q, dt ** 3 / 2 * q, dt * dt * q
    for a in range(2):
        P[a][a] += pp
        P[a][a + 2] += pv
        P[a + 2][a] += pv
        P[a + 2][a + 2] += vv
    return x, P


def predict(o, t):
    x, P = predicted(o, t)
    return (x[0], x[1]), (P[0][0], P[0][1], P[1][1])


def predict_still(o, t):
    g = (STILL_V * max(t - o.t, 0.0)) ** 2
    return (o.x[0], o.x[1]), (o.P[0][0] + g, o.P[0][1], o.P[1][1] + g)


def update(o, z, R, t):
    x, P = predicted(o, t)
    S = (P[0][0] + R[0], P[0][1] + R[1], P[1][1] + R[2])
    dS = det(S)
    Si = (S[2] / dS, -S[1] / dS, S[0] / dS)
    K = [(P[i][0] * Si[0] + P[i][1] * Si[1], P[i][0] * Si[1] + P[i][1] * Si[2]) for i in range(4)]
    nu = (z[0] - x[0], z[1] - x[1])
    o.x = [x[i] + K[i][0] * nu[0] + K[i][1] * nu[1] for i in range(4)]
    NP = [[P[i][j] - (K[i][0] * P[0][j] + K[i][1] * P[1][j]) for j in range(4)] for i in range(4)]
    for i in range(4):
        for j in range(i + 1, 4):
            m = (NP[i][j] + NP[j][i]) / 2
            NP[i][j] = NP[j][i] = m
    o.P, o.t = NP, max(t, o.t)


def speed(o):
    return math.hypot(o.x[2], o.x[3])


def speed_sigma(o):
    a, b, d = o.P[2][2], o.P[2][3], o.P[3][3]
    return math.sqrt(max((a + d) / 2 + math.sqrt(((a - d) / 2) ** 2 + b * b), 0.0))


def goes(o):
    return o.sightings >= 2 and speed(o) >= MOVING


def moving(o):
    v = speed(o)
    return o.sightings >= MOVING_AFTER and v >= MOVING and v >= 2 * speed_sigma(o)


def position(o):
    return (o.x[0], o.x[1]) if goes(o) else o.fused


def best_matching(rows, cols, cost):
    """Every partial matching by brute force: the most pairs, then the cheapest."""
    best = (0, 0.0, [])

    def go(i, used, pairs, total):
        nonlocal best
        if i == len(rows):
            key = (len(pairs), total)
            if key[0] > best[0] or (key[0] == best[0] and total < best[1] - 1e-12) or (key[0] == 0 and not best[2]):
                best = (len(pairs), total, list(pairs))
            return
        go(i + 1, used, pairs, total)
        for c in cols:
            if c not in used and cost(rows[i], c) is not None:
                used.add(c)
                pairs.append((rows[i], c))
                go(i + 1, used, pairs, total + cost(rows[i], c))
                pairs.pop()
                used.discard(c)

    go(0, set(), [], 0.0)
    return best[2]


def bearing(dx, dy):
    return issue17.bearing(dx, dy)


def rays_near(rays, b, half):
    return [rr for (bb, rr) in rays if min((bb - b) % 360, (b - bb) % 360) <= half]


def look(rays, p, beam):
    r = math.hypot(p[0], p[1])
    margin = 3.0 * (2.0 + 0.01 * r) + 10.0
    if r + margin > 400.0:
        return "not"
    b = bearing(p[0], p[1])
    if not rays_near(rays, b, beam / 4):
        return "not"
    return "echoed" if any(rr is not None and rr <= r + margin for rr in rays_near(rays, b, beam / 2)) else "missed"


def heard_at(rays, p, beam):
    """Did these readings hear something at p (its bearing within W/4, its range within the margin)?"""
    r = math.hypot(p[0], p[1])
    margin = 3.0 * (2.0 + 0.01 * r) + 10.0
    return any(rr is not None and abs(rr - r) <= margin for rr in rays_near(rays, bearing(p[0], p[1]), beam / 4))


def components(items, linked):
    """The items grouped by the transitive closure of `linked`, each group ascending, the groups
    by their least item."""
    groups, seen = [], set()
    for a in items:
        if a in seen:
            continue
        group, todo = [], [a]
        seen.add(a)
        while todo:
            x = todo.pop()
            group.append(x)
            for y in items:
                if y not in seen and linked(x, y):
                    seen.add(y)
                    todo.append(y)
        groups.append(sorted(group))
    return sorted(groups, key=lambda g: g[0])


def lobe(dets, j):
    x, y, w = dets[j]["pos"][0], dets[j]["pos"][1], dets[j]["w"]
    r, b = math.hypot(x, y), bearing(x, y)
    if r > 120.0:
        return False
    tol = 3 * (2.0 + 0.01 * r) + 2.0
    for k, d in enumerate(dets):
        q = d["pos"]
        off = (bearing(q[0], q[1]) - b) % 360
        if k != j and d["w"] >= 2 * w and abs(math.hypot(q[0], q[1]) - r) <= tol and min(off, 360 - off) <= 35.0:
            return True
    return False


def track(text, o):
    rs = issue17.readings(text, o)
    beam = o["beam"]
    at = lambda k: (k + 1) * o["reading_s"]  # noqa: E731
    objects, next_id, lines, prev_rays = [], 1, [], None
    lines.append("sweep,object,x_cm,y_cm,certainty,state,speed_cm_s,heading_deg,moving,sightings,"
                 "vantage_points,first_seen,last_seen,cluster")
    sweeps = issue17.sweeps(rs)
    for (k, ps, cl), (a, b) in zip(issue17.clusters(text, o), sweeps):
        index = k - 1
        dets = [{"pos": cen, "w": len(idx), "t": sum(at(ps[i][2]) for i in idx) / len(idx), "id": cid}
                for cid, idx, cen, _, _ in cl if len(idx) >= o["min_weight"]]
        rays = [(bearing(p[0], p[1]), math.hypot(p[0], p[1])) for p in ps]
        rays += [(ang % 360, None) for ang, r in rs[a:b] if r is None]
        t_mid = at(a + (b - a - 1) // 2)
        objects = [ob for ob in objects if ob.state != "gone"]
        R = [meas_cov(d["pos"], beam) for d in dets]

        def bg(z):
            return prev_rays is not None and heard_at(prev_rays, z, beam)

        def cost_fn(cands, still):
            def c(i, j):
                ob, d = objects[i], cands[j]
                moves = not (still and not goes(ob))
                pos, P = (predict if moves else predict_still)(ob, d["t"])
                S = (P[0] + d["R"][0], P[1] + d["R"][1], P[2] + d["R"][2])
                dd = d2(d["pos"], pos, S)
                if dd > GATE or (not still and d["bg"]):
                    return None
                return dd + math.log(max(det(S), 1.0)) + (GATE if moves and d["bg"] else 0.0)
            return c

        def join_leftovers():
            for j in range(len(dets)):
                if j in owner:
                    continue
                near = [(d2(dets[j]["pos"], dets[p]["pos"], R[p]), i) for i, p in primary.items()]
                near = [x for x in near if x[0] <= GATE]
                if near:
                    i = min(near)[1]
                    owner[j] = i
                    taken.append((i, j))

        every = [{"pos": d["pos"], "t": d["t"], "R": R[j], "bg": bg(d["pos"])} for j, d in enumerate(dets)]
        pairs = best_matching(list(range(len(objects))), list(range(len(dets))), cost_fn(every, True))
        owner = {j: i for i, j in pairs}
        primary = {i: j for i, j in pairs}
        taken = [(i, j) for i, j in pairs]
        join_leftovers()
        newborn = [i for i in range(len(objects)) if i not in primary and objects[i].sightings == 1]
        free = [j for j in range(len(dets)) if j not in owner and not lobe(dets, j)]

        def pieces_of_one(a, b):
            g = (START_V * (dets[a]["t"] - dets[b]["t"])) ** 2
            Ra, Rb = R[a], R[b]
            return (d2(dets[a]["pos"], dets[b]["pos"], (Rb[0] + g, Rb[1], Rb[2] + g)) <= GATE
                    or d2(dets[b]["pos"], dets[a]["pos"], (Ra[0] + g, Ra[1], Ra[2] + g)) <= GATE)

        echoes = components(free, pieces_of_one)
        groups = []
        for e in echoes:
            w = sum(max(dets[j]["w"], 1) for j in e)
            gx = sum(max(dets[j]["w"], 1) / w * dets[j]["pos"][0] for j in e)
            gy = sum(max(dets[j]["w"], 1) / w * dets[j]["pos"][1] for j in e)
            gt = sum(max(dets[j]["w"], 1) / w * dets[j]["t"] for j in e)
            groups.append({"pos": (gx, gy), "t": gt, "R": meas_cov((gx, gy), beam), "bg": bg((gx, gy))})
        walked = best_matching(newborn, list(range(len(groups))), cost_fn(groups, False))
        for i, g in walked:
            heaviest = max(dets[j]["w"] for j in echoes[g])
            primary[i] = [j for j in echoes[g] if dets[j]["w"] == heaviest][0]
            for j in echoes[g]:
                owner[j] = i
                taken.append((i, j))
        join_leftovers()
        for i, ob in enumerate(objects):
            if i not in primary:
                continue
            mine = [j for (oi, j) in taken if oi == i]
            mine_sorted = sorted(mine, key=lambda j: [t for t in range(len(taken)) if taken[t] == (i, j)][0])
            w = sum(dets[j]["w"] for j in mine_sorted)
            zx = zy = t = 0.0
            for j in mine_sorted:
                f = dets[j]["w"] / w
                zx += f * dets[j]["pos"][0]
                zy += f * dets[j]["pos"][1]
                t += f * dets[j]["t"]
            update(ob, (zx, zy), R[primary[i]], t)
            total = ob.particles + w
            fa, fb = ob.particles / total, w / total
            ob.fused = (fa * ob.fused[0] + fb * zx, fa * ob.fused[1] + fb * zy)
            ob.particles = total
            ob.certainty += w
            ob.sightings += 1
            ob.last, ob.misses, ob.cluster, ob.state = index, 0, dets[primary[i]]["id"], "tracked"
        took = [(dets[p]["pos"], R[p]) for p in primary.values()]
        for i, ob in enumerate(objects):
            if i in primary:
                continue
            ob.cluster = None
            expected = predict(ob, t_mid)[0] if moving(ob) else (ob.x[0], ob.x[1])
            seen = look(rays, expected, beam)
            unseen_for = index - ob.last
            if seen == "missed":
                ob.misses += 1
                ob.certainty *= DECAY
                ob.state = "missing"
            elif ob.state != "missing":
                ob.state = "unseen"
            stray = ob.sightings == 1 and (seen == "missed" or unseen_for >= TENTATIVE)
            coast = TENTATIVE if ob.sightings <= 2 else COAST
            own = (ob.P[0][0], ob.P[0][1], ob.P[1][1])
            dup = seen == "echoed" and unseen_for >= TENTATIVE and any(
                d2(position(ob), z, (r[0] + own[0], r[1] + own[1], r[2] + own[2])) <= GATE for z, r in took)
            if ob.misses >= MISSES or stray or (goes(ob) and unseen_for >= coast) or dup:
                ob.state = "gone"
        for i, a_ in enumerate(objects):
            for b_ in objects[i + 1:]:
                if "gone" in (a_.state, b_.state) or goes(a_) or goes(b_):
                    continue
                if d2(b_.fused, a_.fused, meas_cov(a_.fused, beam)) > GATE:
                    continue
                total = a_.particles + b_.particles
                ka, kb = a_.particles / total, b_.particles / total
                a_.fused = (ka * a_.fused[0] + kb * b_.fused[0], ka * a_.fused[1] + kb * b_.fused[1])
                a_.particles = total
                a_.certainty += b_.certainty
                a_.sightings = max(a_.sightings, b_.sightings)
                a_.last = max(a_.last, b_.last)
                if b_.state == "tracked":
                    a_.state, a_.misses = "tracked", 0
                    a_.cluster = a_.cluster if a_.cluster is not None else b_.cluster
                b_.state = "gone"
        born = []
        for j, d in enumerate(dets):
            if j in owner or lobe(dets, j):
                continue
            twin = None
            for (ob, seed) in born:
                if d2(d["pos"], dets[seed]["pos"], R[seed]) <= GATE:
                    twin = (ob, seed)
                    break
            if twin:
                ob, seed = twin
                total = ob.particles + d["w"]
                fa, fb = ob.particles / total, d["w"] / total
                ob.fused = (fa * ob.fused[0] + fb * d["pos"][0], fa * ob.fused[1] + fb * d["pos"][1])
                t = fa * ob.t + fb * d["t"]
                r = R[seed]
                v = START_V * START_V
                ob.x, ob.t = [ob.fused[0], ob.fused[1], 0.0, 0.0], t
                ob.P = [[r[0], r[1], 0, 0], [r[1], r[2], 0, 0], [0, 0, v, 0], [0, 0, 0, v]]
                ob.particles = total
                ob.certainty += d["w"]
                continue
            ob = Obj()
            ob.id, next_id = next_id, next_id + 1
            ob.x, ob.t = [d["pos"][0], d["pos"][1], 0.0, 0.0], d["t"]
            r = R[j]
            v = START_V * START_V
            ob.P = [[r[0], r[1], 0, 0], [r[1], r[2], 0, 0], [0, 0, v, 0], [0, 0, 0, v]]
            ob.fused, ob.particles, ob.certainty, ob.sightings = d["pos"], d["w"], float(d["w"]), 1
            ob.first = ob.last = index
            ob.misses, ob.cluster, ob.state = 0, d["id"], "tentative"
            objects.append(ob)
            born.append((ob, j))
        prev_rays = rays
        for ob in objects:
            p = position(ob)
            head = bearing(ob.x[2], ob.x[3])
            lines.append(",".join([str(k), str(ob.id), fmt(p[0]), fmt(p[1]), fmt(ob.certainty), ob.state,
                                   fmt(speed(ob)), fmt(head) if moving(ob) else "", str(moving(ob)).lower(), str(ob.sightings), "1",
                                   str(ob.first + 1), str(ob.last + 1),
                                   "" if ob.cluster is None else str(ob.cluster)]))
    return "\n".join(lines) + "\n"


def expected(case):
    text = open(os.path.join(case, "input.txt")).read()
    return track(text, parse(open(os.path.join(case, "args")).read().split()))


# --- The cases' inputs, made here deterministically (no random numbers). ---

def scene_lines(sweeps, things, extra=lambda a, t: None):
    """Sweeps 0..180..0 in 1-degree steps; each reading hears the nearest thing whose bearing
    is within 7 degrees (its range less its radius, with a fixed wobble), else nothing.
    `things(t)` lists (x, y, radius) at time t (s)."""
    out, i = [], 0
    for s in range(sweeps):
        angles = range(0, 181) if s % 2 == 0 else range(179, -1, -1) if s > 0 else range(0, 181)
        if s % 2 == 1:
            angles = range(179, -1, -1)
        elif s > 0:
            angles = range(1, 181)
        for a in angles:
            t = (i + 1) * 0.030
            best = None
            for (x, y, rad) in things(t):
                b = issue17.bearing(x, y)
                if abs(b - a) <= 7.0:
                    r = math.hypot(x, y) - rad + 0.4 * issue17.wobble(i)
                    best = r if best is None else min(best, r)
            best = extra(a, t) or best
            out.append(f"{a},{0 if best is None else fmt(best, 1)}")
            i += 1
    return out


def cases():
    def room(t):
        things = [(-60.0, 70.0, 3.3)]
        if t < 3 * 5.43:
            things.append((70.0, 100.0, 3.3))  # taken away after three sweeps
        walker_x = -220.0 + 25.0 * t
        if walker_x < 220.0:
            things.append((walker_x, 160.0, 20.0))
        return things

    lines = scene_lines(7, room)

    def pieces(a, t):
        # A stray far echo inside can B's arc cuts it in two; a light ghost at can A's range
        # 25 degrees beside it (a side lobe's).
        if a == 55:
            return 300.0
        if a in (154, 155, 156):
            return math.hypot(-60.0, 70.0) - 3.3
        return None

    cut = scene_lines(5, lambda t: [(-60.0, 70.0, 3.3), (70.0, 100.0, 3.3)], pieces)

    def posts(t):
        # A wall of posts 300 cm ahead, a can, and a walker crossing between them at 35 cm/s.
        things = [(float(x), 300.0, 1.0) for x in range(-300, 301, 30)] + [(-60.0, 70.0, 3.3)]
        if -200.0 + 35.0 * t < 250.0:
            things.append((-200.0 + 35.0 * t, 140.0, 20.0))
        return things

    def split(a, t):
        # The walker's echo cut in two: a far reading at its centre's bearing.
        return 350.0 if abs(a - issue17.bearing(-200.0 + 35.0 * t, 140.0)) < 1.5 else None

    return {
        "i18-track-walker-wall": ("track", scene_lines(6, posts, split)),
        "i18-track-pieces": ("track", cut),
        "i18-track": ("track", lines),
        "i18-track-arc": ("track --estimate arc --min-weight 3 --beam-width 20", lines),
        "i18-track-slow-clock": ("track --reading-ms 60 --threshold 8", lines),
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
        words = args.split()
        with open(os.path.join(case, "command"), "w") as f:
            f.write(words[0] + "\n")
        with open(os.path.join(case, "args"), "w") as f:
            f.write(" ".join(words[1:]) + "\n")
        with open(os.path.join(case, "stdout.csv"), "w") as f:
            f.write(expected(case))
        print("wrote", case)


if __name__ == "__main__":
    main()
