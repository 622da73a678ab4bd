#!/usr/bin/env python3
"""Writes motionkb's sample library: data/humanoid.skeleton.json and one keyframe clip
document (docs/json-clip.md) per motion in clips.py.

    python3 data/authoring/make_samples.py            # write the files, print a preview check
    python3 data/authoring/make_samples.py --check    # only the preview check

The motions are functions of time (clips.py); this samples them at the clips' key times and
writes every joint's local rotation as Euler angles in its limits' order. The preview bakes
the keys with an interpolating C2 cubic spline (like motion/bspline.h, on quaternion components),
runs forward kinematics at the clip's fps and reports joint limits, foot skate, ground
clearance and speed. The C++ tests (tests/integration/sample_library_test.cpp) are the real check.
Standard library only.
"""

import argparse
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import body  # noqa: E402
import clips  # noqa: E402
from mkmath import (Spline, horizontal, q_to_euler, qnormalize, sub)  # noqa: E402

DATA = os.path.dirname(HERE)
SKELETON_FILE = "humanoid.skeleton.json"
FPS = 30


def r(x, digits):
    v = round(x, digits)
    return 0.0 if v == 0 else v


def sample(motion):
    times = motion.key_times()
    poses = [motion.pose(t) for t in times]
    return times, poses


def clip_document(motion, times, poses):
    joints = {}
    for j, (name, _, _, _) in enumerate(body.JOINTS):
        order = body.ORDER[j]
        keys = []
        for t, pose in zip(times, poses):
            e = q_to_euler(order, pose.rot[j])
            keys.append({"t": r(t, 6), "euler_deg": [r(math.degrees(a), 2) for a in e]})
        if motion.loop:
            keys[-1]["euler_deg"] = list(keys[0]["euler_deg"])  # a loop ends where it starts
        if all(k["euler_deg"] == [0.0, 0.0, 0.0] for k in keys):
            continue
        joints[name] = {"order": order, "keys": keys}
    root = [{"t": r(t, 6), "position": [r(c, 4) for c in pose.root]}
            for t, pose in zip(times, poses)]
    doc = {
        "format": "motionkb-clip",
        "version": 1,
        "name": motion.name,
        "group": motion.group,
        "description": motion.description,
        "tags": motion.tags,
        "fps": FPS,
        "skeleton": SKELETON_FILE,
        "keys": {"duration": r(motion.duration, 6), "loop": motion.loop, "root": root,
                 "joints": joints},
    }
    return doc


def skeleton_text():
    """The skeleton document with one joint per line."""
    doc = body.skeleton_document()
    lines = ["{"]
    for key in ("format", "version", "name"):
        lines.append(' "%s": %s,' % (key, json.dumps(doc[key])))
    lines.append(' "joints": [')
    for i, j in enumerate(doc["joints"]):
        lines.append("  " + json.dumps(j) + ("," if i + 1 < len(doc["joints"]) else ""))
    lines.append(" ],")
    lines.append(' "end_sites": [')
    for i, e in enumerate(doc["end_sites"]):
        lines.append("  " + json.dumps(e) + ("," if i + 1 < len(doc["end_sites"]) else ""))
    lines.append(" ]")
    lines.append("}")
    return "\n".join(lines) + "\n"


def compact(doc):
    """JSON with one key per line: readable diffs, modest size."""
    text = json.dumps(doc, indent=1, separators=(",", ": "))
    lines = text.split("\n")
    out = []
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.strip() == "{" and i + 1 < len(lines) and lines[i + 1].strip().startswith('"t"'):
            j = i
            depth = 0
            parts = []
            while True:
                s = lines[j].strip()
                depth += s.count("{") + s.count("[") - s.count("}") - s.count("]")
                parts.append(s)
                j += 1
                if depth <= 0:
                    break
            indent = line[: len(line) - len(line.lstrip())]
            joined = " ".join(parts).replace("{ ", "{").replace("[ ", "[").replace(" ]", "]")
            joined = joined.replace(" }", "}")
            out.append(indent + joined)
            i = j
            continue
        out.append(line)
        i += 1
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------- preview bake and checks


def bake(motion, times, poses):
    """Dense (root, rotations) frames at FPS through splines over the keys."""
    period = motion.duration if motion.loop else None
    key_t = times[:-1] if motion.loop else times
    n = len(key_t)
    drift = sub(poses[-1].root, poses[0].root) if motion.loop else (0.0, 0.0, 0.0)
    root_splines = []
    for c in range(3):
        vals = [poses[i].root[c] - drift[c] * key_t[i] / motion.duration for i in range(n)]
        root_splines.append(Spline(key_t, vals, period))
    rot_splines = []
    for j in range(len(body.JOINTS)):
        qs = []
        for i in range(n):
            q = poses[i].rot[j]
            if qs and sum(a * b for a, b in zip(q, qs[-1])) < 0.0:
                q = tuple(-c for c in q)
            qs.append(q)
        rot_splines.append([Spline(key_t, [q[c] for q in qs], period) for c in range(4)])
    frames = []
    count = int(round(motion.duration * FPS)) + 1
    for f in range(count):
        t = f / FPS
        root = tuple(root_splines[c](t) + drift[c] * t / motion.duration for c in range(3))
        rots = [qnormalize(tuple(s(t) for s in sp)) for sp in rot_splines]
        frames.append((t, root, rots))
    return frames


