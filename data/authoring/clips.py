"""The sample clips as functions of time: each Motion builds a full pose (root position, local
rotation of every joint) at any time t; make_samples.py samples them at the key times.

Legs are placed by two-bone IK from authored foot tracks (body.FootTrack), so a planted foot
stays where it was put while the pelvis moves over it.
"""

import math

from body import (BALL, HEEL, SHANK, THIGH, D, FootTrack, Pose, Stance, foot_q, hip_offset,
                  set_arm, set_spine, solve_leg, yaw_q)
from mkmath import add, hermite, lerp, qaxis, qchain, qrot, smoothstep, sub

TAU = 2.0 * math.pi


def hips_rotation(yaw, tilt, roll):
    return qchain(qaxis("Y", yaw), qaxis("X", tilt), qaxis("Z", roll))


def heel_for_ankle(ankle_xz, yaw):
    """Heel sole point (x, z) of a flat foot whose ankle is at ankle_xz."""
    h = qrot(yaw_q(yaw), HEEL)
    return (ankle_xz[0] + h[0], ankle_xz[1] + h[2])


class Motion:
    name = ""
    group = ""
    description = ""
    tags = {}
    duration = 1.0
    loop = False
    cycles = 0          # gait cycles in a loop clip (0: not a gait)
    key_step = 1.0 / 15.0

    events = ()         # times that get a key of their own (contacts made and broken)

    def key_times(self):
        """Uniform keys every ~key_step, plus a key at each event (uniform keys closer than
        a third of a step to an event give way to it)."""
        n = int(round(self.duration / self.key_step))
        step = self.duration / n
        times = [i * step for i in range(n + 1)]
        for e in self.events:
            times = [t for t in times
                     if abs(t - e) > step / 3.0 or t in (0.0, self.duration) or t in self.events]
            times.append(e)
        return sorted(round(t, 6) for t in times)

    def feet(self):
        """The FootTrack of each side, for checks."""
        return {"Left": self.left, "Right": self.right}

    def floor(self, x, z):
        """Where a floor point (x, z) of the motion as authored goes, and the turn (radians
        about +Y) that goes with it there; None: no turn (straight motions)."""
        return x, z, None

    def turned(self, turn, q):
        return q if turn is None else qchain(qaxis("Y", turn), q)

    def legs(self, pose, hips_q):
        pose.set("Hips", hips_q)
        for side, track in (("Left", self.left), ("Right", self.right)):
            ankle, fq, toe = track.state(self.t)
            x, z, turn = self.floor(ankle[0], ankle[2])
            if turn is not None:
                ankle, fq = (x, ankle[1], z), self.turned(turn, fq)
            solve_leg(pose, side, hips_q, ankle, fq, toe)


# ---------------------------------------------------------------- walk and run


HARMONICS = (0, 2, 4, 6)


def _piecewise(points, x):
    """Smoothly interpolated (smoothstep) piecewise curve through (x, y) points."""
    if x <= points[0][0]:
        return points[0][1]
    for (x0, y0), (x1, y1) in zip(points, points[1:]):
        if x <= x1:
            return y0 + (y1 - y0) * smoothstep((x - x0) / (x1 - x0))
    return points[-1][1]


def _basis(harmonics, phi):
    out = []
    for h in harmonics:
        if h == 0:
            out.append(1.0)
        else:
            out += [math.cos(TAU * h * phi), math.sin(TAU * h * phi)]
    return out


def _fit_harmonics(samples, harmonics):
    """Least-squares coefficients of a periodic curve through (phase, value) samples."""
    rows = [(_basis(harmonics, phi), y) for phi, y in samples]
    k = len(rows[0][0])
    a = [[sum(r[0][i] * r[0][j] for r in rows) for j in range(k)] for i in range(k)]
    b = [sum(r[0][i] * r[1] for r in rows) for i in range(k)]
    for i in range(k):
        piv = max(range(i, k), key=lambda r: abs(a[r][i]))
        a[i], a[piv] = a[piv], a[i]
        b[i], b[piv] = b[piv], b[i]
        for r in range(k):
            if r != i:
                f = a[r][i] / a[i][i]
                a[r] = [a[r][j] - f * a[i][j] for j in range(k)]
                b[r] -= f * b[i]
    return [b[i] / a[i][i] for i in range(k)]


