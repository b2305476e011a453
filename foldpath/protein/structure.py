"""PDB / mmCIF → one frozen :class:`Chain` of C-alpha atoms (the only Biopython importer).

Rules (docs/method.md §1, §10):

- model 1 and the first chain holding amino acids, unless ``model`` / ``chain`` say otherwise;
- standard amino acids and common modified ones (MSE, SEP, …: Biopython's extended table);
- alternate locations: the highest occupancy wins (ties: the first listed, Biopython's rule);
- residues keep their PDB numbers and insertion codes; a residue range (a HELIX/SHEET record,
  ``residues``, ``--regions``) runs in file order from its first residue to its last, since
  numbers need not rise along a chain (``residue_run``);
- consecutive C-alpha atoms more than 4.2 Å apart are a chain break. By default
  (``gaps="bridge"``) the two sides are joined by a virtual link of the observed C-alpha distance (the
  kinematic model takes any fixed link length) and the break is recorded in ``Chain.breaks``;
  ``gaps="refuse"`` makes it an error naming both residues, ``gaps="longest"`` keeps the longest
  unbroken segment;
- several chains (``chain="A,B"``) are joined in the order given by virtual links, recorded
  the same way;
- residues named UNK with a C-alpha are residues of unknown type (X), and so are residues of a
  name outside the table (D-amino acids, newer modified residues) when peptide-bonded to a
  neighbour; HETATM groups named like amino acids but bonded to none (a free phenylalanine,
  S-adenosylhomocysteine) are ligands, left out with a note;
- gzip-compressed files are read transparently.
"""

from __future__ import annotations

import gzip
import io
import math
import re
import stat
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..core.geometry import bond_lengths, torsions_from_coords
from ..errors import SelectionError, StructureError
from .sse import assign_from_trace

__all__ = ["Chain", "SSE", "Break", "load_chain", "read_structure_text", "output_name",
           "ATOM_CONTACT", "BREAK_DISTANCE", "MIN_RESIDUES", "GAP_MODES"]

BREAK_DISTANCE = 4.2  # Å, consecutive C-alpha farther apart = chain break
PEPTIDE_BOND = 2.0  # Å, C(i)-N(i+1) at most: a residue outside ATOM records is in the chain
MIN_BOND = 2.5  # Å, consecutive C-alpha closer than this is not a peptide bond
MIN_RESIDUES = 5
MAX_COORD = 9999.0  # Å; PDB columns hold at most 8 characters
GAP_MODES = ("bridge", "refuse", "longest")
ATOM_CONTACT = 4.5  # Å, heavy atoms this close are in contact (structure-based Ising models)
JOIN_SEPARATION = 10_000  # sequence positions between joined chains: never a local pair


@dataclass(frozen=True)
class Break:
    """A virtual link after bead ``index`` (0-based): a chain break bridged or a chain join.

    length : the observed C-alpha distance, Å (the link's fixed length); missing : residues
    absent between the two sides by their numbers (0 if unknown); kind : "gap" or "join".
    """

    index: int
    length: float
    missing: int
    kind: str
    left: str
    right: str


@dataclass(frozen=True)
class SSE:
    """A secondary-structure element: ASCII name (a1, b2…), 0-based inclusive index range."""

    name: str
    start: int
    end: int

    @property
    def kind(self) -> str:
        return {"a": "helix", "b": "strand"}.get(self.name[:1], "region")

    def __len__(self) -> int:
        return self.end - self.start + 1


