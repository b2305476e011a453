"""PDB coordinate fields as text: eight characters, ``%8.3f`` while the value fits and fewer
decimals beyond, for one value or for whole arrays of frames at once (byte for byte what
Python's formatting gives; trajectory.pdb holds millions of them for a long chain)."""

from __future__ import annotations

import functools

import numpy as np

__all__ = ["PDB_DECIMALS", "pdb_coordinate", "pdb_coordinates"]

# a PDB coordinate field is eight characters (columns 31–38, 39–46, 47–54): "%8.3f" while the
# value fits, fewer decimals for a value further from the origin (an extended long chain's early
# frames lie more than 1000 Å from the native's centre)
PDB_DECIMALS = (3, 2, 1)


def pdb_coordinate(v: float) -> str:
    """One coordinate as its eight-character PDB field: ``"%8.3f" % v`` where that is eight
    characters, else with two or one decimals; wider (as % widens it) only where even one
    decimal does not fit (from −1e5 or 1e6 Å)."""
    for d in PDB_DECIMALS:
        text = "%8.*f" % (d, v)
        if len(text) == 8:
            return text
    return "%8.3f" % v


def pdb_coordinates(x) -> np.ndarray | None:
    """:func:`pdb_coordinate` of every value of ``x`` as ASCII bytes, shape ``x.shape + (8,)``;
    None when a value does not fit eight characters even with one decimal (or is not finite)."""
    x = np.asarray(x, dtype=float)
    if not np.all(np.isfinite(x)) or np.any(np.abs(x) >= 1e7):
        return None
    out = np.empty(x.shape + (8,), dtype=np.uint8)
    flat, rows = x.ravel(), out.reshape(-1, 8)
    text, fits = _fixed3(flat)
    rows[:] = text
    left = np.flatnonzero(~fits)
    for d in PDB_DECIMALS[1:]:
        if not left.size:
            return out
        text, fits = _fixed(flat[left], d)
        rows[left[fits]] = text[fits]
        left = left[~fits]
    return out if not left.size else None


def _rounded(x, d: int) -> np.ndarray:
    """|v|·10^d rounded as Python's ``"%.<d>f"`` rounds v (the exact binary value, half to even),
    int64: v·10^d rounded to the nearest integer agrees with it except where v·10^d lies within
    rounding error of a half, and those few values are rounded by Python itself."""
    s = x * 10.0 ** d
    q = np.rint(s)
    for i in np.flatnonzero(np.abs(np.abs(s - np.trunc(s)) - 0.5) < 1e-6):
        q[i] = float(("%.*f" % (d, x[i])).replace(".", ""))
    return np.abs(q).astype(np.int64)


def _text(items: list, width: int) -> np.ndarray:
    """Byte strings of ``width`` bytes each as an (n, width) uint8 array."""
    return np.array(items, dtype=f"S{width}").view(np.uint8).reshape(len(items), width)


@functools.cache
def _tables():
    """The look-up tables of :func:`_fixed3`, built once and read-only, each entry the
    little-endian number of its bytes (uint64, to be shifted into place): the four bytes before
    the point of a whole part 0 … 9999 (``"   7"``, row k) and of −0 … −999 (``"  -7"``, row
    10 000 + k; −1000 and beyond do not fit), and the three decimals 000 … 999."""
    whole = np.zeros((11000, 4), dtype=np.uint8)
    whole[:10000] = _text([b"%4d" % k for k in range(10000)], 4)
    whole[10000:11000] = _text([b"%4s" % (b"-%d" % k) for k in range(1000)], 4)
    dec = np.zeros((1000, 4), dtype=np.uint8)
    dec[:, :3] = _text([b"%03d" % k for k in range(1000)], 3)
    tables = whole.view("<u4").ravel().astype("<u8"), dec.view("<u4").ravel().astype("<u8")
    for t in tables:
        t.setflags(write=False)
    return tables


def _fixed3(x) -> tuple[np.ndarray, np.ndarray]:
    """``"%8.3f" % v`` of every value of the 1-d array ``x`` (finite, |v| < 1e7) as eight ASCII
    bytes, (n, 8), and whether it is eight characters (n,) (the bytes of one that is not are not
    its text): the whole part's four bytes and the decimals' three looked up by number."""
    whole_text, dec_text = _tables()
    a = _rounded(x, 3)
    whole = a // 1000
    neg = np.signbit(x)  # Python writes −0.000 for a negative value that rounds to 0
    fits = whole < np.where(neg, 1000, 10000)
    row = np.where(fits, whole + 10000 * neg, 0)
    word = whole_text[row] | (0x2E << 32) | (dec_text[a - 1000 * whole] << 40)
    return word.astype("<u8").view(np.uint8).reshape(-1, 8), fits


def _fixed(x, d: int) -> tuple[np.ndarray, np.ndarray]:
    """``"%.<d>f" % v`` of every value of the 1-d array ``x`` (finite, |v| < 1e7) right-aligned in
    eight ASCII bytes, (n, 8), and whether it fits eight characters (n,) (the bytes of one that
    does not are not that text). Digit by digit: the values :func:`_fixed3` leaves, few."""
    a = _rounded(x, d)
    out = np.full(x.shape + (8,), ord(" "), dtype=np.uint8)
    for k in range(d):  # the decimals, last column first
        out[:, 7 - k] = 48 + (a // 10 ** k) % 10
    dot = 7 - d
    out[:, dot] = ord(".")
    whole = a // 10 ** d
    digits = 1 + sum((whole >= 10 ** k).astype(np.int64) for k in range(1, 8))
    for k in range(dot):
        more = digits > k
        out[:, dot - 1 - k][more] = (48 + (whole // 10 ** k) % 10)[more]
    neg = np.signbit(x)
    fits = digits + neg + 1 + d <= 8
    i = np.flatnonzero(neg & fits)
    out[i, dot - 1 - digits[i]] = ord("-")
    return out, fits