def _eval_harmonics(coef, harmonics, phi):
    return sum(c * v for c, v in zip(coef, _basis(harmonics, phi)))


class Gait(Motion):
    """A straight gait along +Z: left heel strike at phase 0, right at 0.5; the clip starts at
    phase `phase0`. Times in seconds, angles in degrees, lengths in metres."""

    def __init__(self, **p):
        self.p = p
        self.period = p["period"]
        self.speed = p["speed"]
        self.cycles = p["cycles"]
        self.duration = self.period * self.cycles
        self.key_step = self.period / p["keys_per_cycle"]
        self.loop = True
        t_period, v = self.period, self.speed
        stances = {"Left": [], "Right": []}
        for side, offset, sign in (("Left", 0.0, 1.0), ("Right", 0.5, -1.0)):
            for k in range(-2, self.cycles + 3):
                t_on = (k + offset - p["phase0"]) * t_period
                stances[side].append(Stance(
                    t_on, t_on + p["rocker"] * t_period, t_on + p["heel_off"] * t_period,
                    t_on + p["duty"] * t_period,
                    heel=(sign * p["width"], v * t_on + p["heel_ahead"]),
                    yaw=sign * D(p["toe_out"]), pitch_on=-D(p["strike_pitch"]),
                    pitch_off=D(p["toe_off_pitch"]), lift=p["lift"], lift_peak=p["lift_peak"],
                    hold=p["hold"]))
        self.left = FootTrack(stances["Left"])
        self.right = FootTrack(stances["Right"])
        self.fit_height()

    def hips(self, phi):
        p = self.p
        yaw = -D(p["pelvis_yaw"]) * math.cos(TAU * phi)
        roll = D(p["pelvis_roll"]) * math.sin(TAU * (phi + 0.1))
        return yaw, roll, hips_rotation(yaw, D(p["pelvis_tilt"]), roll)

    def fit_height(self):
        """The pelvis height curve: at each phase, the height that gives every stance leg its
        target knee flexion (p["knee"]: (stance fraction, degrees) pairs), least-squares fitted
        by a smooth periodic curve (harmonics 0, 2, 4 of the cycle), then lowered until no leg
        is stretched beyond p["max_reach"] of its length."""
        p = self.p
        samples = []
        n = 240
        for i in range(n):
            phi = i / n
            t = (phi - p["phase0"]) * self.period
            x = p["sway"] * math.sin(TAU * (phi - p["sway_lag"]))
            _, _, hq = self.hips(phi)
            ys = []
            for side, offset, track in (("Left", 0.0, self.left), ("Right", 0.5, self.right)):
                f = (phi - offset) % 1.0
                ankle = track.state(t)[0]
                off = qrot(hq, hip_offset(side))
                hip_xz = (x + off[0], self.speed * t + off[2])
                h = math.hypot(ankle[0] - hip_xz[0], ankle[2] - hip_xz[1])
                cap = (THIGH + SHANK) * (p["max_reach"] - 0.001)
                ys.append(ankle[1] + math.sqrt(max(0.0, cap * cap - h * h)) - off[1])
                if f > p["knee"][-1][0]:
                    continue
                knee = _piecewise(p["knee"], f)
                dist = math.sqrt(THIGH ** 2 + SHANK ** 2 + 2 * THIGH * SHANK * math.cos(D(knee)))
                if dist > h:
                    ys.append(ankle[1] + math.sqrt(dist * dist - h * h) - off[1])
            samples.append((phi, min(ys)))
        # Fit from below: lower the targets where the curve overshoots its constraint, refit.
        targets = list(samples)
        for _ in range(40):
            self.ycoef = _fit_harmonics(targets, HARMONICS)
            over = [self.height(phi) - y for phi, y in samples]
            if max(over) < 0.0005:
                break
            targets = [(phi, y - max(0.0, o)) for (phi, y), o in zip(targets, over)]
        for _ in range(200):
            worst = max(self._reach(i / 120) for i in range(120))
            if worst <= p["max_reach"]:
                break
            self.ycoef[0] -= 0.001

    def _reach(self, phi):
        self.t = (phi - self.p["phase0"]) * self.period
        pose = self.pose(self.t)
        return pose.reach

    def height(self, phi):
        return _eval_harmonics(self.ycoef, HARMONICS, phi)

    def pose(self, t):
        p = self.p
        self.t = t
        phi = t / self.period + p["phase0"]
        pose = Pose()
        x, z, turn = self.floor(p["sway"] * math.sin(TAU * (phi - p["sway_lag"])), self.speed * t)
        pose.root = (x, self.height(phi), z)
        yaw, roll, hips_q = self.hips(phi)
        hips_q = self.turned(turn, hips_q)
        self.legs(pose, hips_q)
        thorax = self.turned(turn, hips_rotation(-0.6 * yaw, D(p["lean"]), -0.3 * roll))
        head = self.turned(turn, hips_rotation(0.0, D(p["head_pitch"]), 0.0))
        set_spine(pose, hips_q, thorax, head)
        for side, sign in (("Left", -1.0), ("Right", 1.0)):
            c = sign * math.cos(TAU * (phi - p["arm_lag"]))
            set_arm(pose, side, raise_deg=p["arm_raise"], swing_deg=p["arm_mean"] + p["arm_swing"] * c,
                    twist_deg=0.0, elbow_deg=p["elbow"] + p["elbow_swing"] * c,
                    wrist_deg=p["wrist"], clavicle_forward_deg=3.0 * c)
        return pose