@dataclass(frozen=True)
class Chain:
    """A C-alpha chain.

    sequence : one-letter codes, length p; residue_names : three-letter names;
    residue_ids : PDB numbers with insertion code, e.g. ``"52"``, ``"52A"``;
    coords : ndarray (p, 3), Å; lengths : (p − 1,), Å; theta : (p − 2,), rad; phi : (p − 3,), rad;
    sses : secondary-structure elements; sse_source : where they came from;
    atom_contacts : (m, 3) int rows (i, j, count), i < j in key order, the residue pairs with
    heavy atoms (not hydrogen) within ATOM_CONTACT Å in the native and their number of such atom
    pairs; None when the file has no side chains (fewer than half of its residues other than
    glycine and alanine with a heavy atom past C-beta: C-alpha-only, backbone-only or C-beta
    models).
    """

    pdb_id: str
    source: str
    chain_id: str
    model: int
    sequence: str
    residue_names: tuple
    residue_ids: tuple
    coords: np.ndarray
    lengths: np.ndarray
    theta: np.ndarray
    phi: np.ndarray
    sses: tuple = ()
    sse_source: str = "none"
    notes: tuple = field(default_factory=tuple)
    breaks: tuple = ()
    atom_contacts: np.ndarray | None = None

    def heavy_atom_counts(self, contacts: np.ndarray) -> np.ndarray | None:
        """The native heavy-atom pairs within ATOM_CONTACT Å of each residue pair of
        ``contacts`` (c, 2) (either order), or None when the file gave no side chains."""
        if self.atom_contacts is None:
            return None
        c = np.asarray(contacts, dtype=np.int64).reshape(-1, 2)
        n = self.n_residues
        if len(c) and (c.min() < 0 or c.max() >= n):
            raise ValueError(f"contact indices must lie in 0 … {n - 1}")
        out = np.zeros(len(c), dtype=np.int64)
        if not len(self.atom_contacts) or not len(c):
            return out
        lo, hi = c.min(axis=1), c.max(axis=1)
        key = self.atom_contacts[:, 0] * n + self.atom_contacts[:, 1]
        want = lo * n + hi
        at = np.minimum(np.searchsorted(key, want), len(key) - 1)
        found = key[at] == want
        out[found] = self.atom_contacts[at[found], 2]
        return out

    @property
    def n_residues(self) -> int:
        return len(self.sequence)

    @property
    def positions(self) -> np.ndarray:
        """Sequence position of every bead (p,): its index plus the residues missing before it
        (gaps), and JOIN_SEPARATION per chain join, so sequence separations stay true."""
        pos = np.arange(self.n_residues, dtype=np.int64)
        for b in self.breaks:
            pos[b.index + 1:] += JOIN_SEPARATION if b.kind == "join" else b.missing
        return pos

    @property
    def n_dof(self) -> int:
        return 2 * self.n_residues - 5

    @property
    def torsions(self) -> np.ndarray:
        """w = [θ…, φ…], shape (2p − 5,), radians."""
        return np.concatenate([self.theta, self.phi])

    @property
    def chain_label(self) -> str:
        """The chain ID(s) for messages and titles: "(blank)" for a file's blank ID (files
        written by simulation packages), which would otherwise print as nothing."""
        return ",".join(c.strip() or "(blank)" for c in self.chain_id.split(","))

    def with_sses(self, sses, source: str, note: str | None = None) -> "Chain":
        notes = self.notes + ((note,) if note else ())
        return replace(self, sses=tuple(sses), sse_source=source, notes=notes)

    def index_of(self, residue_id: str) -> int:
        try:
            return self.residue_ids.index(residue_id)
        except ValueError:
            raise SelectionError(f"no residue {residue_id} in chain {self.chain_id}", self.source)


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


# --------------------------------------------------------------------------- reading text


def read_structure_text(path: str | Path) -> str:
    """Text of a structure file, gunzipped when needed; errors name the file."""
    path = Path(path)
    where = str(path)
    if not path.exists():
        raise StructureError("a link to nothing (or a loop of links)" if path.is_symlink()
                             else "file not found", where)
    if path.is_dir():
        raise StructureError("is a directory, not a structure file", where)
    mode = path.stat().st_mode
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):  # /dev/zero would never end, a terminal waits
        raise StructureError("a device, not a structure file", where)
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise StructureError(f"cannot read ({e.strerror})", where)
    if raw[:2] == b"\x1f\x8b":
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError, gzip.BadGzipFile) as e:
            raise StructureError(f"damaged gzip file ({e})", where)
    if not raw.strip():
        raise StructureError("empty file", where)
    if b"\x00" in raw[:65536]:
        raise StructureError("binary data, not a PDB or mmCIF structure", where)
    # every line ending as "\n": Windows' "\r\n" and the old Mac "\r" alike
    text = raw.decode("latin-1").replace("\r\n", "\n").replace("\r", "\n")
    head = text[:2048].lstrip().lower()
    if head.startswith("<!doctype") or head.startswith("<html") or "<html" in head[:512]:
        raise StructureError("an HTML page, not a PDB or mmCIF structure", where)
    return text


def _is_mmcif(text: str) -> bool:
    head = text.lstrip()[:200]
    if head.startswith("data_") or "\n_atom_site." in text:
        return True
    # a leading comment: mmCIF's "#", unless the file has PDB coordinate records
    return head.startswith("#") and not re.search(r"^(ATOM  |HETATM)", text, re.M)


def _check_atom_site(d: dict, where: str) -> None:
    """A truncated mmCIF file: its _atom_site loop's last row is incomplete, which Biopython
    reads without a word (it deals a loop's values out to its columns in turn), so the columns
    differ in length."""
    lengths = {len(v) for k, v in d.items() if k.startswith("_atom_site.") and isinstance(v, list)}
    if len(lengths) > 1:
        raise StructureError("truncated or damaged mmCIF file (the last row of its _atom_site "
                             "table is incomplete)", where)


