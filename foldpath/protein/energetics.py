"""Native-contact energetics in the attraction: the contact tier's weights
(``core.integrate.ContactTier``) and per-angle weights in γ.

Each native contact c = (i, j) is pulled towards its native C-alpha distance with a weight ε_c;
a weighting says which contacts matter more to the folding chain. Weights are scaled to mean 1,
so the tier's ``contact_scale`` (deg²/Å²) alone sets its strength against γ.

uniform : every contact alike (a plain Gō-like tier).
burial : ε_c ∝ n_i + n_j, the native contacts of its two residues: contacts in densely packed
    regions, which carry most of the native energy in structure-based models, pull harder.
loop : ε_c ∝ 1 / ln |i − j|: the loop a contact closes costs conformational entropy that grows
    with its length (Jacobson–Stockmayer), so long-range contacts pull less.

Per-angle weights c_i in γ = Σ c_i (w − w_g)_i², c_i = (1 + burial_i)^a · (1 + span_i)^b scaled
to mean 1, with two exponents a (``angle_burial``) and b (``angle_span``):

burial_i : the native contacts of the beads the angle turns about — θ at bead b reads bead b, φ
    about the bond b → b+1 the mean of the two — so the angles of densely packed regions are
    pulled harder and those regions reach their native shape first.
span_i : the native contacts whose separation the angle changes (their two beads lie on either
    side of it): the angles that many native contacts need are pulled harder.

The burial count can weigh each native contact by its residues' sequence-specific contact energy
(``burial_weights="mj"``: −e_ij of Miyazawa & Jernigan 1996, Table III, shipped as
data/contact_energies_mj1996.csv, scaled to mean 1), so an angle at a hydrophobic core residue
counts for more than one at a surface pair of the same number of contacts.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CONTACT_WEIGHTS", "BURIAL_WEIGHTS", "contact_weights", "contact_energies",
           "angle_weights", "mean_contact_energy", "model_energies", "helix_costs",
           "HELIX_PROPENSITY", "DEFAULTS", "THESIS"]

CONTACT_WEIGHTS = ("uniform", "burial", "loop", "mj")
BURIAL_WEIGHTS = ("count", "mj")  # how the burial count counts a native contact

# the defaults of FoldParams and of the command line, and what --preset thesis uses instead
# (the thesis's attraction: γ alone)
# angle_burial = 1 (every other term off): chosen over every protein of data/experiments.csv (17
# proteins, 57 pairs) from the extended start and 30 perturbed starts each (docs/method.md §11;
# benchmarks/study_attraction.py)
DEFAULTS = {"contact_scale": 0.0, "contact_weights": "uniform", "contact_range": 0.0,
            "angle_burial": 1.0, "angle_span": 0.0, "angle_stiffness": 0.0,
            "angle_energy": 0.0, "burial_weights": "count"}
THESIS = {"contact_scale": 0.0, "angle_burial": 0.0, "angle_span": 0.0, "angle_stiffness": 0.0,
          "angle_energy": 0.0}
# residue names read as one of the 20 of the energy table
_ALIASES = {"MSE": "MET", "HSD": "HIS", "HSE": "HIS", "HIE": "HIS", "HID": "HIS", "HIP": "HIS",
            "CYX": "CYS", "SEC": "CYS"}
_ENERGIES: tuple | None = None


def contact_weights(contacts: np.ndarray, p: int, scheme: str, residue_names=None) -> np.ndarray:
    """ε_c (mean 1) for native ``contacts`` (c, 2) of a chain of ``p`` beads by ``scheme``
    (``"mj"``: the contact energy −e_ij of its two residues, :func:`contact_energies`, which
    needs ``residue_names``, the p three-letter names)."""
    contacts = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
    c = contacts.shape[0]
    if scheme not in CONTACT_WEIGHTS:
        raise ValueError(f"unknown contact weighting {scheme!r} ({', '.join(CONTACT_WEIGHTS)})")
    if c == 0:
        return np.zeros(0)
    i, j = contacts[:, 0], contacts[:, 1]
    if scheme == "uniform":
        w = np.ones(c)
    elif scheme == "mj":
        if residue_names is None:
            raise ValueError("contact weighting 'mj' needs the residue names")
        w = contact_energies(residue_names, contacts)
    elif scheme == "burial":
        n = np.bincount(np.concatenate([i, j]), minlength=p).astype(float)
        w = n[i] + n[j]
    else:
        w = 1.0 / np.log(np.maximum(np.abs(j - i), 2).astype(float))
    return w * (c / w.sum())


def _energy_table() -> tuple:
    global _ENERGIES
    if _ENERGIES is None:
        from .shipped import data_dir

        lines = [ln for ln in (data_dir() / "contact_energies_mj1996.csv").read_text().splitlines()
                 if ln.strip() and not ln.startswith("#")]
        names = lines[0].split(",")[1:]
        table = np.array([[float(v) for v in ln.split(",")[1:]] for ln in lines[1:]])
        _ENERGIES = ({n: k for k, n in enumerate(names)}, table)
    return _ENERGIES


def contact_energies(residue_names, contacts: np.ndarray) -> np.ndarray:
    """−e_ij (Miyazawa & Jernigan 1996; > 0, favourable) of every native contact (c, 2), by its
    two residues' names (three-letter); a residue outside the table's 20 takes the table's mean."""
    index, table = _energy_table()
    k = np.array([index.get(_ALIASES.get(n, n), -1) for n in residue_names], dtype=np.int64)
    contacts = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
    a, b = k[contacts[:, 0]], k[contacts[:, 1]]
    known = (a >= 0) & (b >= 0)
    e = np.full(len(contacts), table.mean())
    e[known] = table[a[known], b[known]]
    return -e