# walk_neutral's parameters (the curving walks bend the same walk).
WALK = dict(period=1.1, speed=1.30, cycles=2, keys_per_cycle=16, phase0=0.25,
            duty=0.61, rocker=0.10, heel_off=0.30, strike_pitch=14.0, toe_off_pitch=55.0,
            lift=0.075, lift_peak=0.38, hold=(0.06, 0.06), width=0.075, toe_out=6.0,
            heel_ahead=0.28,
            knee=((0.0, 4.0), (0.12, 14.0), (0.3, 5.0), (0.45, 6.0)), max_reach=0.999,
            sway=0.022, sway_lag=0.05,
            pelvis_yaw=6.0, pelvis_roll=3.0, pelvis_tilt=3.0, lean=3.0, head_pitch=2.0,
            arm_raise=8.0, arm_mean=4.0, arm_swing=16.0, arm_lag=0.04, elbow=18.0,
            elbow_swing=8.0, wrist=8.0)

def walk():
    m = Gait(**WALK)
    m.name = "walk_neutral"
    m.group = "samples/locomotion"
    m.description = ("A neutral walk along +Z: 2 gait cycles, 1.30 m/s, 110 steps/min, "
                     "heel strike to toe-off, opposite arm swing; loops.")
    m.tags = {"style": "neutral", "gait": "walk", "cycles": "2"}
    return m


class CurvedGait(Gait):
    """A gait bent onto a circle of `radius` metres (positive: curving left, toward +X):
    every floor point of the straight gait, planted feet included, is carried onto the circle
    by its distance along +Z (the arc length) and from the line (the radial offset), and every
    world rotation turned with the path there, so a planted foot stays planted and the turn
    rate is speed / radius. Not a loop: it ends turned."""

    def __init__(self, radius, **p):
        self.radius = radius
        super().__init__(**p)
        self.loop = False

    def floor(self, x, z):
        r, theta = self.radius - x, z / self.radius
        return self.radius - r * math.cos(theta), r * math.sin(theta), theta


CURVE_RADIUS = 4.0  # m: 1.30 m/s turns 18.6 deg/s


