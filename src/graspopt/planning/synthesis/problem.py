"""The grasp-synthesis NLP over the grasping fingers' joints and the object's position.

Variables ``z = (x, m[, e])``: x the joint values of the grasping fingers (every other joint
stays at the rest configuration given per solve), m the object's centre of mass in the world
frame W [m], and for a cube the unit outward normal e of the face finger A touches (finger B
touches the opposite face, −e). With, per finger f, its contact c_f, pad normal n_f and
distal direction d_f (:mod:`graspopt.solvers.nlp.expressions`)::

    max_z   w_m M + w_l L + w_c K                                       (the measure Q, below)
    s.t.    c_f on the surface                                          sphere: |c_f − m| = R
                                                                        cube:   (c_f − m)·e_f = h,
                                                                                |(c_f − m)_i| <= h − e (i ⟂ e_f)
            the pad faces the object: angle(n_f, inward normal) <= facing tolerance
            the fingers' other joints and link midpoints outside the object by a clearance
            (and the palm's origin and the other fingers' bases)
            the contacts at least the object's half-width apart
            some line of the 16-line test holds with margin >= m_min
                                                  (:func:`graspopt.solvers.nlp.some_line.some_line_sx`)
            lower + δ <= x <= upper − δ           (δ a fraction of each joint's range)

**Spherical fingertips on a cube** (a finger whose tip is a collision sphere of radius ρ on its
contact frame, :attr:`~graspopt.model.hand.Finger.tip_sphere`: the Allegro's): the contact is
where the face meets the sphere, ``c_f = s_f − ρ e_f`` with s_f the contact frame (the sphere's
centre), its normal −e_f (:mod:`graspopt.model.placed`). The surface, face and equilibrium rows
use that point and normal, and the facing row becomes two rows that keep it on the sphere's
exposed quarter, ``−e_f · d_f >= 0`` (beyond the distal link, whose collision box ends at the
sphere's centre in the Allegro URDF) and ``−e_f · n_f >= 0`` (on the pad's side); the
facing tolerance does not apply to them. The grasp is then made on the hand with these contacts
placed (:func:`~graspopt.model.placed.place_contacts`). The room rows keep reaching with the
sphere's centre (the placed point moves with it up to the tip's small turn). Measured on the
Allegro's 50 mm cube: with the fixed pad both pads sat on the 10° facing bound (conditioning
0.094, no grasp with room, 0/10 motions); with the contact on the tip sphere, thumb+ring with
5 mm room, 34° margin, conditioning 0.79, 10/10.

e_f = ±e is the outward normal of the face finger f touches. The in-face offset is bounded by
the disc inscribed in the face, so the cube's turn about e does not matter to the contacts;
its other two axes are completed from e and a fixed helper axis (the world axis least aligned
with e at the start), ``a = unit(helper × e)``, ``b = e × a``. The distal joint and link are
not in the clearance set: with the pad facing the surface the distal link is tangent to a
sphere, and lies in a cube's face plane (the paper's flat-pad cube grasp). A cube's "outside"
is written as ``|p − m|_8 >= 3^{1/8} (h + clearance)`` in the cube's axes, which
implies ``|p − m|_∞ >= h + clearance`` (the L8 norm is at most 3^{1/8} times the L∞ norm).

The contacts are kept half the object's width apart because two clearance boxes that nearly
touch make a near-zero corner-to-corner line whose direction is arbitrary — the 16-line test
then "holds" for two pads pressing side by side on the object's top (seen on the Allegro's
index and middle fingers before this constraint); a real pinch has its contacts about a width
apart.

**The measure Q** (each term in [0, 1], larger is better; weights
:class:`~graspopt.planning.synthesis.SynthesisWeights`):

- M, equilibrium margin: the smooth best-line value of ``some_line_sx`` at the full cone
  (m = 0) divided by ``sin 2λ`` (≈ the margin in rad, ``d cos²θ/dθ = −sin 2θ``) and by λ;
- L, distance to the joint limits: a soft minimum over the fingers' joints of the room
  ``v = 1 − ((x − mid)/half)²``, ``L = −log(mean e^{−k v}) / k`` with k = :data:`LIMIT_SHARPNESS`
  (between the smallest v and their mean);
- R, room to reach: the mean over fingers of ``1 − ρ²``, ρ the distance from the finger's
  first joint to its contact over the finger's stretched length — 0 for a stretched finger,
  which is at its workspace's outer edge (the Allegro thumb's synthesised pinch sat there
  with the three terms above, and no motion away from the palm could start);
- K, contact-Jacobian conditioning: the mean over fingers of ``det(J Jᵀ)^{1/3} / (tr(J Jᵀ)/3)``,
  J the contact point's 3×n Jacobian in the finger's joints — the geometric over the
  arithmetic mean of J's squared singular values: 1 for an isotropic finger, 0 at a singularity.

**Motion room** (``room=True``; the distance ρ_room [m] is a parameter): per grasping finger f
and world direction ``e_k`` of :data:`ROOM_DIRECTIONS` (±x, ±y, ±z), auxiliary joint values
``y_{f,k}`` of that finger's joints are variables too, with::

    c_f(y_{f,k}) = c_f(x) + ρ_room e_k          (3 rows, scaled by the object's size)
    lower + δ <= y_{f,k} <= upper − δ

so every contact keeps reach ρ_room in each direction a study's ±5 mm motion moves it (a
contact on its workspace's edge, the Allegro thumb's, has none outward). Only the contact is
constrained at ``y``: the auxiliary poses are witnesses of reach, not grasps (no clearance or
facing rows). With ``room=False`` none of this is built. The two-finger room NLP starts from the
grasp without room and its IPOPT multipliers (:data:`_WARM_IPOPT`).
"""