def _parse_pdb(text: str):
    """Biopython's structure of a PDB text. Its header parser fails on some damaged headers
    (REMARK 350 lines out of order: an UnboundLocalError) whose coordinates are sound; such a
    file is read again from its first coordinate record on (the HELIX/SHEET records are read
    from the text by this module, not by Biopython)."""
    from Bio.PDB import PDBParser

    try:
        return PDBParser(QUIET=True).get_structure("x", io.StringIO(text))
    except MemoryError:
        raise
    except Exception as first:  # noqa: BLE001 - retried below, re-raised if the retry fails
        start = re.search(r"^(ATOM  |HETATM|MODEL )", text, re.M)
        if start is None or start.start() == 0:
            raise
        try:  # the coordinate section as Biopython reads it, without the header before it
            return PDBParser(QUIET=True).get_structure("x", io.StringIO(text[start.start():]))
        except Exception:  # noqa: BLE001 - the first failure is the one to report
            raise first from None


def _parse(text: str, where: str):
    from Bio.PDB import MMCIFParser
    from Bio.PDB.PDBExceptions import PDBConstructionException, PDBConstructionWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PDBConstructionWarning)
        try:
            if _is_mmcif(text):
                if "_atom_site." not in text:
                    raise StructureError("mmCIF file without an _atom_site table", where)
                parser = MMCIFParser(QUIET=True)
                try:
                    structure = parser.get_structure("x", io.StringIO(text))
                finally:  # also when the cut row made Biopython fail: say so, not its IndexError
                    _check_atom_site(getattr(parser, "_mmcif_dict", {}), where)
                fmt = "mmcif"
            else:
                if not re.search(r"^(ATOM  |HETATM)", text, re.M):
                    raise StructureError("no ATOM or HETATM records: not a PDB structure", where)
                for n, line in enumerate(text.splitlines(), start=1):
                    if line.startswith(("ATOM  ", "HETATM")) and len(line.rstrip("\r\n")) < 54:
                        raise StructureError(
                            f"truncated or damaged coordinate record at line {n}", where
                        )
                structure = _parse_pdb(text)
                fmt = "pdb"
        except StructureError:
            raise
        except (PDBConstructionException, ValueError, KeyError, IndexError, TypeError) as e:
            msg = str(e).splitlines()[0] if str(e) else type(e).__name__
            raise StructureError(f"cannot parse structure ({msg})", where)
        except Exception as e:  # noqa: BLE001 - the parser's own bugs on damaged headers (e.g.
            # an UnboundLocalError for REMARK 350 lines out of order) are still bad input here
            raise StructureError(f"cannot parse structure (the parser failed: {type(e).__name__})", where)
    return structure, fmt


# --------------------------------------------------------------------------- residues


# residue names of simulation force fields (CHARMM's histidines, AMBER's protonation states),
# which the PDB's chemical component dictionary lacks or gives another meaning (HSE there is
# homoserine): files written by MD packages use them for ordinary amino acids
FORCE_FIELD_NAMES = {"HSD": "H", "HSE": "H", "HSP": "H", "HID": "H", "HIE": "H", "HIP": "H",
                     "CYX": "C", "CYM": "C", "ASH": "D", "GLH": "E", "LYN": "K"}


def _amino_acid_table() -> dict:
    from Bio.Data.PDBData import protein_letters_3to1_extended

    return {**protein_letters_3to1_extended, **FORCE_FIELD_NAMES}


def _rid(residue) -> str:
    _, num, icode = residue.id
    icode = icode.strip()
    return f"{num}{icode}"


def _rkey(residue_id: str) -> tuple:
    m = re.fullmatch(r"(-?\d+)(\S?)", residue_id)  # a damaged file's insertion code: any character
    if not m:
        raise ValueError(residue_id)
    return int(m.group(1)), m.group(2).upper()


def _bonded(a, b) -> bool:
    """Residues a, b (in file order) are consecutive in the polymer: a peptide bond C(a)-N(b)
    or, without those atoms (C-alpha-only files), C-alpha atoms at most BREAK_DISTANCE apart."""
    if "C" in a and "N" in b:
        return float(a["C"] - b["N"]) <= PEPTIDE_BOND
    return float(a["CA"] - b["CA"]) <= BREAK_DISTANCE


def _amino_residues(chain, table, ligands: list | None = None) -> list:
    """The chain's residues with a C-alpha: those of ATOM records named as amino acids, and the
    others (HETATM records: MSE, a free phenylalanine, S-adenosylhomocysteine, which Biopython's
    table names too; residue names it lacks: D-amino acids, newer modified residues) only when
    peptide-bonded to a neighbour. The ligands so left out are appended to ``ligands``."""
    cand = []
    for res in chain:
        het, _, _ = res.id
        if het == "W" or "CA" not in res:
            continue
        atom = res["CA"]
        if atom.element not in ("C", "", "X") and atom.element is not None and not (
                "N" in res or "C" in res):
            # a lone calcium named CA; with backbone atoms beside it, it is the C-alpha that a
            # file without element columns names flush left (CHARMM, NAMD: Biopython reads Ca)
            continue
        cand.append(res)
    out = []
    for i, res in enumerate(cand):
        name = res.get_resname().strip().upper()
        if (res.id[0] == " " and (name in table or name == "UNK")) or (
                i > 0 and _bonded(cand[i - 1], res)) or (
                i + 1 < len(cand) and _bonded(res, cand[i + 1])):
            out.append(res)
        elif ligands is not None and name in table:
            ligands.append(f"{name} {_rid(res)}")
    return out