def walk_curve(side):
    """walk_neutral's walk on a circle of CURVE_RADIUS, to the left or the right, 3 cycles."""
    sign = 1.0 if side == "left" else -1.0
    m = CurvedGait(sign * CURVE_RADIUS, **dict(WALK, cycles=3))
    m.name = "walk_curve_" + side
    m.group = "samples/locomotion"
    turn = math.degrees(m.speed / CURVE_RADIUS)
    m.description = ("The neutral walk curving %s on a %.0f m circle: 3 gait cycles, 1.30 m/s, "
                     "%.1f deg/s, %.0f degrees in all." % (side, CURVE_RADIUS, turn,
                                                           turn * m.duration))
    m.tags = {"style": "neutral", "gait": "walk", "curve": side}
    return m


def walk_slow():
    """A slower, shorter-striding walk than walk_neutral: longer stance, less knee flexion at
    loading, less pelvis motion and arm swing."""
    m = Gait(period=1.25, speed=1.00, cycles=2, keys_per_cycle=18, phase0=0.25,
             duty=0.63, rocker=0.10, heel_off=0.32, strike_pitch=11.0, toe_off_pitch=48.0,
             lift=0.07, lift_peak=0.38, hold=(0.06, 0.06), width=0.08, toe_out=6.0,
             heel_ahead=0.25,
             knee=((0.0, 4.0), (0.12, 11.0), (0.3, 5.0), (0.45, 6.0)), max_reach=0.999,
             sway=0.026, sway_lag=0.05,
             pelvis_yaw=4.5, pelvis_roll=2.5, pelvis_tilt=3.0, lean=2.0, head_pitch=2.0,
             arm_raise=8.0, arm_mean=3.0, arm_swing=10.0, arm_lag=0.04, elbow=16.0,
             elbow_swing=5.0, wrist=8.0)
    m.name = "walk_slow"
    m.group = "samples/locomotion"
    m.description = ("A slow walk along +Z: 2 gait cycles, 1.0 m/s, 96 steps/min, shorter "
                     "strides and less arm swing than the neutral walk; loops.")
    m.tags = {"style": "slow", "gait": "walk", "cycles": "2"}
    return m


def walk_fast():
    """A brisk walk: longer strides, shorter stance, more knee flexion at loading, more pelvis
    rotation and arm swing, a little more lean."""
    m = Gait(period=1.0, speed=1.60, cycles=2, keys_per_cycle=16, phase0=0.25,
             duty=0.59, rocker=0.10, heel_off=0.29, strike_pitch=16.0, toe_off_pitch=58.0,
             lift=0.08, lift_peak=0.38, hold=(0.06, 0.06), width=0.07, toe_out=5.0,
             heel_ahead=0.31,
             knee=((0.0, 5.0), (0.12, 17.0), (0.3, 6.0), (0.45, 7.0)), max_reach=0.999,
             sway=0.018, sway_lag=0.05,
             pelvis_yaw=8.0, pelvis_roll=3.5, pelvis_tilt=3.5, lean=4.0, head_pitch=2.0,
             arm_raise=8.0, arm_mean=5.0, arm_swing=22.0, arm_lag=0.04, elbow=24.0,
             elbow_swing=11.0, wrist=8.0)
    m.name = "walk_fast"
    m.group = "samples/locomotion"
    m.description = ("A fast walk along +Z: 2 gait cycles, 1.6 m/s, 120 steps/min, longer "
                     "strides and more arm swing than the neutral walk; loops.")
    m.tags = {"style": "fast", "gait": "walk", "cycles": "2"}
    return m


def run():
    m = Gait(period=0.75, speed=2.9, cycles=2, keys_per_cycle=12, phase0=0.15,
             duty=0.335, rocker=0.05, heel_off=0.17, strike_pitch=6.0, toe_off_pitch=45.0,
             lift=0.26, lift_peak=0.36, hold=(0.03, 0.03), width=0.06, toe_out=5.0, heel_ahead=0.30,
             knee=((0.0, 18.0), (0.16, 40.0), (0.335, 14.0)), max_reach=0.999,
             sway=0.012, sway_lag=0.05,
             pelvis_yaw=6.0, pelvis_roll=3.0, pelvis_tilt=6.0, lean=9.0, head_pitch=2.0,
             arm_raise=12.0, arm_mean=12.0, arm_swing=32.0, arm_lag=0.05, elbow=88.0,
             elbow_swing=14.0, wrist=10.0)
    m.name = "run_neutral"
    m.group = "samples/locomotion"
    m.description = ("A neutral run along +Z: 2 gait cycles, 2.9 m/s, 160 steps/min, "
                     "a flight phase between steps, elbows bent; loops.")
    m.tags = {"style": "neutral", "gait": "run", "cycles": "2"}
    return m


