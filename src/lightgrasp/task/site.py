"""The site map the task navigates by: where the shelf, the board and the table are."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lightgrasp.hardware.protocols import BasePose


@dataclass(frozen=True)
class Site:
    """World facts the task needs (on a real site these come from the MiR map).

    ``start`` is the far-view pose ~1.5 m in front of the shelf; ``shelf_yaw`` and
    ``table_yaw`` are the base headings that face the shelf and the delivery table;
    ``delivery_slots`` are world (x, y) points on the table top, used in order.
    """

    start: BasePose
    shelf_yaw: float
    board_top_z: float
    table_yaw: float
    table_top_z: float
    delivery_slots: tuple[tuple[float, float], ...]
    observe_q: tuple[float, ...]

    @property
    def observe_q_array(self) -> np.ndarray:
        return np.asarray(self.observe_q, dtype=float)
