"""Sampled track irregularity profiles evaluated at the moving contact points.

A :class:`TrackIrregularity` holds samples along the track coordinate x [m] (x = 0 at the
first bridge support; the approach track has x < 0) for up to four components:

``vertical_m``     vertical profile of the track centre line, positive up [m]
``alignment_m``    lateral alignment, positive to the left of the running direction [m]
``cross_level_m``  left rail minus right rail height [m]
``gauge_m``        gauge deviation from nominal, positive = wider [m]

Outside the sampled range the irregularity is zero.  Values are interpolated with a natural
cubic spline (continuous slope and curvature, as a band-limited profile has) and slopes are
that spline's derivative, so that value and rate agree exactly.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError

COMPONENTS = ("vertical_m", "alignment_m", "cross_level_m", "gauge_m")


@dataclass(frozen=True)
class TrackIrregularity:
    """Irregularity samples ``values[component]`` [m] at stations ``x_m`` [m] (increasing)."""

    x_m: np.ndarray
    values: dict = field(default_factory=dict)

    def __post_init__(self):
        x = np.asarray(self.x_m, dtype=float)
        if x.ndim != 1 or x.size < 2 or np.any(np.diff(x) <= 0):
            raise InputError("irregularity", "x_m", "stations must be at least 2 and strictly increasing")
        object.__setattr__(self, "x_m", x)
        vals = {}
        for k, v in self.values.items():
            if k not in COMPONENTS:
                raise InputError("irregularity", k, f"unknown component, allowed: {', '.join(COMPONENTS)}")
            v = np.asarray(v, dtype=float)
            if v.shape != x.shape:
                raise InputError("irregularity", k, f"needs {x.size} samples, got {v.size}")
            vals[k] = v
        object.__setattr__(self, "values", vals)
        # C2 cubic splines: a band-limited profile has continuous slope and curvature; a
        # piecewise-linear one would give the wheels a velocity jump at every sample
        from scipy.interpolate import CubicSpline

        splines = {k: CubicSpline(x, v, bc_type="natural") for k, v in vals.items()}
        object.__setattr__(self, "_splines", splines)
        # the same splines as one vector-valued spline, for reading several components at
        # the same stations in one call (the 3D contact reads four per time step)
        names = tuple(vals)
        stacked = CubicSpline(x, np.column_stack([vals[k] for k in names]), bc_type="natural") if names else None
        object.__setattr__(self, "_stacked", (names, stacked))

    def _eval(self, component: str, x_m, nu: int) -> np.ndarray:
        x = np.asarray(x_m, dtype=float)
        sp = self._splines.get(component)
        if sp is None:
            return np.zeros_like(x)
        inside = (x >= self.x_m[0]) & (x <= self.x_m[-1])
        out = np.zeros_like(x)
        if np.any(inside):
            out[inside] = sp(x[inside], nu)
        return out

    def values_at(self, components, x_m) -> np.ndarray:
        """(len(components), len(x)) irregularity [m] of several components at stations
        ``x_m`` [m], as :meth:`value` of each (one vector-valued spline evaluation); a
        component without samples is 0."""
        x = np.asarray(x_m, dtype=float)
        out = np.zeros((len(components), x.size))
        names, sp = self._stacked
        if sp is None:
            return out
        inside = (x >= self.x_m[0]) & (x <= self.x_m[-1])
        if np.any(inside):
            v = sp(x[inside])
            for i, c in enumerate(components):
                if c in names:
                    out[i, inside] = v[:, names.index(c)]
        return out

    def value(self, component: str, x_m) -> np.ndarray:
        """Irregularity [m] of ``component`` at stations ``x_m`` [m] (cubic-spline
        interpolation of the samples); 0 outside the samples."""
        return self._eval(component, x_m, 0)

    def slope(self, component: str, x_m) -> np.ndarray:
        """d(irregularity)/dx [m/m] of ``component`` at ``x_m`` [m]; 0 outside the samples."""
        return self._eval(component, x_m, 1)

    def scaled(self, factor: float) -> "TrackIrregularity":
        """A copy with every component multiplied by ``factor`` [-]."""
        return TrackIrregularity(self.x_m, {k: factor * v for k, v in self.values.items()})

    def cropped(self, x_start_m: float, x_end_m: float) -> "TrackIrregularity":
        """A copy holding only the samples within [x_start_m, x_end_m] [m] (0 outside them, as
        outside any profile's samples); itself when every sample is inside."""
        keep = (self.x_m >= x_start_m) & (self.x_m <= x_end_m)
        if keep.all():
            return self
        if keep.sum() < 2:
            raise ValueError(f"fewer than 2 profile samples within {x_start_m:g} .. {x_end_m:g} m")
        return TrackIrregularity(self.x_m[keep], {k: v[keep] for k, v in self.values.items()})

    def __add__(self, other: "TrackIrregularity") -> "TrackIrregularity":
        x = np.union1d(self.x_m, other.x_m)
        keys = set(self.values) | set(other.values)
        return TrackIrregularity(x, {k: self.value(k, x) + other.value(k, x) for k in keys})

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_csv(cls, path: str | Path, x_column: str = "x_m", columns: dict | None = None,
                 scale: float = 1.0) -> "TrackIrregularity":
        """Read a measured profile from CSV.

        Parameters
        ----------
        path : str or Path
            CSV file with a header row.
        x_column : str
            Column holding the stations [m].
        columns : dict, optional
            Map component -> CSV column; default: every column whose name is a component.
        scale : float
            Factor applied to all values (e.g. 1e-3 for a file in mm) [-].
        """
        from ..io.files import check_numeric, read_csv

        path = Path(path)
        df = read_csv(path, "irregularity CSV", required=(x_column,), numeric=())
        cols = columns or {c: c for c in df.columns if c in COMPONENTS}
        if not cols:
            raise InputError(str(path), "columns", f"no irregularity column; expected one of {COMPONENTS}")
        for comp, col in cols.items():
            if col not in df.columns:
                raise InputError(str(path), col, f"column missing; columns are {list(df.columns)}")
        # stations and the used profile columns: finite numbers in every row (names the row)
        check_numeric(path, df, [x_column, *cols.values()])
        x = df[x_column].to_numpy(float)
        order = np.argsort(x)
        try:
            return cls(x[order], {comp: scale * df[col].to_numpy(float)[order] for comp, col in cols.items()})
        except InputError as err:
            raise InputError(str(path), err.field, err.problem) from None

    @classmethod
    def harmonic(cls, component: str, amplitude_m: float, wavelength_m: float, x_start_m: float,
                 x_end_m: float, phase_rad: float = 0.0, points_per_wavelength: int = 40) -> "TrackIrregularity":
        """r(x) = A·sin(2π(x − x_start)/λ + φ) on [x_start, x_end] [m] (seed 002's harmonic form)."""
        n = max(int(np.ceil((x_end_m - x_start_m) / wavelength_m * points_per_wavelength)) + 1, 2)
        x = np.linspace(x_start_m, x_end_m, n)
        return cls(x, {component: amplitude_m * np.sin(2 * np.pi * (x - x_start_m) / wavelength_m + phase_rad)})