# ---------------------------------------------------------------- standing motions


def planted_track(ankle_xz, yaw):
    return FootTrack([Stance(-100.0, -100.0, 100.0, 100.0, heel_for_ankle(ankle_xz, yaw), yaw)])


class Idle(Motion):
    """Standing: weight shifting side to side, breathing, glancing around; a 4 s loop."""

    def __init__(self):
        self.name = "idle_breathing"
        self.group = "samples/idle"
        self.description = ("Standing at ease: a slow weight shift, breathing in the chest and "
                            "shoulders, small glances; a 4 s loop.")
        self.tags = {"style": "neutral"}
        self.duration = 4.0
        self.loop = True
        self.key_step = 0.25
        self.left = planted_track((0.11, 0.0), D(8.0))
        self.right = planted_track((-0.11, 0.0), D(-8.0))

    def pose(self, t):
        self.t = t
        w = TAU * t / self.duration
        pose = Pose()
        pose.root = (0.022 * math.sin(w), 0.942 - 0.003 * math.cos(2.0 * w),
                     0.008 * math.sin(w + 1.2))
        hips_q = hips_rotation(D(2.0) * math.sin(w + 0.8), D(2.0), D(2.5) * math.sin(w))
        self.legs(pose, hips_q)
        breath = math.sin(w)  # in: chest up and back, shoulders up
        thorax = hips_rotation(D(1.0) * math.sin(w + 0.4), D(2.0) - D(1.2) * breath,
                               -D(1.2) * math.sin(w))
        head = hips_rotation(D(5.0) * math.sin(w + 2.0), D(3.0) + D(1.5) * math.sin(2.0 * w),
                             D(1.0) * math.sin(w))
        set_spine(pose, hips_q, thorax, head)
        for side, sign in (("Left", 1.0), ("Right", -1.0)):
            set_arm(pose, side, raise_deg=6.0 + 0.8 * breath, swing_deg=3.0 + 1.5 * sign *
                    math.sin(w + 0.5), twist_deg=0.0, elbow_deg=12.0 + 2.0 * math.sin(w),
                    wrist_deg=10.0, clavicle_raise_deg=1.5 + 1.5 * breath)
        return pose


