"""What iisim wrote into an output directory: the file manifest in its marker file.

Every output directory iisim writes has one *marker* file, a JSON object (``run.json`` of
a run directory, ``numbers.json`` of a report) holding a ``manifest`` block::

    "manifest": {"format": "iisim-manifest", "version": 1,
                 "files": {"observations.ecsv": {"bytes": 81234, "sha256": "...",
                                                  "rows": 360}, ...}}

with every other file of the directory, its size, SHA-256 checksum and, for ECSV and FITS
tables, the number of data rows. The manifest answers two questions:

- *is this directory iisim's own?* Only when the marker has this structure and every file
  in the directory is listed (or is iisim's scratch: a nested-sampling checkpoint): then,
  and only then, ``--force`` may replace it (:func:`foreign_files`);
- *is this file what iisim wrote?* ``infer`` compares the checksum of the observation
  table before fitting it (:func:`changed`), so a truncated or edited
  table is refused instead of fitted.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from iisim.io.lock import PARTIAL_TAG

FORMAT = "iisim-manifest"
VERSION = 1

#: The nested-sampling checkpoint of a run directory (``iisim.io.rundir``).
CHECKPOINT = ".dynesty-checkpoint.pkl"
#: Files iisim writes while it works (the nested-sampling checkpoint, its record and
#: dynesty's temporary copy), iisim's own though no manifest lists them.
SCRATCH_PREFIXES = (CHECKPOINT,)


def sha256(path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def ecsv_rows(path) -> int:
    """Number of data rows of an ECSV file: lines after the header (``#`` lines) and the
    line of column names, blank lines not counted."""
    rows = -1
    with open(path, "rb") as fh:
        for line in fh:
            if line.startswith(b"#") or not line.strip():
                continue
            rows += 1
    return max(rows, 0)


def fits_rows(path) -> int:
    """Number of rows of the first binary table of a FITS file (its NAXIS2), from the
    headers alone."""
    from astropy.io import fits

    with fits.open(path, memmap=True) as hdul:
        return next((int(h.header["NAXIS2"]) for h in hdul[1:]
                     if h.header.get("XTENSION") == "BINTABLE"), 0)


def table_rows(path) -> int | None:
    """Data rows of an ECSV or FITS table file, None for other files."""
    suffix = Path(path).suffix
    if suffix == ".ecsv":
        return ecsv_rows(path)
    if suffix == ".fits":
        try:
            return fits_rows(path)
        except (OSError, ValueError, KeyError):
            return None
    return None


def walk(directory):
    """(relative posix path, is a directory) of everything below ``directory``, sorted;
    symbolic links are reported, never followed."""
    directory = Path(directory)
    out = []
    for root, dirs, files in os.walk(directory):
        base = Path(root)
        for name in dirs:
            path = base / name
            out.append((path.relative_to(directory).as_posix(), not path.is_symlink()))
        out += [((base / name).relative_to(directory).as_posix(), False) for name in files]
    return sorted(out)


def describe_file(path) -> dict:
    path = Path(path)
    entry = {"bytes": path.stat().st_size, "sha256": sha256(path)}
    rows = table_rows(path)
    if rows is not None:
        entry["rows"] = rows
    return entry


def build(directory, marker: str, files=None) -> dict:
    """The manifest block of ``directory``: every file except ``marker`` (or only
    ``files``, relative paths), sorted."""
    directory = Path(directory)
    if files is None:
        files = [rel for rel, is_dir in walk(directory)
                 if not is_dir and Path(rel).name != PARTIAL_TAG]
    listed = {name: describe_file(directory / name) for name in sorted(files)
              if name != marker}
    return {"format": FORMAT, "version": VERSION, "files": listed}


def read_marker(directory, marker: str) -> tuple[dict | None, str]:
    """(marker content, "") when ``directory/marker`` is a marker iisim wrote, else
    (None, why not)."""
    path = Path(directory) / marker
    if not path.is_file():
        return None, f"it has no {marker}"
    try:
        content = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None, f"its {marker} is not a JSON file iisim wrote"
    block = content.get("manifest") if isinstance(content, dict) else None
    if not isinstance(block, dict) or block.get("format") != FORMAT \
            or not isinstance(block.get("files"), dict):
        if isinstance(content, dict) and "iisim_version" in content:
            return None, (f"its {marker} has no file manifest (written by iisim "
                          f"{content['iisim_version']}, before manifests)")
        return None, f"its {marker} is not one iisim wrote (no iisim manifest)"
    version = block.get("version")
    if not isinstance(version, int) or version > VERSION:
        return None, (f"its {marker} has manifest version {version!r}, newer than this "
                      f"iisim understands ({VERSION})")
    return content, ""


def is_scratch(name: str) -> bool:
    return name == PARTIAL_TAG or any(name.startswith(p) for p in SCRATCH_PREFIXES)


def foreign_files(directory, content: dict, marker: str) -> list[str]:
    """Files and directories in ``directory`` that the manifest does not list (relative
    paths, sorted; a directory is listed when a listed file lies inside it)."""
    listed = set(content["manifest"]["files"]) | {marker}
    parents = {p for name in listed for p in Path(name).parents if str(p) != "."}
    parents = {p.as_posix() for p in parents}
    out = []
    for rel, is_dir in walk(directory):
        if is_dir:
            if rel not in parents:
                out.append(rel + "/")
        elif rel not in listed and not ("/" not in rel and is_scratch(rel)):
            out.append(rel)
    # report a foreign directory once, not every file in it
    return [r for r in out if not any(r != d and r.startswith(d) for d in out
                                      if d.endswith("/"))]


def changed(directory, content: dict, name: str) -> str:
    """"" when ``directory/name`` is what the manifest records, else what differs."""
    entry = content["manifest"]["files"].get(name)
    path = Path(directory) / name
    if entry is None:
        return f"{name} is not in the manifest"
    if not path.is_file():
        return f"{name} is missing"
    if path.stat().st_size == entry.get("bytes") and sha256(path) == entry.get("sha256"):
        return ""
    what = f"{path.stat().st_size} bytes, {entry.get('bytes')} when written"
    if "rows" in entry:
        what = f"{table_rows(path)} rows, {entry['rows']} when written; " + what
    return f"{name} has changed since iisim wrote it ({what})"
