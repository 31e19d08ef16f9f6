"""Gymnasium's ``Box`` and ``Dict`` spaces, for when the gymnasium package is not installed.

Where gymnasium is importable, :mod:`avsa.env` uses ``gymnasium.spaces`` itself; otherwise these
classes give the same API (``shape``, ``dtype``, ``low``, ``high``, ``contains``, ``sample``,
``seed``, ``np_random``, ``in`` and ``[key]``) with the same semantics, so that code written for
one runs with the other.
"""
from __future__ import annotations

from typing import Any, Mapping, Optional, Sequence

import numpy as np


class Space:
    """A set of values with a random generator for samples (gymnasium.spaces.Space)."""

    def __init__(self, shape: Optional[Sequence[int]] = None, dtype: Any = None,
                 seed: Optional[int] = None):
        self._shape = None if shape is None else tuple(int(s) for s in shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._np_random: Optional[np.random.Generator] = None
        if seed is not None:
            self.seed(seed)

    @property
    def shape(self) -> Optional[tuple]:
        return self._shape

    @property
    def np_random(self) -> np.random.Generator:
        if self._np_random is None:
            self.seed()
        return self._np_random

    def seed(self, seed: Optional[int] = None) -> list:
        self._np_random = np.random.default_rng(seed)
        return [seed]

    def contains(self, x: Any) -> bool:
        raise NotImplementedError

    def __contains__(self, x: Any) -> bool:
        return self.contains(x)

    def sample(self, mask: Any = None) -> Any:
        raise NotImplementedError


class Box(Space):
    """``Box(low, high, shape=None, dtype=np.float32, seed=None)``: the values of ``shape`` between
    ``low`` and ``high`` (scalars or arrays of that shape, infinities allowed)."""

    def __init__(self, low: Any, high: Any, shape: Optional[Sequence[int]] = None,
                 dtype: Any = np.float32, seed: Optional[int] = None):
        dtype = np.dtype(dtype)
        if shape is None:
            shape = np.shape(low) if np.ndim(low) > 0 else np.shape(high)
        shape = tuple(int(s) for s in shape)
        low_a = np.broadcast_to(np.asarray(low, dtype=np.float64), shape)
        high_a = np.broadcast_to(np.asarray(high, dtype=np.float64), shape)
        if np.any(low_a > high_a):
            raise ValueError("Box: low must not exceed high")
        if np.issubdtype(dtype, np.integer):
            info = np.iinfo(dtype)
            low_a = np.clip(low_a, info.min, info.max)
            high_a = np.clip(high_a, info.min, info.max)
        self.low = low_a.astype(dtype)
        self.high = high_a.astype(dtype)
        super().__init__(shape, dtype, seed)

    def is_bounded(self, manner: str = "both") -> bool:
        below = bool(np.all(np.isfinite(self.low)))
        above = bool(np.all(np.isfinite(self.high)))
        return {"both": below and above, "below": below, "above": above}[manner]

    def contains(self, x: Any) -> bool:
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (ValueError, TypeError):
                return False
        return bool(np.can_cast(x.dtype, self.dtype) and x.shape == self.shape and
                    np.all(x >= self.low) and np.all(x <= self.high))

    def sample(self, mask: Any = None) -> np.ndarray:
        if mask is not None:
            raise ValueError("Box.sample: no mask is supported")
        rng = self.np_random
        if np.issubdtype(self.dtype, np.integer):
            return rng.integers(self.low, self.high, endpoint=True, size=self.shape).astype(self.dtype)
        low = self.low.astype(np.float64)
        high = self.high.astype(np.float64)
        out = np.empty(self.shape, dtype=np.float64)
        both = np.isfinite(low) & np.isfinite(high)
        lower = np.isfinite(low) & ~np.isfinite(high)
        upper = ~np.isfinite(low) & np.isfinite(high)
        none = ~np.isfinite(low) & ~np.isfinite(high)
        out[both] = rng.uniform(low[both], high[both])
        out[lower] = low[lower] + rng.exponential(size=int(lower.sum()))
        out[upper] = high[upper] - rng.exponential(size=int(upper.sum()))
        out[none] = rng.normal(size=int(none.sum()))
        return out.astype(self.dtype)

    def __repr__(self) -> str:
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

    def __eq__(self, other: Any) -> bool:
        return (isinstance(other, Box) and self.shape == other.shape and self.dtype == other.dtype
                and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))


class Dict(Space):
    """``Dict({name: space, ...}, seed=None)``: dicts with these keys, each value in its space."""

    def __init__(self, spaces: Mapping[str, Space], seed: Optional[int] = None):
        self.spaces = dict(spaces)
        super().__init__(None, None, None)
        if seed is not None:
            self.seed(seed)

    def seed(self, seed: Optional[int] = None) -> list:
        self._np_random = np.random.default_rng(seed)
        seeds = [seed]
        # Each subspace from its own draw, so that one seed fixes every sample.
        for space in self.spaces.values():
            seeds += space.seed(int(self._np_random.integers(0, 2**31 - 1)))
        return seeds

    def contains(self, x: Any) -> bool:
        if not isinstance(x, Mapping) or set(x) != set(self.spaces):
            return False
        return all(space.contains(x[k]) for k, space in self.spaces.items())

    def sample(self, mask: Any = None) -> dict:
        if mask is not None:
            raise ValueError("Dict.sample: no mask is supported")
        if self._np_random is None:
            self.seed()
        return {k: space.sample() for k, space in self.spaces.items()}

    def __getitem__(self, key: str) -> Space:
        return self.spaces[key]

    def keys(self):
        return self.spaces.keys()

    def items(self):
        return self.spaces.items()

    def __iter__(self):
        return iter(self.spaces)

    def __len__(self) -> int:
        return len(self.spaces)

    def __repr__(self) -> str:
        return "Dict(" + ", ".join(f"{k!r}: {v}" for k, v in self.spaces.items()) + ")"