class TurnLeft(Motion):
    """Turning on the spot to the left by 90 degrees in three steps (left, right, left)."""

    def __init__(self, angle_deg=90.0):
        self.name = "turn_left_90"
        self.group = "samples/locomotion"
        self.description = ("Standing, then turning on the spot 90 degrees to the left in three "
                            "steps (left foot, right foot, left foot), then standing.")
        self.tags = {"style": "neutral", "turn_deg": "90"}
        self.duration = 2.4
        self.loop = False
        self.key_step = 1.0 / 15.0
        a = D(angle_deg)
        self.angle = a
        half_width = 0.10
        toe_out = D(6.0)

        def place(side, heading):
            sign = 1.0 if side == "Left" else -1.0
            p = qrot(yaw_q(heading), (sign * half_width, 0.0, 0.0))
            yaw = heading + sign * toe_out
            return heel_for_ankle((p[0], p[2]), yaw), yaw

        def flat(t_on, t_off, side, heading, lift=0.07):
            heel, yaw = place(side, heading)
            return Stance(t_on, t_on, t_off - 0.12, t_off, heel, yaw, pitch_off=D(12.0),
                          lift=lift, lift_peak=0.45, hold=(0.2, 0.15))

        self.left = FootTrack([flat(-100.0, 0.45, "Left", 0.0), flat(0.85, 1.45, "Left", a / 2),
                               flat(1.85, 100.0, "Left", a)])
        self.right = FootTrack([flat(-100.0, 0.95, "Right", 0.0), flat(1.35, 100.0, "Right", a)])
        # Who carries the weight: 1 on the left foot, 0 on the right.
        self.swings = [(0.45, 0.85, "Left"), (0.95, 1.35, "Right"), (1.45, 1.85, "Left")]

    def heading(self, t):
        """The pelvis faces between the feet (their mean yaw), leading them a little."""
        yl = self.left.state(t)[1]
        yr = self.right.state(t)[1]
        fl = qrot(yl, (0.0, 0.0, 1.0))
        fr = qrot(yr, (0.0, 0.0, 1.0))
        return math.atan2(fl[0] + fr[0], fl[2] + fr[2])

    def pose(self, t):
        self.t = t
        pose = Pose()
        psi = self.heading(min(t + 0.12, self.duration))
        # The weight moves onto the stance foot before each swing and back after it.
        shift = 0.0
        for t0, t1, side in self.swings:
            s = smoothstep((t - (t0 - 0.2)) / 0.2) * (1.0 - smoothstep((t - t1) / 0.2))
            shift += (-1.0 if side == "Left" else 1.0) * s
        la = self.left.state(t)[0]
        ra = self.right.state(t)[0]
        mid = lerp(la, ra, 0.5)
        side_vec = sub(la, ra)
        x = mid[0] + 0.3 * shift * side_vec[0]
        z = mid[2] + 0.3 * shift * side_vec[2] - 0.01
        dip = 0.012 * sum(math.sin(math.pi * min(1.0, max(0.0, (t - t0) / (t1 - t0))))
                          for t0, t1, _ in self.swings)
        pose.root = (x, 0.942 - dip, z)
        hips_q = hips_rotation(psi, D(2.0), D(3.0) * shift)
        self.legs(pose, hips_q)
        thorax = hips_rotation(self.heading(min(t + 0.25, self.duration)), D(3.0), 0.0)
        head = hips_rotation(self.heading(min(t + 0.4, self.duration)), D(3.0), 0.0)
        set_spine(pose, hips_q, thorax, head)
        for side in ("Left", "Right"):
            set_arm(pose, side, raise_deg=8.0 + 4.0 * abs(shift), swing_deg=4.0, twist_deg=0.0,
                    elbow_deg=15.0, wrist_deg=10.0)
        return pose