from __future__ import annotations

import math
import threading
from collections.abc import Sequence

import casadi as ca
import numpy as np

from ...contact.materials import SoftContact
from ...model.chain import frame_chain
from ...model.hand import Hand
from ...model.symbolic import frame_placement_sx
from ...solvers.nlp.expressions import _finger_sx, _FingerSX, _joint_frame_id
from ...solvers.nlp.some_line import some_line_sx

__all__ = ["KINDS", "ROOM_DIRECTIONS", "SynthesisNLP"]

KINDS = ("sphere", "cube")

#: The world directions of the motion-room targets, in order: +x, −x, +y, −y, +z, −z.
ROOM_DIRECTIONS = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=float)

_IPOPT = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.tol": 1e-9,
    "ipopt.constr_viol_tol": 1e-11,
    "ipopt.max_iter": 100,  # successful starts take 15-110 iterations on the Allegro
    "ipopt.mu_strategy": "adaptive",
    "print_time": False,
    "show_eval_warnings": False,
}

#: IPOPT settings of the NLP with room, which is solved from a grasp without room (a warm start):
#: a small initial barrier and bound push keep IPOPT near that start. Measured on both Allegros
#: (60 mm sphere, the 6 room solves of a search): with IPOPT's defaults every one of the left
#: hand's ran out of its 100 iterations; with these 3 of 6 converged in 22-65 iterations.
_ROOM_IPOPT = {"ipopt.mu_init": 1e-3, "ipopt.bound_push": 1e-6, "ipopt.bound_frac": 1e-6}

#: The two-finger room NLP also starts from the multipliers of the grasp without room (its rows
#: are the same, the room rows' multipliers start at 0): IPOPT's warm start. Measured on the 60 mm
#: sphere (the room solves of one fingers=None search: iterations, accepted): Allegro right 663 ->
#: 401, 3 -> 4, its grasp index+thumb at measure 1.09 (thumb+middle at 0.80 before); TriFinger
#: 211 -> 107, 4 -> 5. The pair middle+thumb alone no longer keeps the room (index+thumb now does).
_WARM_IPOPT = {
    "ipopt.warm_start_init_point": "yes",
    "ipopt.warm_start_bound_push": 1e-6,
    "ipopt.warm_start_mult_bound_push": 1e-6,
}