_RANGE = re.compile(r"^\s*(-?\d+[A-Za-z]?)\s*(?:-|:|\.\.)\s*(-?\d+[A-Za-z]?)\s*$")


def parse_residue_range(text: str) -> tuple[tuple, tuple]:
    """``"5-60"`` → ((5, ''), (60, '')); insertion codes allowed (``"52A-60"``)."""
    m = _RANGE.match(text or "")
    if not m:
        raise SelectionError(f"residue range {text!r} is not START-END (e.g. 5-60)")
    a, b = _rkey(m.group(1)), _rkey(m.group(2))
    if a > b:
        raise SelectionError(f"residue range {text!r} ends before it starts")
    return a, b


# --------------------------------------------------------------------------- SSE records


def _sse_records_pdb(text: str, chain_id: str) -> list[tuple[str, tuple, tuple]]:
    recs = []
    for line in text.splitlines():
        if line.startswith("HELIX "):
            line = line.ljust(80)
            try:
                cls = int(line[38:40].strip() or 1)
            except ValueError:
                cls = 1
            if cls != 1 or line[19] != chain_id:
                continue  # only right-handed α helices (3-10 helices are class 5)
            try:
                recs.append(("a", _rkey(line[21:25].strip() + line[25].strip()),
                             _rkey(line[33:37].strip() + line[37].strip()), None))
            except ValueError:
                continue
        elif line.startswith("SHEET "):
            line = line.ljust(80)
            if line[21] != chain_id:
                continue
            try:
                tag = (line[11:14].strip(), int(line[7:10]))
                recs.append(("b", _rkey(line[22:26].strip() + line[26].strip()),
                             _rkey(line[33:37].strip() + line[37].strip()), tag))
            except ValueError:
                continue
    return recs


def _sse_records_cif(text: str, chain_id: str) -> list[tuple[str, tuple, tuple]]:
    from Bio.PDB.MMCIF2Dict import MMCIF2Dict

    try:
        d = MMCIF2Dict(io.StringIO(text))
    except Exception:  # noqa: BLE001 - a file that parsed once but not as a dict: no records
        return []

    def col(name):
        v = d.get(name, [])
        return [v] if isinstance(v, str) else list(v)

    def icode(v):
        return "" if v in ("?", ".", None) else v

    recs = []
    n = len(col("_struct_conf.conf_type_id"))
    types = col("_struct_conf.conf_type_id")
    cls = col("_struct_conf.pdbx_PDB_helix_class") or ["1"] * n
    for i in range(n):
        if not types[i].upper().startswith("HELX"):
            continue
        if cls[i] not in ("1", "?", "."):
            continue
        try:
            if col("_struct_conf.beg_auth_asym_id")[i] != chain_id:
                continue
            a = _rkey(col("_struct_conf.beg_auth_seq_id")[i]
                      + icode(col("_struct_conf.pdbx_beg_PDB_ins_code")[i] if col("_struct_conf.pdbx_beg_PDB_ins_code") else ""))
            b = _rkey(col("_struct_conf.end_auth_seq_id")[i]
                      + icode(col("_struct_conf.pdbx_end_PDB_ins_code")[i] if col("_struct_conf.pdbx_end_PDB_ins_code") else ""))
        except (ValueError, IndexError):
            continue
        recs.append(("a", a, b, None))
    m = len(col("_struct_sheet_range.sheet_id"))
    for i in range(m):
        try:
            if col("_struct_sheet_range.beg_auth_asym_id")[i] != chain_id:
                continue
            a = _rkey(col("_struct_sheet_range.beg_auth_seq_id")[i]
                      + icode(col("_struct_sheet_range.pdbx_beg_PDB_ins_code")[i] if col("_struct_sheet_range.pdbx_beg_PDB_ins_code") else ""))
            b = _rkey(col("_struct_sheet_range.end_auth_seq_id")[i]
                      + icode(col("_struct_sheet_range.pdbx_end_PDB_ins_code")[i] if col("_struct_sheet_range.pdbx_end_PDB_ins_code") else ""))
            tag = (col("_struct_sheet_range.sheet_id")[i], col("_struct_sheet_range.id")[i])
        except (ValueError, IndexError):
            continue
        recs.append(("b", a, b, tag))
    return recs


def _partners(tag_a, tag_b) -> bool:
    """Two SHEET records pair with each other: same sheet, consecutive strand numbers."""
    if tag_a is None or tag_b is None or tag_a[0] != tag_b[0]:
        return False
    try:
        return abs(int(tag_a[1]) - int(tag_b[1])) == 1
    except ValueError:
        return False


