"""The sample humanoid: its skeleton, forward kinematics and the pose-building blocks the clips
share (two-bone leg IK, foot tracks with heel-toe roll, spine/head stabilisation, arms).

Rest pose: a T-pose facing +Z, Y up, the character's left toward +X, arms along +-X with the
palms down. Units: metres, radians (degrees only when written to JSON).
"""

import math

from mkmath import (IDENTITY, add, cross, dot, euler_to_q, hermite, length, lerp, minjerk,
                    normalize, qaxis, qconj, qfrom_basis, qmul, qpow, qrot, scale, smoothstep,
                    sub)

D = math.radians

# (name, parent, offset from the parent in metres, limits of the left/centre joint:
#  (Euler order, min_deg, max_deg) in listed order, or None for a free joint).
# Right-side joints mirror their left twins (x -> -x): X angles keep their range, Y and Z
# angles swap and negate theirs.
_LEFT_AND_CENTRE = [
    ("Hips", None, (0.0, 0.95, 0.0), None),
    # Spine: X bends forward (+) / back (-), Z bends sideways, Y twists.
    ("Spine", "Hips", (0.0, 0.10, -0.01), ("XZY", (-25, -20, -25), (40, 20, 25))),
    ("Spine1", "Spine", (0.0, 0.12, 0.0), ("XZY", (-25, -20, -25), (40, 20, 25))),
    ("Spine2", "Spine1", (0.0, 0.12, 0.01), ("XZY", (-25, -20, -25), (40, 20, 25))),
    ("Neck", "Spine2", (0.0, 0.19, -0.01), ("XZY", (-40, -35, -60), (45, 35, 60))),
    ("Head", "Neck", (0.0, 0.10, 0.02), ("XZY", (-35, -30, -45), (35, 30, 45))),
    # Clavicle: Z elevates (+) / depresses, Y protracts (-, forward) / retracts, X twists.
    ("LeftShoulder", "Spine2", (0.03, 0.14, 0.0), ("ZYX", (-15, -25, -10), (35, 15, 10))),
    # Upper arm (bone along +X): Z raises (+) / lowers (-90 hangs at the side), Y swings forward
    # (-) / back, X twists about the bone (-90: externally rotated, palm forward when raised).
    ("LeftArm", "LeftShoulder", (0.15, 0.0, 0.0), ("ZYX", (-100, -90, -100), (95, 50, 80))),
    # Elbow: Y flexes (-) only, X pronates/supinates.
    ("LeftForeArm", "LeftArm", (0.29, 0.0, 0.0), ("YZX", (-150, -10, -90), (5, 10, 90))),
    # Wrist: Z flexes toward the palm (-) / extends, Y deviates, X barely twists.
    ("LeftHand", "LeftForeArm", (0.25, 0.0, 0.0), ("ZYX", (-80, -20, -20), (70, 30, 20))),
    # Hip: X flexes (-, thigh forward) / extends, Z abducts (+) / adducts, Y rotates
    # externally (+) / internally.
    ("LeftUpLeg", "Hips", (0.09, -0.01, 0.01), ("XZY", (-125, -30, -40), (30, 50, 45))),
    # Knee: X flexes (+) only; a few degrees of twist.
    ("LeftLeg", "LeftUpLeg", (0.0, -0.45, 0.0), ("XYZ", (-5, -15, -5), (150, 15, 5))),
    # Ankle: X plantarflexes (+, toes down) / dorsiflexes (-, 35 is a weight-bearing squat's
    # range with the knee bent), Z inverts/everts, Y turns the toes.
    ("LeftFoot", "LeftLeg", (0.0, -0.42, 0.0), ("XZY", (-35, -25, -30), (55, 25, 30))),
    # Toes: X extends (-, toes up relative to the foot) / flexes.
    ("LeftToeBase", "LeftFoot", (0.0, -0.05, 0.14), ("XYZ", (-70, -10, -10), (35, 10, 10))),
]

END_SITES = [
    ("Head", (0.0, 0.17, 0.0)),
    ("LeftHand", (0.18, 0.0, 0.0)),
    ("RightHand", (-0.18, 0.0, 0.0)),
    ("LeftToeBase", (0.0, -0.01, 0.06)),
    ("RightToeBase", (0.0, -0.01, 0.06)),
]