class Jump(Motion):
    """A two-footed vertical jump: crouch with the arms back, push off swinging them up, about
    0.42 s in the air, land on the balls of the feet, absorb and stand up."""

    T_CROUCH0, T_CROUCH1, T_RISE, T_TAKEOFF = 0.35, 0.85, 0.97, 1.10
    TAKEOFF_Y, TAKEOFF_V, G = 1.00, 2.06, 9.81
    TAKEOFF_PITCH, LAND_PITCH = D(34.0), D(24.0)
    LOW = 0.73  # the pelvis at the bottom of the countermovement

    def __init__(self):
        self.name = "jump_vertical"
        self.group = "samples/jump"
        self.description = ("A standing two-footed vertical jump: countermovement with an arm "
                            "swing, about 0.4 s of flight, a ball-of-foot landing, recovery.")
        self.tags = {"style": "neutral"}
        self.duration = 2.6
        self.loop = False
        self.key_step = 1.0 / 15.0
        self.stand = 0.945
        self.plants = {"Left": ((0.11, 0.0), D(7.0)), "Right": ((-0.11, 0.0), D(-7.0))}
        # Landing: the balls touch when the pelvis has fallen to ankle height + the leg drop.
        self.t_land = self._landing_time()
        self.t_flat = self.t_land + 0.14
        self.v_land = self.TAKEOFF_V - self.G * (self.t_land - self.T_TAKEOFF)
        self.events = (self.T_TAKEOFF - 0.03, self.T_TAKEOFF, self.T_TAKEOFF + 0.03,
                       self.t_land - 0.03, self.t_land, self.t_land + 0.03)

        class _Track:
            def __init__(track, side):
                track.side = side

            def state(track, t):
                return self.foot(track.side, t)

            def planted(track, t):
                return t <= self.T_TAKEOFF or t >= self.t_land

        self.left = _Track("Left")
        self.right = _Track("Right")

    def ankle_on_ball(self, pitch):
        """Ankle height with the foot rolled about its planted ball by `pitch`."""
        return -qrot(foot_q(0.0, pitch), BALL)[1] + (0.07 + BALL[1])

    def drop(self, t):
        """Vertical distance from the pelvis to the ankles during the flight."""
        t0 = self.TAKEOFF_Y - self.ankle_on_ball(self.TAKEOFF_PITCH)
        u = (t - self.T_TAKEOFF) / 0.42
        return t0 - 0.02 * u - 0.09 * math.sin(math.pi * min(1.0, max(0.0, u))) ** 2

    def flight_y(self, t):
        s = t - self.T_TAKEOFF
        return self.TAKEOFF_Y + self.TAKEOFF_V * s - 0.5 * self.G * s * s

    def _landing_time(self):
        t = self.T_TAKEOFF + 0.3
        target = self.ankle_on_ball(self.LAND_PITCH)
        while self.flight_y(t) - self.drop(t) > target:
            t += 1e-4
        return t

    def pelvis_y(self, t):
        if t < self.T_CROUCH0:
            return self.stand
        if t < self.T_CROUCH1:
            return self.stand + (self.LOW - self.stand) * smoothstep(
                (t - self.T_CROUCH0) / (self.T_CROUCH1 - self.T_CROUCH0))
        if t < self.T_TAKEOFF:
            h = self.T_TAKEOFF - self.T_CROUCH1
            return hermite(self.LOW, self.TAKEOFF_Y, 0.0, self.TAKEOFF_V * h,
                           (t - self.T_CROUCH1) / h)
        if t < self.t_land:
            return self.flight_y(t)
        y_land = self.flight_y(self.t_land)
        t_low = self.t_land + 0.30
        if t < t_low:
            return hermite(y_land, 0.78, self.v_land * 0.30, 0.0, (t - self.t_land) / 0.30)
        return 0.78 + (self.stand - 0.78) * smoothstep((t - t_low) / 0.55)

    def envelope(self, t):
        """How deep in the jump's effort the body is: lean, arm swing (degrees)."""
        keys = [(0.0, 0.0, 0.0), (self.T_CROUCH0, 0.0, 0.0), (self.T_CROUCH1, 34.0, -45.0),
                (self.T_TAKEOFF, -4.0, 70.0), (self.T_TAKEOFF + 0.2, 4.0, 45.0),
                (self.t_land, 6.0, 20.0), (self.t_land + 0.3, 28.0, -12.0),
                (self.t_land + 0.85, 2.0, 2.0), (self.duration, 0.0, 0.0)]
        for (t0, l0, a0), (t1, l1, a1) in zip(keys, keys[1:]):
            if t <= t1:
                s = smoothstep((t - t0) / (t1 - t0))
                return l0 + (l1 - l0) * s, a0 + (a1 - a0) * s
        return 0.0, 0.0

    def foot(self, side, t):
        (ax, az), yaw = self.plants[side]
        flat = foot_q(yaw, 0.0)
        ankle_flat = (ax, 0.07, az)
        ball = add(ankle_flat, qrot(flat, BALL))
        if t <= self.T_RISE:
            return ankle_flat, flat, 0.0
        if t <= self.T_TAKEOFF:
            v = (t - self.T_RISE) / (self.T_TAKEOFF - self.T_RISE)
            p = self.TAKEOFF_PITCH * v * v
        elif t < self.t_land:
            u = (t - self.T_TAKEOFF) / (self.t_land - self.T_TAKEOFF)
            p = hermite(self.TAKEOFF_PITCH, self.LAND_PITCH, 0.0, 0.0, u) + D(8.0) * math.sin(
                math.pi * u)
            fq = foot_q(yaw, p)
            ankle_y = self.flight_y(t) - self.drop(t)
            off = qrot(fq, BALL)
            return (ball[0] - off[0], ankle_y, ball[2] - off[2]), fq, -p * (1.0 - math.sin(
                math.pi * u))
        elif t < self.t_flat:
            v = (t - self.t_land) / (self.t_flat - self.t_land)
            p = self.LAND_PITCH * (1.0 - v) ** 2
        else:
            return ankle_flat, flat, 0.0
        fq = foot_q(yaw, p)
        return sub(ball, qrot(fq, BALL)), fq, -p

    def pose(self, t):
        self.t = t
        pose = Pose()
        lean, arms = self.envelope(t)
        # Squatting sends the hips back over the heels while the chest leans forward.
        pose.root = (0.0, self.pelvis_y(t), 0.01 - 0.0045 * lean)
        hips_q = hips_rotation(0.0, D(0.45 * lean), 0.0)
        self.legs(pose, hips_q)
        thorax = hips_rotation(0.0, D(lean), 0.0)
        head = hips_rotation(0.0, D(0.25 * lean), 0.0)
        set_spine(pose, hips_q, thorax, head)
        for side in ("Left", "Right"):
            set_arm(pose, side, raise_deg=10.0 + 0.1 * abs(arms), swing_deg=arms, twist_deg=0.0,
                    elbow_deg=15.0 + 0.25 * abs(arms), wrist_deg=10.0)
        return pose