def sses_from_ranges(kind_ranges: list, p: int) -> list[SSE]:
    """Merge and name index ranges (method §4).

    ``kind_ranges``: (kind, start, end[, tag]) with kind "a" or "b", 0-based inclusive indices and
    an optional SHEET tag (sheet id, strand number). Strand segments that overlap or lie ≤ 2
    residues apart merge, except two strands that pair with each other in one sheet (a tight
    hairpin is two strands, not one); overlapping helices merge. Named a1, a2…, b1, b2… in
    sequence order; one-residue elements are dropped.
    """
    out = []
    for kind, gap in (("a", 0), ("b", 2)):
        spans = sorted(
            (max(0, r[1]), min(p - 1, r[2]), r[3] if len(r) > 3 else None)
            for r in kind_ranges
            if r[0] == kind
        )
        merged: list[list] = []  # [start, end, tags]
        for s, e, tag in spans:
            if e < s:
                continue
            if merged and s - merged[-1][1] - 1 <= gap and not any(
                _partners(t, tag) for t in merged[-1][2]
            ):
                merged[-1][1] = max(merged[-1][1], e)
                merged[-1][2].append(tag)
            else:
                merged.append([s, e, [tag]])
        out += [SSE(f"{kind}{i + 1}", m[0], m[1]) for i, m in enumerate(merged) if m[1] > m[0]]
    return out


def residue_run(keys: list[tuple], lo: tuple, hi: tuple) -> tuple[int, int] | None:
    """First and last index (inclusive) of the residues ``lo`` to ``hi`` (``_rkey`` keys) in a
    chain's residues ``keys``, or None.

    Residue numbers need not rise along a chain (1AYE's activation domain, 4A-99A, comes before
    1-309; 1MH1's tag, 1A-2A, before residue 1; 6WQA's fusion, 1001-1106, between 208 and 219), so
    a range is the run in file order from the residue ``lo`` to the residue ``hi``, never every
    residue whose number lies between (which joins residues far apart). When ``lo`` or ``hi``
    has no C-alpha, the longest run of consecutive residues numbered between them (on rising
    numbers, the same residues).
    """
    if lo in keys:
        s = keys.index(lo)
        if hi in keys[s:]:
            return s, s + keys[s:].index(hi)
    runs, start = [], None
    for i, k in enumerate(keys + [None]):
        inside = k is not None and lo <= k <= hi
        if inside and start is None:
            start = i
        elif not inside and start is not None:
            runs.append((start, i - 1))
            start = None
    if not runs:
        return None
    return max(runs, key=lambda r: (keys[r[0]] == lo or keys[r[1]] == hi, r[1] - r[0]))


def _ranges_to_indices(records, keys: list[tuple]) -> list[tuple[str, int, int]]:
    out = []
    for kind, a, b, tag in records:
        run = residue_run(keys, a, b)
        if run:
            out.append((kind, run[0], run[1], tag))
    return out


# --------------------------------------------------------------------------- loading


def output_name(chain, taken=()) -> str:
    """A name for one chain's results among several (a comparison's row, a batch's folder): its
    ID, or the name of its file (``chain.source``) where that says something else (an extract
    such as 1DIV_CTL9.pdb, a renamed file), with the chain, then a count, appended where a name
    in ``taken`` has it. Names are compared case aside: folders whose names differ in case alone
    are one folder on some file systems."""
    name = chain.pdb_id
    stem = Path(chain.source).name.split(".")[0]
    if stem and stem.upper() not in (name.upper(), f"PDB{name.upper()}"):
        name = stem
    used = {t.casefold() for t in taken}
    if name.casefold() in used and chain.chain_id:
        name = f"{name}_{chain.chain_id}"
    base, k = name, 2
    while name.casefold() in used:
        name, k = f"{base}-{k}", k + 1
    return name


def _pdb_id(text: str, path: Path, fmt: str) -> str:
    if fmt == "pdb":
        m = re.match(r"HEADER.{56}([0-9][A-Za-z0-9]{3})", text)
        if m:
            return m.group(1).upper()
    else:
        m = re.search(r"^_entry\.id\s+(\S+)", text, re.M)
        if m and re.fullmatch(r"[0-9][A-Za-z0-9]{3}", m.group(1)):
            return m.group(1).upper()
    stem = path.name.split(".")[0]
    m = re.fullmatch(r"(?:pdb)?([0-9][A-Za-z0-9]{3})", stem, re.I)
    return m.group(1).upper() if m else stem