# The order the joints are listed in: spine, left arm, right arm, left leg, right leg.
_ORDER = ["Hips", "Spine", "Spine1", "Spine2", "Neck", "Head",
          "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand",
          "RightShoulder", "RightArm", "RightForeArm", "RightHand",
          "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase",
          "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"]


def _mirror_limits(limits):
    order, lo, hi = limits
    mlo, mhi = [], []
    for i, axis in enumerate(order):
        if axis == "X":
            mlo.append(lo[i])
            mhi.append(hi[i])
        else:
            mlo.append(-hi[i])
            mhi.append(-lo[i])
    return (order, tuple(mlo), tuple(mhi))


def _build():
    by_name = {}
    for name, parent, offset, limits in _LEFT_AND_CENTRE:
        by_name[name] = (name, parent, offset, limits)
        if name.startswith("Left"):
            rname = "Right" + name[4:]
            rparent = "Right" + parent[4:] if parent.startswith("Left") else parent
            roffset = (-offset[0], offset[1], offset[2])
            by_name[rname] = (rname, rparent, roffset, _mirror_limits(limits))
    joints = [by_name[n] for n in _ORDER]
    index = {j[0]: i for i, j in enumerate(joints)}
    return joints, index


JOINTS, INDEX = _build()
PARENT = [INDEX[j[1]] if j[1] else -1 for j in JOINTS]
OFFSET = [j[2] for j in JOINTS]
LIMITS = [j[3] for j in JOINTS]
# The Euler order each joint's keys are written in: its limits' order (the root: yaw first).
ORDER = [lim[0] if lim else "YXZ" for lim in LIMITS]

THIGH = 0.45
SHANK = 0.42
HIP_OFFSET = {"Left": OFFSET[INDEX["LeftUpLeg"]], "Right": OFFSET[INDEX["RightUpLeg"]]}
REST_HIPS_HEIGHT = OFFSET[0][1]
ANKLE_HEIGHT = REST_HIPS_HEIGHT + HIP_OFFSET["Left"][1] - THIGH - SHANK  # 0.07
# Points of the foot in the foot's frame (relative to the ankle): the heel's sole point, the
# ball (the toe joint) and the toe tip's sole.
HEEL = (0.0, -ANKLE_HEIGHT, -0.05)
BALL = OFFSET[INDEX["LeftToeBase"]]
BALL_HEIGHT = ANKLE_HEIGHT + BALL[1]  # 0.02


def skeleton_document():
    joints = []
    for name, parent, offset, limits in JOINTS:
        j = {"name": name, "parent": parent, "offset": [round(c, 4) for c in offset]}
        if limits:
            j["limits"] = {"order": limits[0], "min_deg": list(limits[1]),
                           "max_deg": list(limits[2])}
        joints.append(j)
    return {
        "format": "motionkb-skeleton",
        "version": 1,
        "name": "motionkb humanoid",
        "joints": joints,
        "end_sites": [{"parent": p, "offset": list(o)} for p, o in END_SITES],
    }


# ---------------------------------------------------------------- poses and kinematics


class Pose:
    """Root position (world) and local rotations by joint index (missing: identity)."""

    def __init__(self):
        self.root = (0.0, REST_HIPS_HEIGHT, 0.0)
        self.rot = [IDENTITY] * len(JOINTS)
        self.reach = 0.0  # the largest leg reach used, as a share of the leg's length

    def set(self, name, q):
        self.rot[INDEX[name]] = q


def world(root, rotations):
    """World (rotation, position) of every joint."""
    out = []
    for j, q in enumerate(rotations):
        p = PARENT[j]
        if p < 0:
            out.append((q, root))
        else:
            pq, pp = out[p]
            out.append((qmul(pq, q), add(pp, qrot(pq, OFFSET[j]))))
    return out


def yaw_q(angle):
    return qaxis("Y", angle)


def foot_q(yaw, pitch):
    """World rotation of a foot: yaw about Y, then pitch about the foot's X (+: toes down)."""
    return qmul(yaw_q(yaw), qaxis("X", pitch))


def hip_offset(side):
    return HIP_OFFSET[side]


def hip_world(side, root, hips_q):
    return add(root, qrot(hips_q, HIP_OFFSET[side]))