class Wave(Motion):
    """Standing with the weight on the left foot, raising the right arm and waving."""

    T_UP0, T_UP1, T_DOWN0, T_DOWN1 = 0.2, 0.8, 2.6, 3.2
    WAVE_HZ = 2.0

    def __init__(self):
        self.name = "wave_right"
        self.group = "samples/gesture"
        self.description = ("Standing, raising the right arm (elbow above the shoulder, palm "
                            "forward) and waving the hand side to side four times, lowering it.")
        self.tags = {"style": "neutral", "hand": "right"}
        self.duration = 3.4
        self.loop = False
        self.key_step = 1.0 / 16.0
        self.left = planted_track((0.11, 0.0), D(8.0))
        self.right = planted_track((-0.11, 0.0), D(-8.0))

    def pose(self, t):
        self.t = t
        pose = Pose()
        up = smoothstep((t - self.T_UP0) / (self.T_UP1 - self.T_UP0)) * (
            1.0 - smoothstep((t - self.T_DOWN0) / (self.T_DOWN1 - self.T_DOWN0)))
        w = TAU * t / 3.4
        pose.root = (0.015 + 0.012 * up + 0.004 * math.sin(w), 0.945, 0.005)
        hips_q = hips_rotation(D(-3.0) * up, D(2.0), D(2.0) * up)
        self.legs(pose, hips_q)
        thorax = hips_rotation(D(3.0) * up, D(1.0), D(-3.0) * up)
        head = hips_rotation(D(-6.0) * up, D(2.0), D(-4.0) * up)
        set_spine(pose, hips_q, thorax, head)
        set_arm(pose, "Left", raise_deg=6.0, swing_deg=2.0, twist_deg=0.0, elbow_deg=12.0,
                wrist_deg=10.0)
        osc = math.sin(TAU * self.WAVE_HZ * max(0.0, t - self.T_UP1 + 0.1))
        wave = smoothstep((t - self.T_UP1 + 0.15) / 0.2) * (
            1.0 - smoothstep((t - self.T_DOWN0 + 0.1) / 0.2))
        set_arm(pose, "Right", raise_deg=6.0 + 96.0 * up, swing_deg=3.0 + 17.0 * up,
                twist_deg=-88.0 * up, elbow_deg=12.0 + 73.0 * up + 26.0 * wave * osc,
                wrist_deg=10.0 - 25.0 * up - 12.0 * wave * math.sin(
                    TAU * self.WAVE_HZ * max(0.0, t - self.T_UP1 + 0.1) - 0.6),
                clavicle_raise_deg=10.0 * up)
        return pose


def all_motions():
    return [walk(), walk_slow(), walk_fast(), run(), walk_curve("left"), walk_curve("right"),
            Idle(), TurnLeft(), Jump(), Wave()]