#: Sharpness of the soft minimum over joints in the limits term L (module docstring). Chosen:
#: 10 — a joint at its bound pulls L down by about a tenth even among eight joints at mid-range
#: (the mean alone let the optimiser park distal joints on their bounds, where no motion is left).
LIMIT_SHARPNESS = 10.0

#: 3^{1/8}: the L8 norm is at most this times the L∞ norm in three dimensions.
_L8_FACTOR = 3.0 ** (1.0 / 8.0)


def _placed_sx(g: _FingerSX, u: ca.SX, radius: float) -> _FingerSX:
    """The contact geometry of a tip sphere centred at ``g.c`` touching along the unit normal ``u`` (object-wards).

    The point ``c + ρ u``, normal u, distal direction d taken perpendicular to u (as
    :class:`~graspopt.model.hand.Finger` with a ``contact_normal`` has it).
    """
    dv = g.d - ca.dot(g.d, u) * u
    d = dv / ca.norm_2(dv)
    return _FingerSX(c=g.c + radius * u, d=d, n=u, t2=ca.cross(u, d))


def _chain_length(hand: Hand, finger) -> float:  # noqa: ANN001
    """The finger's full reach: its first joint to its contact along the links, stretched [m].

    The distances between consecutive joint origins (and from the last joint to the contact)
    are constant — each pair sits on one rigid link — so they are read at the neutral pose.
    """
    q = hand.neutral()
    pts = [hand.frame_placement(hand.model.names[j], q).translation for j in finger.joint_ids]
    pts.append(hand.contact_points(q)[finger.name])
    return float(sum(np.linalg.norm(b - a) for a, b in zip(pts[:-1], pts[1:], strict=True)))