def _pick_chains(mdl, chain: str | None, table, where: str) -> list:
    chains = list(mdl)
    if chain is None:
        picked = next((c for c in chains if _amino_residues(c, table)), None)
        if picked is None:
            raise StructureError("no protein chain (no amino-acid residue with a C-alpha atom)", where)
        return [picked]
    out = []
    for cid in [c.strip() for c in chain.split(",")]:  # "" or " ": a blank chain ID
        picked = next((c for c in chains if c.id.strip() == cid), None)
        if picked is None:
            have = ", ".join(repr(c.id) for c in chains) or "none"
            raise SelectionError(f"no chain {repr(cid) if cid else 'with a blank ID'} (chains: "
                                 f"{have})", where)
        if picked in out:
            raise SelectionError(f"chain {cid!r} named twice", where)
        out.append(picked)
    return out


def _chain_residues(picked, table, residues: str | None, where: str, ligands: list) -> list:
    res = _amino_residues(picked, table, ligands)
    if not res:
        raise StructureError(f"chain {picked.id!r} holds no amino acids", where)
    for r in res:
        _, num, icode = r.id
        icode = icode.strip()
        # a residue's ID is its number and one character ("52A", a damaged file's "53?"): a
        # digit would read as part of the number ("3" + "1": residue 31), and PDB's column
        # holds one character
        if len(icode) > 1 or (icode and icode in "0123456789"):
            raise StructureError(f"residue {picked.id}:{num} has the insertion code {icode!r}; "
                                 "foldpath reads insertion codes of one character, not a digit",
                                 where)
    if residues is not None:
        run = residue_run([_rkey(_rid(r)) for r in res], *parse_residue_range(residues))
        res = res[run[0]:run[1] + 1] if run else []
        if not res:
            raise SelectionError(f"no residues {residues} in chain {picked.id!r}", where)
    return res


def _refuse_overlaps(coords, labels, where: str) -> None:
    """Two C-alpha atoms closer than MIN_BOND that are not neighbours in the chain: duplicated
    coordinates or chains laid over each other (no protein has them; the collision radius would
    have to shrink to nothing)."""
    from scipy.spatial import cKDTree

    pairs = sorted((i, j) for i, j in cKDTree(coords).query_pairs(MIN_BOND) if j - i > 1)
    if pairs:
        i, j = pairs[0]
        raise StructureError(
            f"residues {labels[i]} and {labels[j]} have C-alpha atoms only "
            f"{float(np.linalg.norm(coords[i] - coords[j])):.2f} Å apart (duplicated or "
            "overlapping residues)", where)


def _links(coords, labels, chain_of, ids, gaps: str, where: str):
    """Breaks (virtual links) between consecutive beads; raises for refused breaks and for
    residues too close to be bonded."""
    d = np.linalg.norm(np.diff(coords, axis=0), axis=1)
    breaks = []
    for i, g in enumerate(d):
        join = chain_of[i] != chain_of[i + 1]
        if g < MIN_BOND and not join:
            raise StructureError(
                f"residues {labels[i]} and {labels[i + 1]} have C-alpha atoms only {g:.2f} Å "
                "apart (duplicated or overlapping residues)", where)
        if g < MIN_BOND and join:
            raise StructureError(
                f"chains join at {labels[i]} and {labels[i + 1]} with C-alpha atoms only "
                f"{g:.2f} Å apart", where)
        if join or g > BREAK_DISTANCE:
            if gaps == "refuse" and not join:
                raise StructureError(
                    f"chain break between residues {labels[i]} and {labels[i + 1]} (C-alpha "
                    f"{g:.1f} Å apart); choose a contiguous range with --residues, or bridge it "
                    "with --gaps bridge", where)
            missing = 0
            if not join:
                missing = max(0, _rkey(ids[i + 1])[0] - _rkey(ids[i])[0] - 1)
            breaks.append(Break(i, float(g), int(missing), "join" if join else "gap",
                                labels[i], labels[i + 1]))
    return breaks


def _elements(text, fmt, picked, chain_of, ids, coords, breaks) -> tuple[list, str]:
    """The chain's SSEs and where they came from: the file's records, mapped chain by chain
    onto the beads, or else the C-alpha trace's (protein/sse.py), or none."""
    ranges = []
    offset = 0
    for c in picked:
        n_c = chain_of.count(c.id)
        if not n_c:
            continue
        keys = [_rkey(i) for i, o in zip(ids, chain_of) if o == c.id]
        recs = _sse_records_cif(text, c.id) if fmt == "mmcif" else _sse_records_pdb(text, c.id)
        ranges += [(kind, lo + offset, hi + offset, *tag)
                   for kind, lo, hi, *tag in _ranges_to_indices(recs, keys)]
        offset += n_c
    sses = sses_from_ranges(ranges, len(ids))
    if sses:
        return sses, "file records"
    spans = assign_from_trace(coords, [b.index for b in breaks])
    sses = [SSE(f"{kind}{i + 1}", s, e) for kind in ("a", "b")
            for i, (_, s, e) in enumerate(x for x in spans if x[0] == kind)]
    return sses, "the C-alpha trace" if sses else "none"