def model_energies(residue_names, contacts: np.ndarray, atom_counts=None) -> np.ndarray:
    """The two-segment model's contact energies in kT (:mod:`.segments`): each native contact's
    −e_ij (:func:`contact_energies`) times its residues' native heavy-atom contacts
    (``atom_counts``, c, from ``Chain.heavy_atom_counts``), scaled so that their total is the
    −e_ij total. Structure-based Ising models weigh a residue pair by its heavy atoms in
    contact; the MJ factor keeps the sequence's part and the total keeps the MJ stability scale.
    Without ``atom_counts`` (a file without side chains) or with none in contact: −e_ij alone."""
    mj = contact_energies(residue_names, contacts)
    if atom_counts is None:
        return mj
    w = mj * np.asarray(atom_counts, dtype=float)
    total = w.sum()
    return w * (mj.sum() / total) if total > 0 else mj


# intrinsic helix propensity, kcal/mol relative to alanine, for a solvent-exposed residue in the
# middle of a helix: Pace & Scholtz, Biophys. J. 75 (1998) 422 (the abstract's nineteen values;
# proline's from the paper's scale)
HELIX_PROPENSITY = {"ALA": 0.0, "LEU": 0.21, "ARG": 0.21, "MET": 0.24, "LYS": 0.26, "GLN": 0.39,
                    "GLU": 0.40, "ILE": 0.41, "TRP": 0.49, "SER": 0.50, "TYR": 0.53, "PHE": 0.54,
                    "VAL": 0.61, "HIS": 0.61, "ASN": 0.65, "THR": 0.66, "CYS": 0.68, "ASP": 0.69,
                    "GLY": 1.00, "PRO": 3.16}
RT = 0.593  # kcal/mol at 298 K


def helix_costs(residue_names, coords: np.ndarray, links=(), alpha: float = 1.0,
                center: str = "chain") -> np.ndarray:
    """Each residue's cost of being native beside the two-segment model's q, in kT (p,): for a
    residue inside a helix of the C-alpha trace (``sse.assign_from_trace``), α times its helix
    propensity ΔΔG / RT (:data:`HELIX_PROPENSITY`; a residue outside the table takes the table's
    mean), else 0; then shifted by one constant so that the costs sum to 0 over the chain
    (``center="chain"``: the folding midpoint stays where it was) or over the helix residues
    (``"helices"``: only which helices are cheap changes, the others' costs stay 0)."""
    from .sse import assign_from_trace

    p = len(residue_names)
    mean = float(np.mean(list(HELIX_PROPENSITY.values())))
    h = np.array([HELIX_PROPENSITY.get(_ALIASES.get(n, n), mean) for n in residue_names]) / RT
    inside = np.zeros(p, dtype=bool)
    for kind, s, e in assign_from_trace(coords, links):
        if kind == "a":
            inside[s:e + 1] = True
    costs = np.where(inside, alpha * h, 0.0)
    if center == "chain":
        return costs - costs.mean() if p else costs
    if center == "helices":
        if inside.any():
            costs[inside] -= costs[inside].mean()
        return costs
    raise ValueError(f"center must be chain or helices, not {center!r}")


def native_stiffness(coords: np.ndarray, contacts: np.ndarray) -> np.ndarray:
    """The diagonal of the native contacts' Hessian in torsion space: for every angle
    (θ…, φ…; 2p − 5), Σ_c (∂d_c/∂w_i)² over the native contacts c at the native ``coords``
    (p, 3), Å². Turning angle i about its axis â through pivot q moves the beads after it by
    â × (x − q); a contact's distance changes only when its beads lie on either side."""
    x = np.asarray(coords, dtype=float)
    contacts = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
    p = x.shape[0]
    lo, hi = contacts.min(axis=1), contacts.max(axis=1)
    u = x[hi] - x[lo]
    u /= np.linalg.norm(u, axis=1)[:, None]
    out = np.zeros(2 * p - 5)
    for t in range(p - 2):  # θ_t: pivot bead t + 1, axis ⟂ the plane (t, t+1, t+2), turns t + 2 …
        a = np.cross(x[t] - x[t + 1], x[t + 2] - x[t + 1])
        a /= np.linalg.norm(a)
        m = (lo <= t) & (hi >= t + 2)
        out[t] = np.sum(np.einsum("ij,ij->i", u[m], np.cross(a, x[hi[m]] - x[t + 1])) ** 2)
    for t in range(p - 3):  # φ_t: axis the bond t + 1 → t + 2, turns t + 3 …
        a = x[t + 2] - x[t + 1]
        a /= np.linalg.norm(a)
        m = (lo <= t) & (hi >= t + 3)
        out[p - 2 + t] = np.sum(np.einsum("ij,ij->i", u[m], np.cross(a, x[hi[m]] - x[t + 1])) ** 2)
    return out