class SynthesisNLP:
    """The synthesis NLP of one finger set and object kind, built once, solved per start.

    Args:
        hand: The hand.
        fingers: The grasping fingers (two, for the 16-line test).
        kind: ``"sphere"`` or ``"cube"``.
        contact: The soft contact (r [m] of the clearance boxes).
        n_fixed: Number of fixed points (other fingers, palm) that must stay outside the object.
        room: Build the motion-room rows and auxiliary variables (module docstring).
        equilibrium: None for two fingers (the smooth 16-line test, contacts a half-width
            apart), or a form whose ``build`` adds the equilibrium rows, variables and its own
            distance rows instead
            (:class:`~graspopt.solvers.nlp.forces.ForceEquilibrium`: n fingers, a load).

    Attributes:
        row_names: A name per constraint row (for the residual reports).
    """

    def __init__(
        self,
        hand: Hand,
        fingers: Sequence[str],
        kind: str,
        contact: SoftContact,
        n_fixed: int,
        room: bool = False,
        equilibrium: object = None,
    ) -> None:
        self.hand = hand
        self.form = equilibrium
        self.has_room = bool(room)
        self.fingers = tuple(fingers)
        self.kind = kind
        self.lock = threading.Lock()  # one CasADi solver instance: one solve at a time
        model = hand.model
        objs = [hand.finger(f) for f in self.fingers]
        self.q_indices = [i for fo in objs for i in fo.q_indices]
        nx = len(self.q_indices)
        x = ca.SX.sym("x", nx)
        m = ca.SX.sym("m", 3)
        q_rest = ca.SX.sym("q_rest", hand.nq)
        thr = ca.SX.sym("cos2_threshold")  # cos²(λ − m_min)
        c2lam = ca.SX.sym("cos2_lambda")
        s2lam = ca.SX.sym("sin2lam_times_lambda")  # sin(2λ) λ
        size = ca.SX.sym("size")  # R (sphere) or h (cube) [m]
        edge = ca.SX.sym("edge")  # a cube contact's least distance to a face edge [m]
        cos_face = ca.SX.sym("cos_facing")
        clear = ca.SX.sym("clearance")
        helper = ca.SX.sym("helper", 3)  # a unit vector away from the cube's face normal
        fixed = ca.SX.sym("fixed", 3 * n_fixed)
        weights = ca.SX.sym("weights", 4)
        room_d = ca.SX.sym("room")  # the motion-room distance [m]
        lo, hi = hand.lower[self.q_indices], hand.upper[self.q_indices]
        pos = {i: k for k, i in enumerate(self.q_indices)}
        qs = ca.vertcat(*[x[pos[i]] if i in pos else q_rest[i] for i in range(hand.nq)])
        geo = [_finger_sx(hand, fo, qs) for fo in objs]
        centres = [g.c for g in geo]  # the contact frames (a tip sphere's centre; geo may be placed below)

        rows: list[ca.SX] = []
        lbg: list[float] = []
        ubg: list[float] = []
        names: list[str] = []

        def add(name: str, expr: ca.SX, lower: float, upper: float = math.inf) -> None:
            rows.append(expr)
            lbg.append(lower)
            ubg.append(upper)
            names.append(name)

        if kind == "cube":
            e = ca.SX.sym("e", 3)  # the outward normal of finger A's face; B touches the opposite one
            a = ca.cross(helper, e)
            a = a / ca.norm_2(a)
            axes = ca.horzcat(e, a, ca.cross(e, a))  # the cube's axes in W
            add("unit[e]", ca.dot(e, e) - 1.0, 0.0, 0.0)

        def outside(p: ca.SX) -> ca.SX:
            v = p - m
            if kind == "sphere":
                return (ca.dot(v, v) - (size + clear) ** 2) / size**2
            local = ca.mtimes(axes.T, v)
            return ca.sum1((local / (_L8_FACTOR * (size + clear))) ** 8) - 1.0

        offset = 0
        conditioning = []
        reach = []
        self._lengths: dict[str, float] = {}
        for k, (f, fo, g) in enumerate(zip(self.fingers, objs, geo, strict=True)):
            v = g.c - m
            if kind == "sphere":
                add(f"surface[{f}]", (ca.norm_2(v) - size) / size, 0.0, 0.0)
                add(f"facing[{f}]", -ca.dot(g.n, v) / ca.norm_2(v) - cos_face, 0.0)
            else:
                ef = e if k == 0 else -e
                if fo.tip_sphere:  # the contact where the face meets the tip sphere (graspopt.model.placed)
                    placed = _placed_sx(g, -ef, fo.tip_radius)
                    v = placed.c - m
                depth = ca.dot(v, ef)
                add(f"surface[{f}]", (depth - size) / size, 0.0, 0.0)
                tangential = v - depth * ef
                add(f"face[{f}]", ((size - edge) ** 2 - ca.dot(tangential, tangential)) / size**2, 0.0)
                if fo.tip_sphere:  # on the sphere's exposed quarter: beyond the distal link, on the pad side
                    add(f"tip[{f}]", -ca.dot(g.d, ef), 0.0)
                    add(f"facing[{f}]", -ca.dot(g.n, ef), 0.0)
                    geo[k] = placed
                else:
                    add(f"facing[{f}]", -ca.dot(g.n, ef) - cos_face, 0.0)
            points = [
                frame_placement_sx(frame_chain(model, _joint_frame_id(model, j)), qs).position for j in fo.joint_ids
            ]
            for a, (j, pt) in enumerate(zip(fo.joint_names[:-1], points[:-1], strict=True)):
                add(f"clear[{j}]", outside(pt), 0.0)
                add(f"clear[{j}..]", outside(0.5 * (pt + points[a + 1])), 0.0)  # the link's midpoint
            n = len(fo.q_indices)
            jac = ca.jacobian(g.c, x[offset : offset + n])
            jjt = ca.mtimes(jac, jac.T)
            conditioning.append(ca.fmax(ca.det(jjt), 1e-30) ** (1.0 / 3.0) / (ca.trace(jjt) / 3.0))
            self._lengths[f] = _chain_length(hand, fo)
            stretch = ca.norm_2(g.c - points[0]) / self._lengths[f]
            reach.append(1.0 - stretch**2)
            offset += n
        aux: list[ca.SX] = []
        self.aux_indices: list[list[int]] = []  # per aux block: the q indices of its finger
        if self.has_room:
            for f, fo, centre in zip(self.fingers, objs, centres, strict=True):
                own = {i: k for k, i in enumerate(fo.q_indices)}
                for k, direction in enumerate(ROOM_DIRECTIONS):
                    y = ca.SX.sym(f"y_{f}_{k}", len(fo.q_indices))
                    qk = ca.vertcat(*[y[own[i]] if i in own else qs[i] for i in range(hand.nq)])
                    ck = frame_placement_sx(frame_chain(model, fo.contact_frame_id), qk).position
                    gap = (ck - centre - room_d * ca.DM(direction)) / size
                    for i, axis in enumerate("xyz"):
                        add(f"room[{f},{k},{axis}]", gap[i], 0.0, 0.0)
                    aux.append(y)
                    self.aux_indices.append(list(fo.q_indices))
        for i in range(n_fixed):
            add(f"clear[fixed {i}]", outside(fixed[3 * i : 3 * i + 3]), 0.0)
        pairs = [(geo[a], geo[b]) for a in range(len(geo)) for b in range(a + 1, len(geo))]
        if equilibrium is None:
            for ga, gb in pairs:  # the half-width apart: no two box corners nearly meet (module doc)
                w = gb.c - ga.c
                add("apart", (ca.dot(w, w) - size**2) / size**2, 0.0)
            eq = some_line_sx(pairs, contact.clearance_radius, thr)
            add("equilibrium", eq, 0.0)
            margin = (eq + thr - c2lam) / s2lam
            form_z, form_p = ca.SX(0, 1), ca.SX(0, 1)
        else:
            margin, form_z, form_p = equilibrium.build(geo, m, size, add)

        mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
        room = 1.0 - ((x - ca.DM(mid)) / ca.DM(half)) ** 2
        limits = -ca.log(ca.sum1(ca.exp(-LIMIT_SHARPNESS * room)) / nx) / LIMIT_SHARPNESS
        cond = ca.sum1(ca.vertcat(*conditioning)) / len(conditioning)
        room = ca.sum1(ca.vertcat(*reach)) / len(reach)
        measure = weights[0] * margin + weights[1] * limits + weights[2] * cond + weights[3] * room
        z = ca.vertcat(x, m, e) if kind == "cube" else ca.vertcat(x, m)
        z = ca.vertcat(z, *aux, form_z)
        #: Object variables after the joints: m (3), and for a cube its face normal e (3).
        self.n_object = 6 if kind == "cube" else 3
        p = ca.vertcat(q_rest, thr, c2lam, s2lam, size, edge, cos_face, clear, helper, fixed, weights, room_d, form_p)
        g_all = ca.vertcat(*rows)
        self.row_names = tuple(names)
        self._lbg, self._ubg = np.array(lbg), np.array(ubg)
        self.lower, self.upper = lo, hi
        options = dict(_IPOPT, **_ROOM_IPOPT) if self.has_room else _IPOPT
        if self.has_room and equilibrium is None:
            options = dict(options, **_WARM_IPOPT)
        #: The rows shared with the NLP without room (all but the room rows, in the same order).
        self._shared_rows = np.array([not n.startswith("room[") for n in names])
        self._solver = ca.nlpsol("graspopt_synthesis", "ipopt", {"x": z, "p": p, "f": -measure, "g": g_all}, options)
        self._report = ca.Function("synthesis_report", [z, p], [g_all, ca.vertcat(margin, limits, cond, room, measure)])
        self.n_fixed = n_fixed

    def parameters(
        self,
        q_rest: np.ndarray,
        contact: SoftContact,
        min_margin: float,
        size: float,
        edge: float,
        facing_tolerance: float,
        clearance: float,
        helper: np.ndarray,
        fixed: np.ndarray,
        weights: Sequence[float],
        room: float = 0.0,
    ) -> np.ndarray:
        """The parameter vector of a solve (SI units; ``helper`` (3,), ``fixed`` (K, 3), ``room`` [m])."""
        lam = contact.friction_angle
        return np.concatenate(
            [
                q_rest,
                [
                    math.cos(lam - min_margin) ** 2,
                    math.cos(lam) ** 2,
                    math.sin(2.0 * lam) * lam,
                    size,
                    edge,
                    math.cos(facing_tolerance),
                    clearance,
                ],
                np.asarray(helper, dtype=float).reshape(-1),
                np.asarray(fixed, dtype=float).reshape(-1),
                np.asarray(weights, dtype=float),
                [float(room)],
            ]
        )

    def solve(self, z0: np.ndarray, p: np.ndarray, limit_margin: float) -> tuple[np.ndarray, bool]:
        """One IPOPT run from ``z0`` = (x, m[, e]); returns the last iterate and IPOPT's success."""
        z, ok, _ = self.solve_warm(z0, p, limit_margin)
        return z, ok

    def solve_warm(
        self, z0: np.ndarray, p: np.ndarray, limit_margin: float, multipliers: tuple | None = None
    ) -> tuple[np.ndarray, bool, tuple | None]:
        """:meth:`solve`, also returning the multipliers ``(lam_g, lam_x)`` (None without an answer).

        ``multipliers``: those of the NLP without room at the grasp ``z0`` starts from (the
        two-finger room NLP only, :data:`_WARM_IPOPT`): its rows' multipliers, 0 for the room
        rows and the auxiliary joints.
        """
        lbx, ubx = self._bounds(limit_margin)
        z0 = np.clip(self.with_aux(z0), lbx, ubx)
        warm = {}
        if multipliers is not None:
            lam_g, lam_x = np.zeros(len(self._lbg)), np.zeros(len(z0))
            lam_g[self._shared_rows] = multipliers[0]
            lam_x[: len(multipliers[1])] = multipliers[1]
            warm = {"lam_g0": lam_g, "lam_x0": lam_x}
        with self.lock:
            try:
                out = self._solver(x0=z0, p=p, lbx=lbx, ubx=ubx, lbg=self._lbg, ubg=self._ubg, **warm)
            except RuntimeError:  # an evaluation error (NaN) at a start: no answer from it
                return z0, False, None
            ok = bool(self._solver.stats().get("success", False))
        z = np.array(out["x"]).reshape(-1)
        mult = (np.array(out["lam_g"]).reshape(-1), np.array(out["lam_x"]).reshape(-1))
        if not (np.isfinite(z).all() and all(np.isfinite(m).all() for m in mult)):
            return z0, False, None
        return z, ok, mult

    def _bounds(self, limit_margin: float) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of z: joints (and auxiliary joints) inside the limit margin."""
        lo, hi = self.hand.lower, self.hand.upper
        delta = limit_margin * (hi - lo)
        no = self.n_object
        lbx = [lo[self.q_indices] + delta[self.q_indices], [-math.inf] * no]
        ubx = [hi[self.q_indices] - delta[self.q_indices], [math.inf] * no]
        for idx in self.aux_indices:
            lbx.append(lo[idx] + delta[idx])
            ubx.append(hi[idx] - delta[idx])
        if self.form is not None:
            lbx.append(self.form.bounds()[0])
            ubx.append(self.form.bounds()[1])
        return np.concatenate(lbx), np.concatenate(ubx)

    def with_aux(self, z0: np.ndarray) -> np.ndarray:
        """``z0`` = (x, m[, e]) completed by auxiliary joints that start at the grasp's own.

        With an equilibrium form, its variables follow, from the form's ``start()``.
        """
        z0 = np.asarray(z0, dtype=float)
        nx = len(self.q_indices)
        base = nx + self.n_object
        if (not self.has_room and self.form is None) or len(z0) > base:
            return z0
        pos = {i: k for k, i in enumerate(self.q_indices)}
        aux = [z0[[pos[i] for i in idx]] for idx in self.aux_indices]
        form = [self.form.start()] if self.form is not None else []
        return np.concatenate([z0[:base], *aux, *form])

    def room_configurations(self, z: np.ndarray, q: np.ndarray) -> dict[str, np.ndarray]:
        """Per finger, its auxiliary configurations ``(6, nq)`` (rows as :data:`ROOM_DIRECTIONS`).

        Each is ``q`` with that finger's joints replaced by ``y_{f,k}`` [rad]; empty when room is off.
        """
        out: dict[str, list[np.ndarray]] = {}
        at = len(self.q_indices) + self.n_object
        for b, idx in enumerate(self.aux_indices):
            qk = np.array(q, dtype=float)
            qk[idx] = z[at : at + len(idx)]
            at += len(idx)
            out.setdefault(self.fingers[b // len(ROOM_DIRECTIONS)], []).append(qk)
        return {f: np.stack(v) for f, v in out.items()}

    def room(self, q: np.ndarray) -> float:
        """R at a configuration, numerically (Pinocchio FK): the mean of ``1 − ρ²``."""
        tips = self.hand.contact_points(q)
        out = []
        for f in self.fingers:
            base = self.hand.frame_placement(self.hand.model.names[self.hand.finger(f).joint_ids[0]], q).translation
            out.append(1.0 - (float(np.linalg.norm(tips[f] - base)) / self._lengths[f]) ** 2)
        return float(np.mean(out))

    def cube_axes(self, z: np.ndarray, helper: np.ndarray) -> np.ndarray:
        """The cube's axes in W (columns e, a, b) of a solution, as the NLP builds them."""
        at = len(self.q_indices) + 3
        e = np.asarray(z[at : at + 3], dtype=float)  # the auxiliary (room) joints follow e
        e = e / np.linalg.norm(e)
        a = np.cross(helper, e)
        a = a / np.linalg.norm(a)
        return np.stack([e, a, np.cross(e, a)], axis=1)

    def tip_normals(self, z: np.ndarray, helper: np.ndarray) -> dict[str, np.ndarray]:
        """Per grasping finger with a tip sphere on a cube, its contact normal (into the object, W) of a solution.

        Finger A touches the face of outward normal e, finger B the opposite one: −e and e.
        Empty for a sphere, or fingers without a tip sphere (their contact is the fixed pad's).
        """
        if self.kind != "cube":
            return {}
        e = self.cube_axes(z, helper)[:, 0]
        return {f: (-e if k == 0 else e) for k, f in enumerate(self.fingers) if self.hand.finger(f).tip_sphere}

    def violations(self, z: np.ndarray, p: np.ndarray, limit_margin: float) -> tuple[np.ndarray, np.ndarray]:
        """Per constraint row (then per joint bound) its violation >= 0, and (M, L, K, R, Q)."""
        g, terms = self._report(z, p)
        g = np.array(g).reshape(-1)
        g = np.where(np.isfinite(g), g, -math.inf)
        viol = np.maximum(np.maximum(self._lbg - g, g - self._ubg), 0.0)
        lbx, ubx = self._bounds(limit_margin)
        z = self.with_aux(z)
        keep = np.isfinite(lbx)
        bounds = np.maximum(np.maximum(lbx - z, z - ubx), 0.0)[keep]
        return np.concatenate([viol, bounds]), np.array(terms).reshape(-1)