def _repeated_numbers(text: str, chains: set) -> list[str]:
    """Notes for residue numbers a PDB file's first model uses twice in one of ``chains``: two
    C-alpha records under one (chain, number, insertion code) and one alternate location. The
    parser keeps one residue per number, so the trace would silently lose the other (and show a
    gap)."""
    seen, repeats = {}, []
    for n, line in enumerate(text.splitlines(), start=1):
        if line.startswith("ENDMDL"):
            break
        if not line.startswith(("ATOM  ", "HETATM")) or line[12:16] != " CA ":  # "CA  ": Ca²⁺
            continue
        key = (line[21], line[22:26].strip(), line[26].strip())
        if key[0] not in chains:
            continue
        at = (key, line[16])
        if at in seen and not any(k == key for k, _ in repeats):
            repeats.append((key, (seen[at], n)))
        seen.setdefault(at, n)
    return [f"residue number {c}:{num}{ic} is used twice (C-alpha records at lines {a} and {b}): "
            "the parser keeps one residue per number, so the other is left out; renumber the file "
            "to fold both" for (c, num, ic), (a, b) in repeats[:3]] + (
        [f"{len(repeats) - 3} more residue numbers used twice"] if len(repeats) > 3 else [])


def load_chain(
    path: str | Path,
    chain: str | None = None,
    model: int | None = None,
    residues: str | None = None,
    gaps: str = "bridge",
) -> Chain:
    """Load the C-alpha trace of one chain (or of several, joined).

    Parameters
    ----------
    path : PDB or mmCIF file, optionally gzipped.
    chain : chain identifier (author's), or several separated by commas (``"A,B"``): folded as
        one order-constrained chain joined by virtual links; the first chain with amino acids
        by default.
    model : 1-based model number (position in the file); 1 by default.
    residues : ``"START-END"`` in PDB residue numbers, inclusive (applied to every chain).
    gaps : "bridge" (default: a virtual link of the observed length across each chain break),
        "refuse" (a break is an error) or "longest" (keep the longest unbroken segment).

    Raises
    ------
    StructureError, SelectionError
        With the file named, for every input that does not give a usable chain.
    """
    if gaps not in GAP_MODES:
        raise SelectionError(f"unknown gap mode {gaps!r} ({', '.join(GAP_MODES)})", str(path))
    path = Path(path)
    where = str(path)
    text = read_structure_text(path)
    structure, fmt = _parse(text, where)
    models = list(structure)
    if not models:
        raise StructureError("no atoms in the file", where)
    model = 1 if model is None else int(model)
    if not 1 <= model <= len(models):
        raise SelectionError(f"model {model} does not exist (the file has {len(models)})", where)
    table = _amino_acid_table()
    picked = _pick_chains(models[model - 1], chain, table, where)
    res, chain_of, ligands, narrowed = [], [], [], []
    for c in picked:
        r = _chain_residues(c, table, residues, where, ligands)
        if residues is not None and [_rkey(_rid(r[0])), _rkey(_rid(r[-1]))] != list(
                parse_residue_range(residues)):
            narrowed.append(f"{c.id}:{_rid(r[0])}-{_rid(r[-1])}")
        res += r
        chain_of += [c.id] * len(r)
    ids = [_rid(r) for r in res]
    labels = [f"{c}:{i}" for c, i in zip(chain_of, ids)]
    coords = np.array([r["CA"].coord for r in res], dtype=float)
    if not np.all(np.isfinite(coords)):
        bad = labels[int(np.where(~np.all(np.isfinite(coords), axis=1))[0][0])]
        raise StructureError(f"residue {bad} has a non-finite C-alpha coordinate", where)
    if np.abs(coords).max() > MAX_COORD:
        raise StructureError("C-alpha coordinates beyond ±9999 Å", where)
    notes = []
    if narrowed:
        notes.append(f"--residues {residues} reaches beyond the residues with a C-alpha: folding "
                     f"{', '.join(narrowed)}")
    breaks = _links(coords, labels, chain_of, ids, gaps, where) if len(res) > 1 else []
    if gaps == "longest" and any(b.kind == "gap" for b in breaks):
        cuts = [-1] + [b.index for b in breaks if b.kind == "gap"] + [len(res) - 1]
        lo, hi = max(((a + 1, b) for a, b in zip(cuts[:-1], cuts[1:])), key=lambda t: t[1] - t[0])
        notes.append(f"{sum(b.kind == 'gap' for b in breaks)} chain break(s): folding the longest "
                     f"unbroken segment, {labels[lo]}-{labels[hi]}")
        res, chain_of, ids, labels = res[lo:hi + 1], chain_of[lo:hi + 1], ids[lo:hi + 1], labels[lo:hi + 1]
        coords = coords[lo:hi + 1]
        breaks = [replace(b, index=b.index - lo) for b in breaks if lo <= b.index < hi]
    _refuse_overlaps(coords, labels, where)  # on the beads folded (after a --gaps longest cut)
    if len(res) < MIN_RESIDUES:
        what = f"chain {picked[0].id!r}" if len(picked) == 1 else "the chains"
        raise StructureError(
            f"{what} has {len(res)} residues with a C-alpha; at least {MIN_RESIDUES} are needed",
            where,
        )
    names = tuple(r.get_resname().strip().upper() for r in res)
    seq = "".join(table.get(n, "X") for n in names)
    notes += _load_notes(breaks, _repeated_numbers(text, {c.id for c in picked}) if fmt == "pdb"
                         else [], ligands, names, table)
    theta, phi = torsions_from_coords(coords)
    if not (np.all(np.isfinite(theta)) and np.all(np.isfinite(phi))):
        raise StructureError("degenerate geometry (collinear C-alpha atoms)", where)
    sses, source = _elements(text, fmt, picked, chain_of, ids, coords, breaks)
    if source == "the C-alpha trace":
        notes.append("no HELIX/SHEET records: secondary-structure elements assigned from the "
                     f"C-alpha trace ({len(sses)} found; give --regions to set them)")
    elif source == "none":
        notes.append("no secondary-structure elements: no HELIX/SHEET records for the chain and "
                     "no helix or strand in its C-alpha trace (give --regions to set them)")
    return Chain(
        pdb_id=_pdb_id(text, path, fmt),
        source=where,
        chain_id=",".join(c.id for c in picked),
        model=model,
        sequence=seq,
        residue_names=names,
        residue_ids=tuple(ids),
        coords=_frozen(coords),
        lengths=_frozen(bond_lengths(coords)),
        theta=_frozen(theta),
        phi=_frozen(phi),
        sses=tuple(sses),
        sse_source=source,
        notes=tuple(notes),
        breaks=tuple(breaks),
        atom_contacts=_heavy_atom_contacts(res),
    )


