"""Trends of a sweep: does a metric rise, fall or stay flat against the swept value?

A sweep's runs (runs.csv: one row per run, ``value`` and the metric) give a least-squares slope
of the metric on the value with its 95 % interval (t distribution, n − 2 degrees of freedom),
and per value the mean with its 95 % interval (mean ± t·s/√n). The verdict is "rises" or
"falls" when the slope's interval excludes zero, else "flat"; "U-shaped" or "∩-shaped" when the
slope is flat but the middle values' mean lies outside both ends' intervals.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["level_means", "slope", "trend"]


def _t(df: int) -> float:
    from scipy.stats import t

    return float(t.ppf(0.975, df)) if df > 0 else math.nan


def level_means(df, metric: str, x: str = "value"):
    """DataFrame per swept value: n, mean, std, ci (half-width of the 95 % interval)."""
    g = df.groupby(x)[metric]
    out = g.agg(["count", "mean", "std"]).rename(columns={"count": "n"}).reset_index()
    out["ci"] = [_t(n - 1) * s / math.sqrt(n) if n > 1 else math.nan for n, s in zip(out["n"], out["std"])]
    return out


def slope(x, y) -> tuple[float, float, float]:
    """(slope, low, high): least squares of y on x with its 95 % interval."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    n = len(x)
    if n < 3 or np.ptp(x) == 0:
        return math.nan, math.nan, math.nan
    xm = x - x.mean()
    b = float(np.dot(xm, y - y.mean()) / np.dot(xm, xm))
    resid = y - y.mean() - b * xm
    se = math.sqrt(float(np.dot(resid, resid)) / (n - 2) / float(np.dot(xm, xm)))
    h = _t(n - 2) * se
    return b, b - h, b + h


def trend(df, metric: str, x: str = "value") -> str:
    """"rises", "falls", "flat", "U-shaped" or "∩-shaped" (module docstring)."""
    b, lo, hi = slope(df[x], df[metric])
    if not math.isfinite(b):
        return "n/a"
    if lo > 0:
        return "rises"
    if hi < 0:
        return "falls"
    m = level_means(df, metric, x)
    if len(m) >= 3:
        ends = m.iloc[[0, -1]]
        mid = m.iloc[1:-1]
        top = (ends["mean"] + ends["ci"]).max()
        bottom = (ends["mean"] - ends["ci"]).min()
        if (mid["mean"] + mid["ci"] < bottom).any():
            return "U-shaped"
        if (mid["mean"] - mid["ci"] > top).any():
            return "∩-shaped"
    return "flat"