def solve_leg(pose, side, hips_q, ankle, fq, toe_pitch):
    """Two-bone IK: thigh and shank so the ankle reaches `ankle`, the knee toward the feet's
    and pelvis's forward direction; then the foot's world rotation fq and the toes' local
    pitch. Returns the reach (hip-ankle distance / leg length)."""
    hip = hip_world(side, pose.root, hips_q)
    d = sub(ankle, hip)
    dist = length(d)
    reach = dist / (THIGH + SHANK)
    dist = min(dist, (THIGH + SHANK) * 0.99999)
    dn = normalize(d)
    fwd = add(qrot(hips_q, (0.0, 0.0, 1.0)), qrot(fq, (0.0, 0.0, 1.0)))
    pole = sub(fwd, scale(dn, dot(fwd, dn)))
    pole = normalize(pole)
    cos_a = (THIGH * THIGH + dist * dist - SHANK * SHANK) / (2.0 * THIGH * dist)
    cos_a = max(-1.0, min(1.0, cos_a))
    sin_a = math.sqrt(1.0 - cos_a * cos_a)
    knee = add(hip, scale(add(scale(dn, cos_a), scale(pole, sin_a)), THIGH))
    # Thigh frame: y up the bone, z toward where the knee points, x the knee's hinge.
    yt = normalize(sub(hip, knee))
    zt = normalize(sub(pole, scale(yt, dot(pole, yt))))
    xt = cross(yt, zt)
    thigh = qfrom_basis(xt, yt, zt)
    ys = normalize(sub(knee, ankle))
    zs = cross(xt, ys)
    shank = qfrom_basis(xt, ys, zs)
    pose.set(side + "UpLeg", qmul(qconj(hips_q), thigh))
    pose.set(side + "Leg", qmul(qconj(thigh), shank))
    pose.set(side + "Foot", qmul(qconj(shank), fq))
    pose.set(side + "ToeBase", qaxis("X", toe_pitch))
    pose.reach = max(pose.reach, reach)
    return reach


def set_spine(pose, hips_q, thorax_q, head_q):
    """Spine joints share the turn from the pelvis to the thorax's world rotation; neck and
    head share the turn from the thorax to the head's."""
    total = qmul(qconj(hips_q), thorax_q)
    pose.set("Spine", qpow(total, 0.3))
    pose.set("Spine1", qpow(total, 0.3))
    pose.set("Spine2", qpow(total, 0.4))
    neck = qmul(qconj(thorax_q), head_q)
    pose.set("Neck", qpow(neck, 0.5))
    pose.set("Head", qpow(neck, 0.5))


def set_arm(pose, side, raise_deg, swing_deg, twist_deg, elbow_deg, wrist_deg=8.0,
            clavicle_raise_deg=0.0, clavicle_forward_deg=0.0, pronate_deg=0.0):
    """An arm from anatomical angles (degrees): raise 0 hangs at the side, 90 holds it out
    horizontally; swing forward (+); twist about the bone (- external); elbow and wrist
    flexion (+). Mirrored for the right side."""
    m = 1.0 if side == "Left" else -1.0
    pose.set(side + "Shoulder",
             euler_to_q("ZYX", (D(m * clavicle_raise_deg), D(-m * clavicle_forward_deg), 0.0)))
    pose.set(side + "Arm",
             euler_to_q("ZYX", (D(m * (raise_deg - 90.0)), D(-m * swing_deg), D(twist_deg))))
    pose.set(side + "ForeArm", euler_to_q("YZX", (D(-m * elbow_deg), 0.0, D(pronate_deg))))
    pose.set(side + "Hand", euler_to_q("ZYX", (D(-m * wrist_deg), 0.0, 0.0)))


# ---------------------------------------------------------------- feet