def check(motion, times, poses, verbose=True):
    problems = []
    frames = bake(motion, times, poses)
    worst = (0.0, "")
    for kind, items in (("keys", [(t, p.rot) for t, p in zip(times, poses)]),
                        ("frames", [(t, rots) for t, _, rots in frames])):
        for t, rots in items:
            for j, lim in enumerate(body.LIMITS):
                if not lim:
                    continue
                e = q_to_euler(lim[0], rots[j])
                for a in range(3):
                    deg = math.degrees(e[a])
                    over = max(lim[1][a] - deg, deg - lim[2][a])
                    if over > worst[0]:
                        worst = (over, "%s %s t=%.3f %s axis %d: %.1f deg outside %g..%g" % (
                            kind, body.JOINTS[j][0], t, lim[0], a, deg, lim[1][a], lim[2][a]))
    if worst[0] > 0.0:
        problems.append("limits: " + worst[1])
    reach = max(p.reach for p in poses)
    if reach > 1.0:
        problems.append("leg reach %.4f > 1 (the foot cannot reach its target)" % reach)
    # Foot skate over the authored stances: per stance, the horizontal travel of the foot's
    # pivot (whichever of heel, ankle and ball moved least between two frames), and of the
    # ankle alone.
    worlds = [(t, body.world(root, rots)) for t, root, rots in frames]
    skates, ankle_skates = [], []
    lowest = 1.0
    lowest_at = ""
    for side, track in motion.feet().items():
        run_pts, pivot, ankle = None, 0.0, 0.0
        for t, w in worlds + [(None, None)]:
            planted = t is not None and track.planted(t)
            if t is not None:
                pts = body.foot_points(w, side)
                for k, h in (("heel", pts["heel"][1]), ("tip", pts["tip"][1]),
                             ("ball", pts["ball"][1] - body.BALL_HEIGHT)):
                    if h < lowest:
                        lowest, lowest_at = h, "%s %s t=%.3f" % (side, k, t)
            if planted:
                if run_pts is not None:
                    d = [horizontal(sub(pts[k], run_pts[k])) for k in ("heel", "ankle", "ball")]
                    pivot += min(d)
                    ankle += d[1]
                run_pts = pts
            elif run_pts is not None:
                skates.append(pivot)
                ankle_skates.append(ankle)
                run_pts, pivot, ankle = None, 0.0, 0.0
    mean_skate = sum(skates) / len(skates) * 100 if skates else 0.0
    max_skate = max(skates) * 100 if skates else 0.0
    if mean_skate > 1.5 or max_skate > 3.0:
        problems.append("foot skate mean %.2f cm max %.2f cm" % (mean_skate, max_skate))
    if lowest < -0.01:
        problems.append("a foot goes %.1f cm below the ground (%s)" % (-lowest * 100, lowest_at))
    dist = horizontal(sub(frames[-1][1], frames[0][1]))
    loop_gap = 0.0
    if motion.loop:
        loop_gap = max(math.degrees(2 * math.acos(min(1.0, abs(sum(
            a * b for a, b in zip(frames[0][2][j], frames[-1][2][j]))))))
            for j in range(len(body.JOINTS)))
    if verbose:
        print("%-15s %4d keys %3d frames  speed %.2f m/s  reach %.3f  skate pivot mean %.2f "
              "max %.2f cm (ankle mean %.2f)  lowest %.1f cm  loop gap %.2f deg  limits %s" % (
                  motion.name, len(times), len(frames), dist / motion.duration, reach,
                  mean_skate, max_skate,
                  sum(ankle_skates) / max(1, len(ankle_skates)) * 100, lowest * 100, loop_gap,
                  "ok" if worst[0] <= 0.0 else "%.1f deg over" % worst[0]))
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="only check, write nothing")
    ap.add_argument("--out", default=DATA, help="folder to write to (default: data/)")
    args = ap.parse_args()
    failed = False
    if not args.check:
        with open(os.path.join(args.out, SKELETON_FILE), "w") as f:
            f.write(skeleton_text())
    for motion in clips.all_motions():
        times, poses = sample(motion)
        problems = check(motion, times, poses)
        for p in problems:
            print("  PROBLEM: " + p)
            failed = True
        if not args.check:
            with open(os.path.join(args.out, motion.name + ".json"), "w") as f:
                f.write(compact(clip_document(motion, times, poses)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
