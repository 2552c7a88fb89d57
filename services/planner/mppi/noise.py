"""Gaussian control noise, K×T×2 per cycle, drawn one cycle ahead on a background thread.

Drawing 120 000 normals costs about 1 ms on our 2-core machine, a third of a cycle; Nav2 also
regenerates noise off the critical path. NumPy releases the GIL while it fills the array, so a
worker thread draws the next block in the idle part of the control period (``prefetch``, called
once the command is out) and it is ready when the next cycle asks for it. Blocks come in order
from one Generator, so the sequence is the same with or without the thread.
"""

from __future__ import annotations

import queue
import threading

import numpy as np


class NoiseGenerator:
    def __init__(self, samples: int, steps: int, v_std: float, w_std: float,
                 rng: np.random.Generator, background: bool = True):
        self.shape = (samples, steps, 2)
        self.std = np.array([v_std, w_std], dtype=np.float32)
        self.rng = rng
        self.background = background
        self._ready: queue.Queue | None = None
        self._closed = True
        if background:
            self._start_worker()

    def _draw(self) -> np.ndarray:
        eps = self.rng.standard_normal(self.shape, dtype=np.float32)
        eps *= self.std
        return eps

    def _start_worker(self, first: np.ndarray | None = None) -> None:
        self._ready = queue.Queue(maxsize=1)
        self._wanted = threading.Semaphore(0 if first is not None else 1)
        self._requested = first is None  # a block is on its way
        self._closed = False
        if first is not None:
            self._ready.put(first)
        threading.Thread(target=self._work, daemon=True, name="mppi-noise").start()

    def _work(self) -> None:
        while True:
            self._wanted.acquire()
            if self._closed:
                return
            self._ready.put(self._draw())

    def take(self) -> np.ndarray:
        """This cycle's noise (drawn now if nothing was prefetched)."""
        if not self.background:
            return self._draw()
        if self._ready.empty() and not self._requested:
            self.prefetch()
        self._requested = False
        return self._ready.get()

    def prefetch(self) -> None:
        """Start drawing the next block; the planner calls this once its command is out, so the
        draw runs in the idle part of the control period instead of beside the rollout."""
        if self.background and not self._requested:
            self._requested = True
            self._wanted.release()

    def close(self) -> None:
        """End the worker thread (it holds a block of K×T×2 floats)."""
        if self.background and not self._closed:
            self._closed = True
            self._wanted.release()

    def __del__(self):
        self.close()

    def __deepcopy__(self, memo):
        # A counterfactual copy continues the same sequence: wait for the block in flight (the
        # worker then waits too), copy the generator state after it, give both the block.
        clone = NoiseGenerator.__new__(NoiseGenerator)
        clone.shape, clone.std, clone.background = self.shape, self.std, self.background
        clone.rng = np.random.default_rng()
        if self.background:
            pending = self._ready.get()
            clone.rng.bit_generator.state = self.rng.bit_generator.state
            self._ready.put(pending)
            clone._start_worker(first=pending.copy())
        else:
            clone.rng.bit_generator.state = self.rng.bit_generator.state
            clone._ready = None
        return clone