class Stance:
    """A foot on the ground from t_on to t_off: the heel lands at `heel` (x, z) with the toes
    up by -pitch_on, rolls flat by t_ff, the heel lifts at t_ho and the foot rolls about the
    ball to pitch_off (toes down) at toe-off. `lift`: the swing's clearance after it."""

    def __init__(self, t_on, t_ff, t_ho, t_off, heel, yaw, pitch_on=0.0, pitch_off=0.0,
                 lift=0.08, lift_peak=0.4, hold=(0.0, 0.0)):
        self.t_on, self.t_ff, self.t_ho, self.t_off = t_on, t_ff, t_ho, t_off
        self.heel = (heel[0], 0.0, heel[1])
        self.yaw = yaw
        self.pitch_on, self.pitch_off = pitch_on, pitch_off
        self.lift, self.lift_peak = lift, lift_peak
        # Shares of the following swing spent lifting straight up before moving on, and
        # setting down straight at its end (hold[1] is used by the stance the swing ends in).
        self.hold = hold
        flat = foot_q(yaw, 0.0)
        self.ankle_flat = sub(self.heel, qrot(flat, HEEL))
        self.ball = add(self.ankle_flat, qrot(flat, BALL))

    def rate_on(self):
        return -2.0 * self.pitch_on / (self.t_ff - self.t_on) if self.t_ff > self.t_on else 0.0

    def rate_off(self):
        return 2.0 * self.pitch_off / (self.t_off - self.t_ho) if self.t_off > self.t_ho else 0.0

    def state(self, t):
        """(ankle, foot rotation, toe pitch) at a time within the stance."""
        if t < self.t_ff:
            v = (t - self.t_on) / (self.t_ff - self.t_on)
            fq = foot_q(self.yaw, self.pitch_on * (1.0 - v) ** 2)
            return sub(self.heel, qrot(fq, HEEL)), fq, 0.0
        if t <= self.t_ho or self.t_off <= self.t_ho:
            return self.ankle_flat, foot_q(self.yaw, 0.0), 0.0
        v = (t - self.t_ho) / (self.t_off - self.t_ho)
        p = self.pitch_off * v * v
        fq = foot_q(self.yaw, p)
        return sub(self.ball, qrot(fq, BALL)), fq, -p


def _bump(u, peak):
    """0 at u = 0 and 1 with zero slope, 1 at u = peak (a skewed u^a (1-u)^b)."""
    if u <= 0.0 or u >= 1.0:
        return 0.0
    a = 2.0
    b = a * (1.0 - peak) / peak
    f = u ** a * (1.0 - u) ** b
    fmax = peak ** a * (1.0 - peak) ** b
    return f / fmax


def swing_state(s0, s1, t):
    """The foot between stances s0 and s1: the ball leaves and the heel arrives with zero
    velocity (minimum jerk, after lifting for s0.hold[0] of the swing and before setting down
    for s1.hold[1]), lifted by s0.lift; pitch continuous with both stances."""
    ts = s1.t_on - s0.t_off
    u = (t - s0.t_off) / ts
    a, b = s0.hold[0], s1.hold[1]
    w = min(1.0, max(0.0, (u - a) / (1.0 - a - b)))  # progress along the floor
    yaw = s0.yaw + (s1.yaw - s0.yaw) * smoothstep(w)
    pitch = hermite(s0.pitch_off, s1.pitch_on, s0.rate_off() * ts, s1.rate_on() * ts, u)
    fq = foot_q(yaw, pitch)
    ref = lerp(BALL, HEEL, smoothstep(w))
    p = lerp(s0.ball, s1.heel, minjerk(w))
    p = add(p, (0.0, s0.lift * _bump(u, s0.lift_peak), 0.0))
    toe = -s0.pitch_off * (1.0 - smoothstep(u / 0.4))
    return sub(p, qrot(fq, ref)), fq, toe


class FootTrack:
    """A foot's stances in time order; between them it swings."""

    def __init__(self, stances):
        self.stances = sorted(stances, key=lambda s: s.t_on)

    def state(self, t):
        ss = self.stances
        if t <= ss[0].t_off:
            return ss[0].state(max(t, ss[0].t_on))
        for i, s in enumerate(ss):
            if s.t_on <= t <= s.t_off:
                return s.state(t)
            if i + 1 < len(ss) and s.t_off < t < ss[i + 1].t_on:
                return swing_state(s, ss[i + 1], t)
        return ss[-1].state(ss[-1].t_off)

    def planted(self, t):
        return any(s.t_on <= t <= s.t_off for s in self.stances)


def foot_points(w, side):
    """World positions of a foot's ankle, heel sole, ball and toe tip from world transforms."""
    fq, fp = w[INDEX[side + "Foot"]]
    tq, tp = w[INDEX[side + "ToeBase"]]
    return {
        "ankle": fp,
        "heel": add(fp, qrot(fq, HEEL)),
        "ball": tp,
        "tip": add(tp, qrot(tq, (0.0, -0.01, 0.06))),
    }