def _load_notes(breaks, repeated, ligands, names, table) -> list[str]:
    """The loader's notes on what it bridged, joined, left out or could not name."""
    notes = []
    for b in breaks:
        if b.kind == "gap":
            gap_note = f", {b.missing} residues missing" if b.missing else ""
            notes.append(f"chain break {b.left} → {b.right} ({b.length:.1f} Å{gap_note}) bridged "
                         "by a virtual link of that length")
        else:
            notes.append(f"chains joined {b.left} → {b.right} by a virtual link of {b.length:.1f} Å")
    notes += repeated
    if ligands:
        notes.append(f"{len(ligands)} HETATM group(s) named like amino acids but bonded to no "
                     f"residue of the chain left out as ligands: {', '.join(ligands[:5])}"
                     + (", …" if len(ligands) > 5 else ""))
    unknown = sorted({n for n in names if n not in table})
    if unknown:
        notes.append(f"{sum(n in unknown for n in names)} residue(s) of unknown type (X): "
                     f"{', '.join(unknown)}")
    return notes


_BACKBONE = frozenset({"N", "CA", "C", "O", "OXT", "CB"})  # CB: a C-beta model has no side chain


def _heavy_atom_contacts(res) -> np.ndarray | None:
    """(m, 3) rows (i, j, count), i < j sorted, of the residues ``res`` (chain order) whose heavy
    atoms come within ATOM_CONTACT Å; None without side chains (``Chain.atom_contacts``)."""
    from scipy.spatial import cKDTree

    xyz, owner = [], []
    with_side, longer = 0, 0  # of the residues other than GLY and ALA: those with an atom
    # past C-beta, and all of them
    for i, r in enumerate(res):
        side = False
        for atom in r:
            if atom.element not in ("H", "D"):
                xyz.append(atom.coord)
                owner.append(i)
                side = side or atom.get_id() not in _BACKBONE
        if r.get_resname().strip().upper() not in ("GLY", "ALA"):
            longer += 1
            with_side += side
    if with_side < 0.5 * longer or len(xyz) < 2:
        return None
    owner = np.asarray(owner, dtype=np.int64)
    pairs = cKDTree(np.asarray(xyz, dtype=float)).query_pairs(ATOM_CONTACT, output_type="ndarray")
    a, b = owner[pairs[:, 0]], owner[pairs[:, 1]]
    keep = a != b
    n = len(res)
    key = np.minimum(a, b)[keep] * n + np.maximum(a, b)[keep]
    uniq, count = np.unique(key, return_counts=True)
    out = np.stack([uniq // n, uniq % n, count], axis=1).astype(np.int64)
    out.setflags(write=False)
    return out


def closest_nonbonded(coords: np.ndarray, beta_separation: int = 2) -> float:
    """Smallest C-alpha distance between beads ≥ beta_separation apart along the chain, Å."""
    x = np.asarray(coords, dtype=float)
    p = len(x)
    best = math.inf
    for s in range(beta_separation, p):
        d = np.linalg.norm(x[s:] - x[:-s], axis=1).min()
        best = min(best, float(d))
    return best
