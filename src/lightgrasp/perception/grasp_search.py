"""Candidate generation and evaluation for :func:`lightgrasp.perception.plan_grasp`.

Points are expressed in each candidate frame as (W, S, D) (see ``grasp_geometry``) and
sorted by S once per frame, so a slab of finger width around a grasp line is a slice.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lightgrasp.perception import grasp_checks as gk
from lightgrasp.perception import grasp_clearance as gc
from lightgrasp.perception import grasp_geometry as gg
from lightgrasp.perception.grasp_setup import (
    HIDDEN_COS,
    MIN_OBSTACLE_HITS,
    MIN_PINCH_M,
    MIN_SLAB_POINTS,
    PAD_MARGIN_M,
    TOP_BAND_M,
    Candidate,
    Evaluation,
    Setup,
    crest,
)

__all__ = ["Candidate", "Evaluation", "GraspSearch", "Setup"]


@dataclass(frozen=True, eq=False)
class _Frame:
    W: np.ndarray
    S: np.ndarray
    D: np.ndarray
    WSD: np.ndarray  # (N, 3) the three above side by side
    Z: np.ndarray
    top: np.ndarray  # bool, sorted like S
    s_range: tuple[float, float]


_Slab = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # (W, D, Z, S)


class GraspSearch:
    """Builds and scores candidates over one object's points."""

    def __init__(self, setup: Setup) -> None:
        self.setup = setup
        self._frames: dict[bytes, _Frame] = {}
        self._obstacle_cache: dict[bytes, np.ndarray] = {}
        self._half_cache: dict[bytes, float | None] = {}
        self._screens: dict[bytes, dict[float, tuple[int, float]]] = {}
        self.evaluations: list[Evaluation] = []

    def frame(self, R: np.ndarray) -> _Frame:
        key = R.tobytes()
        if key not in self._frames:
            st = self.setup
            c = st.P @ R
            order = np.argsort(c[:, 1], kind="stable")
            c = c[order]
            lo, hi = gg.quantiles(c[:, 1], (0.01, 0.99))
            self._frames[key] = _Frame(
                c[:, 0], c[:, 1], c[:, 2], c, st.P[order, 2], st.top_band[order], (lo, hi)
            )
        return self._frames[key]

    def _top_half_depth(self, R: np.ndarray) -> float | None:
        """Half the object's depth along R's approach from its top face (None: not seen)."""
        key = b"half" + R.tobytes()
        if key not in self._half_cache:
            fr, mid = self.frame(R), None
            if self.setup.top_visible:
                mid = crest(fr.D[fr.top], fr.Z[fr.top])
            self._half_cache[key] = None if mid is None else mid - float(fr.D[fr.top].min())
        return self._half_cache[key]

    def _obstacles_in(self, R: np.ndarray) -> np.ndarray:
        """Obstacle points in the frame R (rotation only), sorted by S, cached per frame."""
        key = b"ob" + R.tobytes()
        if key not in self._obstacle_cache:
            ob = self.setup.ob_pts @ R
            self._obstacle_cache[key] = ob[np.argsort(ob[:, 1], kind="stable")]
        return self._obstacle_cache[key]

    def _hidden_extent(
        self, w: np.ndarray, top_w: np.ndarray, top_z: np.ndarray, e: np.ndarray
    ) -> tuple[float, float]:
        """Extent of ``w`` along axis ``e``; where ``e`` runs along the view, the far side
        is hidden and is mirrored about the object's crest (see :func:`crest`)."""
        lo, hi = float(w.min()), float(w.max())
        cos = float(e @ self.setup.view_h)
        mid = crest(top_w, top_z) if abs(cos) > HIDDEN_COS else None
        if mid is not None:
            if cos > 0:
                hi = max(hi, 2.0 * mid - lo)
            else:
                lo = min(lo, 2.0 * mid - hi)
        return lo, hi

    def narrow_horizontal(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Whichever of the horizontal axes a, b the object is narrower along."""
        st = self.setup
        ext = []
        for e in (a, b):
            w = st.P @ e
            lo, hi = self._hidden_extent(w, w[st.top_band], st.P[st.top_band, 2], e)
            ext.append(hi - lo)
        return a if ext[0] <= ext[1] else b

    def along_axis(
        self, R: np.ndarray, kind: str, first: str, shifted: str, *, shifts: bool = True
    ) -> list[Candidate]:
        """The centroid's slab (clamped into reach), then shifts along R[:, 1], nearest first."""
        st, fr = self.setup, self.frame(R)
        lo, hi = fr.s_range
        s0 = 0.5 * (lo + hi)
        if kind == "front":
            lo += st.fw / 2.0 + st.clearance  # keep the pads off the shelf
            hi -= st.fw / 2.0
        else:
            lo, hi = lo + st.fw / 2.0, hi - st.fw / 2.0
        if hi < lo:
            lo = hi = 0.5 * (lo + hi) if kind == "top" else lo
        s_first = float(np.clip(s0, lo, hi))
        name = first if abs(s_first - s0) <= st.step / 2.0 else shifted
        out = [Candidate(name, R, kind, s_first, s_first - s0)]
        if shifts:
            n = int(np.ceil(max(hi - lo, 0.0) / st.step))
            ks = sorted(range(-n, n + 1), key=lambda k: (abs(k), k))
            for k in ks[1:]:
                s = s_first + k * st.step
                if lo - 1e-9 <= s <= hi + 1e-9:
                    out.append(Candidate(shifted, R, kind, s, s - s0))
        if kind == "front":
            self._screen(R, fr, [c.s for c in out])
        return out

    def _screen(self, R: np.ndarray, fr: _Frame, s: list[float]) -> None:
        """Slab point counts and widths of front candidates at ``s``, in one batch: most
        front candidates of a wide item are rejected on these alone (see _evaluate)."""
        n, width = gk.slab_widths(fr.S, fr.W, np.asarray(s), self.setup.fw / 2.0)
        self._screens[R.tobytes()] = dict(
            zip(s, zip(n.tolist(), width.tolist(), strict=True), strict=True)
        )

    def rims(self, R: np.ndarray, strategy: str) -> list[Candidate]:
        """Segments of the centroid's slab separated by gaps a finger fits in (a rim)."""
        st, fr = self.setup, self.frame(R)
        s0 = 0.5 * sum(fr.s_range)
        i0, i1 = np.searchsorted(fr.S, [s0 - st.fw / 2.0, s0 + st.fw / 2.0])
        w = np.sort(fr.W[i0:i1])
        if w.size < 2 * MIN_SLAB_POINTS:
            return []
        gap_min = st.ft + 2.0 * st.clearance
        cuts = np.nonzero(np.diff(w) > gap_min)[0]
        if cuts.size == 0:
            return []
        starts = np.concatenate([[0], cuts + 1])
        ends = np.concatenate([cuts, [w.size - 1]])
        w_c = float(st.P_c @ R[:, 0])
        segs = [(float(w[a]), float(w[b])) for a, b in zip(starts, ends, strict=True)]
        segs.sort(key=lambda g: abs(0.5 * (g[0] + g[1]) - w_c))
        return [Candidate(strategy, R, "top", s0, 0.0, g) for g in segs]

    def evaluate(self, c: Candidate) -> Evaluation:
        ev = self._evaluate(c)
        self.evaluations.append(ev)
        return ev

    def _evaluate(self, c: Candidate) -> Evaluation:
        st, fr = self.setup, self.frame(c.R)
        where = f"{c.strategy} ({c.kind}, {c.offset * 1000:+.0f} mm)"
        screened = self._screened(c)  # front candidates: rejected on the batch alone
        if screened is not None and screened[0] >= MIN_SLAB_POINTS:
            if screened[1] > st.max_width:
                return gk.width_failure(st, c, where, screened[1])
        W, D, Z, S = self._slab(c, fr)
        if W.size < MIN_SLAB_POINTS:
            return Evaluation(
                c, False, f"{where}: too few depth points under the fingers", "points"
            )
        notes: list[str] = []
        if c.kind == "top":
            placed = self._place_top(c, fr, (W, D, Z, S), where, notes)
            if isinstance(placed, Evaluation):
                return placed
            W, S, w_lo, w_hi, front, d_tcp = placed
        else:
            w_lo, w_hi, front, d_tcp = self._place_front(c, W, D, notes)
        width = w_hi - w_lo
        failed = gk.shape_failure(st, c, where, S, W, width)
        if failed is not None:
            return failed
        w_mid = 0.5 * (w_lo + w_hi)
        tcp = c.R @ np.array([w_mid, c.s, d_tcp])
        if c.kind != "top":
            # The fingers and the gripper body behind them must clear the surface the
            # object stands on (the shelf board): its lowest point is the support.
            failed = gk.support_failure(st, c, where, tcp, width)
            if failed is not None:
                return failed
        surface = c.R @ np.array([w_mid, c.s, front])
        wide, narrow = self._openings(c, width)
        if wide > narrow:  # the mask's own opening is the fallback
            boxes = self._finger_boxes(wide, width)
            if self._clearance_failure(c, fr, where, tcp, wide, width, boxes) is None:
                notes.append(f"opened to the detection box: {wide * 1000:.0f} mm")
                return Evaluation(c, True, "", "", width, wide, tcp, surface, boxes, tuple(notes))
        boxes = self._finger_boxes(narrow, width)
        failed = self._clearance_failure(c, fr, where, tcp, narrow, width, boxes)
        if failed is not None:
            return failed
        return Evaluation(c, True, "", "", width, narrow, tcp, surface, boxes, tuple(notes))

    def _openings(self, c: Candidate, width: float) -> tuple[float, float]:
        """(wide, narrow) openings: the mask's width plus clearance (narrow) and, for a
        front grasp, the detection box's width plus clearance when that is wider
        (``Setup.box_width``: a partial mask must not put the fingers on the object's
        edges); each capped at the stroke. The wide one is tried first."""
        st = self.setup
        narrow = min(width + 2.0 * st.clearance, st.stroke)
        if c.kind != "front":
            return narrow, narrow
        return max(min(st.box_width + 2.0 * st.clearance, st.stroke), narrow), narrow

    def _finger_boxes(self, opening: float, width: float) -> gk.Boxes:
        st = self.setup
        return gg.finger_boxes(
            opening,
            width,
            finger_width=st.fw,
            finger_thickness=st.ft,
            finger_depth=st.fd,
            clearance=st.clearance,
            sweep=st.sweep,
        )

    def _screened(self, c: Candidate) -> tuple[int, float] | None:
        """A front candidate's (slab points, width) from its batch (None: not screened)."""
        if c.kind != "front" or c.segment is not None:
            return None
        return self._screens.get(c.R.tobytes(), {}).get(c.s)

    def _slab(self, c: Candidate, fr: _Frame) -> _Slab:
        """(W, D, Z, S) of the points in a slab of finger width around the grasp line
        (on the candidate's rim segment, when it has one)."""
        hw = self.setup.fw / 2.0
        i0, i1 = np.searchsorted(fr.S, [c.s - hw, c.s + hw])
        W, D, Z, S = fr.W[i0:i1], fr.D[i0:i1], fr.Z[i0:i1], fr.S[i0:i1]
        if c.segment is not None:
            sel = (W >= c.segment[0] - 1e-9) & (W <= c.segment[1] + 1e-9)
            W, D, Z, S = W[sel], D[sel], Z[sel], S[sel]
        return W, D, Z, S

    def _place_top(
        self, c: Candidate, fr: _Frame, slab: _Slab, where: str, notes: list[str]
    ) -> Evaluation | tuple[np.ndarray, np.ndarray, float, float, float, float]:
        """A top grasp's (W, S within reach, w_lo, w_hi, front, d_tcp), or its rejection.
        The pinch depth places the fingertips; the TCP is half a pad behind them."""
        st = self.setup
        W, D, Z, S = slab
        local_top = gg.quantiles(Z, (0.99,))[0]
        # Fingertips just below the object's mid-height: a lying cylinder pinched on
        # a chord above its equator is squeezed out downwards and rolls away when
        # released. Within the pads' length, and above the object's bottom.
        height = max(local_top - st.z_bottom, 0.0)
        depth_in = min(
            st.fd - PAD_MARGIN_M, 0.5 * height + PAD_MARGIN_M, height - st.support_margin
        )
        if depth_in < MIN_PINCH_M:
            return Evaluation(
                c,
                False,
                f"{where}: too flat to pinch ({2 * depth_in * 1000:.0f} mm high)",
                "flat",
            )
        front, d_tip = -local_top, -local_top + depth_in
        band = Z >= local_top - TOP_BAND_M
        top_w, top_z = W[band], Z[band]
        reach = D <= d_tip + 1e-9
        W, S = W[reach], S[reach]
        if W.size < MIN_SLAB_POINTS:
            return Evaluation(c, False, f"{where}: too few points within finger reach", "points")
        if c.segment is None:
            w_lo, w_hi = self._hidden_extent(W, top_w, top_z, c.R[:, 0])
        else:
            w_lo, w_hi = float(W.min()), float(W.max())
        raised = gc.pad_limit(st, c.s, fr.S, fr.W, fr.D, (w_lo, w_hi), d_tip)
        if raised is not None:  # the pads would land on a wider part below: pinch higher
            if raised - front < MIN_PINCH_M:
                return Evaluation(
                    c, False, f"{where}: the pads would land on a wider part below", "self"
                )
            notes.append(f"pinched {(d_tip - raised) * 1000:.0f} mm higher: pads clear")
            d_tip = raised
        return W, S, w_lo, w_hi, front, d_tip - st.tip_lead

    def _place_front(
        self, c: Candidate, W: np.ndarray, D: np.ndarray, notes: list[str]
    ) -> tuple[float, float, float, float]:
        """A front grasp's (w_lo, w_hi, front, d_tcp): the TCP half the object's depth
        behind its front face."""
        w_lo, w_hi = float(W.min()), float(W.max())
        front = float(D.min())
        width = w_hi - w_lo
        top_half = self._top_half_depth(c.R)
        if top_half is not None:
            half = top_half
        else:
            half = 0.5 * min(width, 0.06)
            notes.append("top face not in view: thickness assumed min(width, 60 mm)")
        edge = (W <= w_lo + 0.003) | (W >= w_hi - 0.003)
        half = max(half, gg.quantiles(D[edge], (0.5,))[0] - front, 0.005)
        return w_lo, w_hi, front, front + half

    def _clearance_failure(
        self,
        c: Candidate,
        fr: _Frame,
        where: str,
        tcp: np.ndarray,
        opening: float,
        width: float,
        boxes: gk.Boxes,
    ) -> Evaluation | None:
        """The object itself, the gripper body, a neighbour or the wrist camera in the way."""
        st = self.setup
        own = gk.self_hits(st, c, fr.S, fr.WSD, tcp, opening)
        if own >= MIN_OBSTACLE_HITS:
            return Evaluation(
                c,
                False,
                f"{where}: a finger would hit a wider part of the object ({own} points)",
                "self",
                width=width,
            )
        clash = gc.body_clash(
            st, c, fr.S, fr.WSD, self._obstacles_in(c.R) if st.ob_pts.size else None, tcp
        )
        if clash:
            return Evaluation(c, False, f"{where}: {clash}", "self", width=width)
        ob = self._obstacles_in(c.R) if st.ob_pts.size else None
        hits = gk.obstacle_hits(st, c, ob, tcp, boxes)
        if hits >= MIN_OBSTACLE_HITS:
            return Evaluation(
                c,
                False,
                f"{where}: finger clearance boxes hit a neighbouring object ({hits} points)",
                "collision",
                width=width,
            )
        cam_hits = self._camera_hits(c.R, tcp)
        if cam_hits >= MIN_OBSTACLE_HITS:
            return Evaluation(
                c,
                False,
                f"{where}: the wrist camera would hit a neighbouring object ({cam_hits} points)",
                "collision",
                width=width,
            )
        return None

    def _camera_hits(self, R: np.ndarray, tcp: np.ndarray) -> int:
        """Obstacle points inside the wrist camera's box (enlarged by the clearance)."""
        st = self.setup
        if st.cam_box is None or not st.ob_pts.size:
            return 0
        lo, hi = st.cam_box[0] - st.clearance, st.cam_box[1] + st.clearance
        ob = self._obstacles_in(R)
        s0 = float((R.T @ tcp)[1])
        j0, j1 = np.searchsorted(ob[:, 1], [s0 + lo[1] - 1e-6, s0 + hi[1] + 1e-6])
        if j1 <= j0:
            return 0
        return gg.count_in_boxes(ob[j0:j1] - R.T @ tcp, [(lo, hi)])

    def summary(self, rejected: list[str]) -> list[str]:
        """Compact reasons: one line per strategy group (rejected candidates only)."""
        groups: dict[str, list[Evaluation]] = {}
        for ev in self.evaluations:
            if not ev.ok:
                groups.setdefault(f"{ev.candidate.strategy} ({ev.candidate.kind})", []).append(ev)
        out = []
        for name, evs in groups.items():
            if len(evs) == 1:
                out.append(evs[0].reason)
                continue
            widths = [e.width for e in evs if e.failure == "width"]
            parts = [f"{name}: {len(evs)} positions rejected"]
            if widths:
                parts.append(
                    f"narrowest {min(widths) * 1000:.1f} mm > {self.setup.max_width * 1000:.1f} mm"
                )
            n_col = sum(e.failure == "collision" for e in evs)
            if n_col:
                parts.append(f"{n_col} hit a neighbouring object")
            n_self = sum(e.failure == "self" for e in evs)
            if n_self:
                parts.append(f"{n_self} would hit a wider part of the object")
            n_taper = sum(e.failure == "taper" for e in evs)
            if n_taper:
                parts.append(f"{n_taper} on sides that slope under the pads")
            n_flat = sum(e.failure == "flat" for e in evs)
            if n_flat:
                parts.append(f"{n_flat} too flat to pinch")
            n_pts = sum(e.failure == "points" for e in evs)
            if n_pts:
                parts.append(f"{n_pts} without depth points")
            out.append(", ".join(parts))
        return out or rejected
