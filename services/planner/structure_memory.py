"""Structure the robot saw a while ago and does not see now, for the replanner.

The local costmap clears a cell when a beam passes through it, which is what lets a person who
walked away leave the map. It also clears the faces of a box the robot drives along: seen edge
on, the beams that graze a face pass through its cells (a centimetre of range noise or odometry
is enough), and the face is gone while the robot is beside it. Live, without a map, the
replanner then drew its detour through the box it was going round and the robot turned back.

This memory keeps the lethal cells of the costmap that stayed marked for ``min_marked_s`` on
end and are not near a tracked person (the tracker's ``structure`` tracks are kept: boxes and
pillars it follows too), for ``memory_s`` after they were last marked, in odom cells of the
costmap's resolution. A face in view is marked scan after scan; a walker's back or side is
marked for a scan or two before the next beams pass through it, so people leave no trail here.
The replanner plans on the costmap's cells and these; the critics still see only the costmap,
as the scan shows it now.
"""

from __future__ import annotations

import numpy as np


class StructureMemory:
    def __init__(self, memory_s: float, person_margin_m: float, min_marked_s: float = 1.0):
        self.memory_s = memory_s
        self.person_margin_m = person_margin_m
        self.min_marked_s = min_marked_s
        self.reset()

    def reset(self) -> None:
        self._keys = np.zeros(0, np.int64)          # odom cell (ix, iy) as one key: _key()
        self._seen = np.zeros(0)                    # when each was last marked
        self._marked = np.zeros(0, np.int64)        # cells marked now (sorted keys) ...
        self._since = np.zeros(0)                   # ... and since when, on end
        self.res: float | None = None

    def add(self, t: float, costmap, tracks=()) -> None:
        """Remember the costmap's lethal cells at time ``t``; forget those not marked since
        ``memory_s``."""
        if self.memory_s <= 0.0 or costmap.origin is None:
            return
        if self.res is not None and self.res != costmap.res:
            self.reset()
        self.res = res = costmap.res
        rows, cols = np.nonzero(costmap.marks)
        x = costmap.origin[0] + (cols + 0.5) * res
        y = costmap.origin[1] + (rows + 0.5) * res
        keep = np.ones(len(x), bool)
        for tr in tracks:
            if not tr.structure:
                keep &= np.hypot(x - tr.x, y - tr.y) > tr.radius + self.person_margin_m
        marked = np.unique(_key(np.floor(x[keep] / res).astype(np.int64),
                                np.floor(y[keep] / res).astype(np.int64)))
        # how long each has been marked on end: a cell marked before keeps its start
        i = np.clip(np.searchsorted(self._marked, marked), 0, max(len(self._marked) - 1, 0))
        before = (self._marked[i] == marked) if len(self._marked) else np.zeros(len(marked), bool)
        since = np.where(before, self._since[i] if len(self._since) else t, t)
        self._marked, self._since = marked, since
        new = marked[t - since >= self.min_marked_s]
        # one entry per cell with its newest time: the new ones first, then unique keeps those
        keys = np.concatenate([new, self._keys])
        seen = np.concatenate([np.full(len(new), t), self._seen])
        keys, first = np.unique(keys, return_index=True)
        seen = seen[first]
        fresh = seen >= t - self.memory_s
        self._keys, self._seen = keys[fresh], seen[fresh]

    def points(self) -> np.ndarray:
        """The remembered cells' centres (N×2, odom)."""
        if self.res is None or not len(self._keys):
            return np.zeros((0, 2))
        ix, iy = (self._keys >> _BITS) - _OFFSET, (self._keys & _MASK) - _OFFSET
        return (np.column_stack([ix, iy]) + 0.5) * self.res

    def __len__(self) -> int:
        return len(self._keys)


_BITS = 31
_OFFSET = 1 << 30        # cells of 1 cm up to ±10,000 km: far beyond any odom frame
_MASK = (1 << _BITS) - 1


def _key(ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
    return ((ix + _OFFSET) << _BITS) | (iy + _OFFSET)
