"""flutterlab result files (HDF5): save and load stage results so a user can stop and resume.

Layout (one group per stage result)::

    /modes/eigenvalues, phi_g, generalized_mass, generalized_stiffness, all_eigenvalues,
           dof_point, dof_comp, grid_ids, grid_xyz, grid_T, shapes_basic   (attrs: norm, units)

Files are written atomically (a temporary file in the same folder, then ``os.replace``) with the
permissions the user's umask gives; an existing file is never overwritten unless ``force=True``,
and an output path is checked before any work (:func:`check_output_path`).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from flutterlab.errors import FlutterlabError

FORMAT_VERSION = 1


def json_default(o):
    """``json.dumps(default=...)`` for NumPy arrays/scalars and paths in result documents."""
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(type(o).__name__)


class OutputExistsError(FlutterlabError):
    """An output file exists and overwriting it was not asked for (``force=False``).

    ``path`` is the file; the ``flutterlab`` command presents it as "use --force".
    """

    def __init__(self, path: Path):
        self.path = Path(path)
        super().__init__(f"{self.path} exists (force=True overwrites it)")


def check_output_path(path: str | os.PathLike, force: bool = False, kind: str = "file") -> Path:
    """Refuse an output path that cannot be written, before any work is done.

    Parameters
    ----------
    path : path-like
        A result file (``kind="file"``) or a folder for plots (``kind="dir"``).
    force : bool
        An existing file may be overwritten (a folder where a file is meant never is).
    kind : {"file", "dir"}
        ``"file"``: ``path`` must not be a folder, must not exist unless ``force``, and its
        folder must exist and be writable.  ``"dir"``: ``path`` must be a writable folder, or
        not exist and be creatable (its nearest existing parent is a writable folder).

    Returns
    -------
    Path

    Raises
    ------
    OutputExistsError
        The file exists and ``force`` is False.
    FlutterlabError
        Any other reason the path cannot be written.
    """
    if kind not in ("file", "dir"):
        raise ValueError(f"kind must be 'file' or 'dir', got {kind!r}")
    path = Path(path)
    if kind == "file":
        if path.is_dir():
            raise FlutterlabError(f"{path} is a directory; give a file name")
        if path.exists() and not force:
            raise OutputExistsError(path)
        folder = path.parent
        if not folder.exists():
            raise FlutterlabError(f"cannot write {path}: directory {folder} does not exist")
    else:
        if path.exists() and not path.is_dir():
            raise FlutterlabError(f"{path} is a file, not a directory")
        folder = path
        while not folder.exists():  # the nearest existing parent must take the new folder
            folder = folder.parent
    if not folder.is_dir():
        raise FlutterlabError(f"cannot write {path}: {folder} is not a directory")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise FlutterlabError(f"cannot write {path}: no write permission in {folder}")
    return path


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write(path: str | os.PathLike, writer: Callable[[str], None], *,
                 force: bool = False) -> Path:
    """Call ``writer(tmp_path)`` and move the result onto ``path`` atomically.

    The path is checked first (:func:`check_output_path`).  The file gets the permissions of
    a file the user creates (``0o666`` less the umask), or keeps those of the file it replaces
    (``mkstemp`` alone would leave it ``0o600``).
    """
    path = check_output_path(path, force)
    mode = (path.stat().st_mode & 0o7777) if path.exists() else (0o666 & ~_umask())
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        writer(tmp)
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def check_plot_files(folder: str | os.PathLike, patterns, force: bool = False) -> Path:
    """Refuse a plot folder before any work: it must be writable (:func:`check_output_path`,
    ``kind="dir"``) and, unless ``force``, hold no file the command would write (``patterns``:
    its file names or glob patterns, e.g. ``"vg_*.png"`` where the names depend on the run).

    Raises
    ------
    OutputExistsError
        The first existing file (sorted) a pattern matches, ``force`` being False.
    """
    folder = check_output_path(folder, kind="dir")
    if not force and folder.is_dir():
        existing = sorted(p for pat in patterns for p in folder.glob(pat) if p.is_file())
        if existing:
            raise OutputExistsError(existing[0])
    return folder


def save_png(fig, path: str | os.PathLike, *, force: bool = True, **savefig) -> Path:
    """``fig.savefig`` as PNG (120 dpi unless given), written atomically
    (:func:`atomic_write`), the folder created if missing.  ``force`` (default True: the caller
    named the file, as with ``savefig``; the commands check their plot files before any work,
    :func:`check_plot_files`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    savefig = {"dpi": 120, **savefig, "format": "png"}
    return atomic_write(path, lambda tmp: fig.savefig(tmp, **savefig), force=force)


#: the arrays of :class:`~flutterlab.fem.Modes` stored in (and rebuilt from) the /modes group
_MODE_ARRAYS = ("eigenvalues", "phi_g", "generalized_mass", "generalized_stiffness",
                "all_eigenvalues", "dof_point", "dof_comp", "grid_ids", "grid_xyz", "grid_T")


def _write_modes(f, modes):
    """The /modes group of an open HDF5 file: the arrays :func:`load_modes` reads back."""
    g = f.create_group("modes")
    for name in _MODE_ARRAYS:
        g.create_dataset(name, data=np.asarray(getattr(modes, name)))
    g.attrs["norm"] = modes.norm
    return g


@contextmanager
def _read_group(path: str | os.PathLike, name: str, what: str):
    """Open results file ``path`` and yield its group ``name``; a missing file or group is an
    error (``what``: what the group holds, for the message)."""
    import h5py

    path = Path(path)
    if not path.is_file():
        raise FlutterlabError(f"result file not found: {path}")
    with h5py.File(path, "r") as f:
        if name not in f:
            raise FlutterlabError(f"{path} holds no {what}")
        yield f[name]


def save_modes(path: str | os.PathLike, modes, *, force: bool = False) -> Path:
    """Save :class:`~flutterlab.fem.Modes` (frequencies and shapes on every grid, basic frame)."""
    import h5py

    def write(tmp):
        with h5py.File(tmp, "w") as f:
            f.attrs["flutterlab_format"] = FORMAT_VERSION
            g = _write_modes(f, modes)
            g.create_dataset("freq_hz", data=modes.freq_hz)
            g.create_dataset("shapes_basic", data=modes.shapes_basic())
            g.attrs["units"] = modes.units
            if modes.mass is not None:
                mg = g.create_group("mass")
                mg.create_dataset("M0", data=modes.mass.M0)
                mg.create_dataset("cg", data=modes.mass.cg)
                mg.create_dataset("inertia_cg", data=modes.mass.inertia_cg)
                mg.attrs["reference_point"] = modes.mass.reference_point

    return atomic_write(path, write, force=force)


def load_modes(path: str | os.PathLike):
    """Load modes saved by :func:`save_modes`."""
    from flutterlab.fem.modes import Modes

    with _read_group(path, "modes", "modes") as g:
        return Modes(**{name: g[name][()] for name in _MODE_ARRAYS},
                     norm=str(g.attrs.get("norm", "MASS")), units=str(g.attrs.get("units", "")))


def save_gaf(path: str | os.PathLike, gaf, *, modes=None, force: bool = False) -> Path:
    """Save a Qhh(M, k) table (and Qhc, and optionally the modes) to an HDF5 results file."""
    import h5py

    def write(tmp):
        with h5py.File(tmp, "w") as f:
            f.attrs["flutterlab_format"] = FORMAT_VERSION
            g = f.create_group("gaf")
            g.create_dataset("machs", data=gaf.machs)
            g.create_dataset("kfreqs", data=gaf.kfreqs)
            g.create_dataset("Qhh", data=gaf.Qhh)
            if gaf.Qhc is not None:
                g.create_dataset("Qhc", data=gaf.Qhc)
                g.attrs["labels"] = list(gaf.labels)
            if modes is not None:
                _write_modes(f, modes)

    return atomic_write(path, write, force=force)


def load_gaf(path: str | os.PathLike):
    """Load a table saved by :func:`save_gaf`."""
    from flutterlab.flutter.interp import GAFTable

    with _read_group(path, "gaf", "generalized aerodynamic forces") as g:
        qhc = g["Qhc"][()] if "Qhc" in g else None
        labels = tuple(str(x) for x in g.attrs.get("labels", []))
        return GAFTable(g["machs"][()], g["kfreqs"][()], g["Qhh"][()], qhc, labels)