def _interval_counts(first: np.ndarray, last: np.ndarray, n: int) -> np.ndarray:
    """For t = 0 … n − 1, how many intervals [first_c, last_c] contain t (empty ones count
    nowhere), by a difference array."""
    keep = first <= last
    d = np.zeros(n + 1)
    np.add.at(d, np.clip(first[keep], 0, n), 1.0)
    np.add.at(d, np.clip(last[keep] + 1, 0, n), -1.0)
    return np.cumsum(d[:n])


def mean_contact_energy(contacts: np.ndarray, energies: np.ndarray, p: int) -> np.ndarray:
    """Per bead, the mean of ``energies`` (c,) over its native ``contacts`` (c, 2), scaled so
    that the beads with contacts average 1; a bead without native contacts takes 1."""
    contacts = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
    n = np.bincount(contacts.ravel(), minlength=p).astype(float)
    tot = np.bincount(contacts.ravel(), weights=np.repeat(np.asarray(energies, float), 2),
                      minlength=p)
    has = n > 0
    m = np.ones(p)
    m[has] = tot[has] / n[has]
    m[has] /= m[has].mean()
    return m


def angle_weights(contacts: np.ndarray, p: int, burial: float = 0.0, span: float = 0.0,
                  stiffness: float = 0.0, coords: np.ndarray | None = None,
                  burial_counts: np.ndarray | None = None, energy: float = 0.0,
                  energies: np.ndarray | None = None):
    """Per-angle weights (2p − 5,), mean 1, for γ of a chain of ``p`` beads with native
    ``contacts`` (c, 2): (1 + burial count)^burial · (1 + span count)^span · (1 + H_i / mean H)^
    stiffness, H the native contacts' stiffness along each angle (:func:`native_stiffness`, needs
    the native ``coords``); None when every exponent is 0 (γ unweighted). ``burial_counts``
    (c,), mean 1, is what each contact adds to its beads' burial count (default 1 each; e.g.
    :func:`contact_energies` scaled to mean 1). With ``energy`` E > 0 the weights are also
    multiplied by m^E, m the mean of ``energies`` (c,) over the native contacts of the beads the
    angle turns about (:func:`mean_contact_energy`, mean 1): an angle among strongly
    interacting contacts is pulled harder than one among weak ones, however many there are."""
    if burial < 0 or span < 0 or stiffness < 0 or energy < 0:
        raise ValueError("angle weight exponents must be ≥ 0")
    if burial == 0 and span == 0 and stiffness == 0 and energy == 0:
        return None
    contacts = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
    lo, hi = contacts.min(axis=1), contacts.max(axis=1)
    if burial_counts is None:
        n = np.bincount(contacts.ravel(), minlength=p).astype(float)
    else:
        n = np.bincount(contacts.ravel(), weights=np.repeat(np.asarray(burial_counts, float), 2),
                        minlength=p)
    bur = np.concatenate([n[1:p - 1],  # θ_t turns about bead t + 1
                          0.5 * (n[1:p - 2] + n[2:p - 1])])  # φ_t about the bond t + 1 → t + 2
    # θ_t turns beads t + 2 … about bead t + 1: it changes the distance of a pair on either
    # side of the pivot; φ_t turns beads t + 3 … about the bond t + 1 → t + 2, whose own beads
    # keep their distances to everything it turns
    spn = np.concatenate([_interval_counts(lo, hi - 2, p - 2), _interval_counts(lo, hi - 3, p - 3)])
    c = (1.0 + bur) ** burial * (1.0 + spn) ** span
    if energy > 0:
        if energies is None:
            raise ValueError("energy weights need the native contacts' energies")
        m = mean_contact_energy(contacts, energies, p)
        c = c * np.concatenate([m[1:p - 1], 0.5 * (m[1:p - 2] + m[2:p - 1])]) ** energy
    if stiffness > 0:
        if coords is None:
            raise ValueError("stiffness weights need the native coordinates")
        h = native_stiffness(coords, contacts)
        c = c * (1.0 + h / max(h.mean(), 1e-300)) ** stiffness
    return c * (len(c) / c.sum())
