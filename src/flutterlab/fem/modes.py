"""Normal modes (SOL 103): the a-set eigenproblem Kaa phi = lambda Maa phi, and its result."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from flutterlab.errors import ModelError, SolverError
from flutterlab.fem.assembly import GMatrices, assemble
from flutterlab.fem.constraints import Reduction, reduce
from flutterlab.fem.dofs import rigid_body_matrix
from flutterlab.fem.mass_properties import MassProperties, mass_properties
from flutterlab.model import Model

DENSE_LIMIT = 200  # a-set size up to which the dense symmetric solver is used
DENSE_ALL_LIMIT = 2000  # ... and up to which it is used when every root is wanted (EIGR GIV/HOU)


@dataclass
class EigenInfo:
    """How the eigenproblem was solved, and how well."""

    method: str  # "dense" or "shift-invert Lanczos (ARPACK)"
    n_aset: int
    n_gset: int
    shift: float
    residuals: np.ndarray  # ||K phi - lambda M phi|| / ||K phi|| (scaled) per mode
    n_rigid: int
    converged: bool
    autospc: list[tuple[int, int]] = field(default_factory=list)
    guyan: bool = False
    notes: list[str] = field(default_factory=list)


@dataclass
class Modes:
    """Normal modes on the g-set.

    Attributes
    ----------
    eigenvalues : (n,) lambda = omega^2 [rad^2/s^2] of the modes with vectors
    phi_g : (ng, n) mass-normalized shapes on the g-set (each grid's CD frame; see
        :meth:`shapes_basic`)
    generalized_mass, generalized_stiffness : (n,) with the deck's normalization (NORM=MASS:
        1 and lambda; NORM=MAX: max |phi_a| = 1), as the f06 table prints them
    all_eigenvalues : every eigenvalue the solver computed (the f06 table lists them all for
        dense methods; vectors exist only for the first n)
    dof_point, dof_comp : the g-set map (point id, component 1-6 or 0 for scalar points)
    grid_ids, grid_xyz, grid_T : grids, basic positions and CD frames (columns in basic)
    residual : (n,) bool, optional: True for residual vectors appended to the eigenvectors
        (NASTRAN RESVEC, :func:`flutterlab.fem.resvec.residual_vectors`); None: eigenvectors only
    """

    eigenvalues: np.ndarray
    phi_g: np.ndarray
    generalized_mass: np.ndarray
    generalized_stiffness: np.ndarray
    all_eigenvalues: np.ndarray
    dof_point: np.ndarray
    dof_comp: np.ndarray
    grid_ids: np.ndarray
    grid_xyz: np.ndarray
    grid_T: np.ndarray
    norm: str = "MASS"
    info: EigenInfo | None = None
    mass: MassProperties | None = None
    units: str = ""
    residual: np.ndarray | None = None

    @property
    def n(self) -> int:
        return int(self.eigenvalues.size)

    @property
    def omega(self) -> np.ndarray:
        return np.sqrt(np.abs(self.eigenvalues)) * np.sign(self.eigenvalues)

    @property
    def freq_hz(self) -> np.ndarray:
        return self.omega / (2 * np.pi)

    @property
    def Mhh(self) -> np.ndarray:
        """Modal mass matrix (identity: shapes are mass-normalized)."""
        return np.eye(self.n)

    @property
    def Khh(self) -> np.ndarray:
        return np.diag(self.eigenvalues)

    def shapes_basic(self) -> np.ndarray:
        """(n_grid, 6, n_modes) grid translations and rotations in the basic frame."""
        pos = np.searchsorted(self.dof_point, self.grid_ids)  # first DOF of each grid
        idx = pos[:, None] + np.arange(6)
        u = self.phi_g[idx]  # (ng, 6, n)
        out = np.empty_like(u)
        out[:, :3] = np.einsum("gij,gjm->gim", self.grid_T, u[:, :3])
        out[:, 3:] = np.einsum("gij,gjm->gim", self.grid_T, u[:, 3:])
        return out

    def select(self, n: int) -> Modes:
        """The first ``n`` modes (NASTRAN PARAM LMODES)."""
        if n > self.n:
            raise ModelError(f"{n} modes requested but only {self.n} were computed",
                             card="EIGR", field="ND")
        import dataclasses
        return dataclasses.replace(self, eigenvalues=self.eigenvalues[:n], phi_g=self.phi_g[:, :n],
                                   generalized_mass=self.generalized_mass[:n],
                                   generalized_stiffness=self.generalized_stiffness[:n],
                                   residual=None if self.residual is None else self.residual[:n])

    def table(self) -> list[dict]:
        return [{"mode": i + 1, "eigenvalue": float(lam), "radians": float(w),
                 "freq_hz": float(f), "generalized_mass": float(gm),
                 "generalized_stiffness": float(gk)}
                for i, (lam, w, f, gm, gk) in enumerate(zip(
                    self.eigenvalues, self.omega, self.freq_hz, self.generalized_mass,
                    self.generalized_stiffness, strict=True))]


def _sym(A):
    return (0.5 * (A + A.T)).tocsc() if sp.issparse(A) else 0.5 * (A + A.T)


def _shift(Kaa, Maa) -> float:
    dk = np.abs(Kaa.diagonal())
    dm = np.abs(Maa.diagonal())
    if not np.any(dm > 0):
        raise ModelError("the model has no mass on its free DOFs (massless model): normal modes "
                         "need MAT1 RHO, NSM, CONM2 or CMASS", card="MASS")
    ratio = np.median(dk[dm > 0] / dm[dm > 0]) if np.any(dk[dm > 0] > 0) else 1.0
    return max(1e-6 * ratio, 1e-12)


def _dense_pencil(K: np.ndarray, M: np.ndarray, s: float):
    """Finite eigenpairs of the dense pencil (K, M) from LAPACK ``dsygvd`` on (M, K + sM),
    lambda = 1/mu - s; the shift is raised while K + sM is numerically indefinite."""
    for _attempt in range(4):
        try:
            mu, V = sla.eigh(M, K + s * M)
            break
        except np.linalg.LinAlgError as exc:
            err = exc
            s *= 1e3
    else:
        raise SolverError(f"K + sM is not positive definite ({err}): the model has a "
                          "mechanism without mass, or negative stiffness")
    mu, V = mu[::-1], V[:, ::-1]
    finite = mu > 1e-13 * mu[0]
    return 1.0 / mu[finite] - s, V[:, finite], s


def _condensed(K, M, s: float, dense_limit: int, why):
    """Eigenpairs with the massless DOFs o condensed out exactly (their inertia is zero, so
    phi_o = -Koo^-1 Kom phi_m; Guyan 1965, AIAA J. 3, exact in this case) and the dense pencil
    solved on the DOFs m with mass."""
    m = np.flatnonzero(np.abs(M.diagonal()) > 0)
    o = np.setdiff1d(np.arange(K.shape[0]), m)
    if m.size > dense_limit:
        raise SolverError(f"ARPACK failed ({why}) and the {m.size} DOFs with mass are too many "
                          "for the dense solver") from None
    K, M = sp.csc_matrix(K), sp.csc_matrix(M)
    Kmm, Kmo, Koo = K[m][:, m], K[m][:, o], K[o][:, o]
    try:
        T = -spla.splu(Koo.tocsc()).solve(Kmo.T.toarray()) if o.size else np.zeros((0, m.size))
    except RuntimeError as exc:
        raise SolverError(f"the massless DOFs are singular ({exc}): a mechanism without "
                          "mass") from None
    Kr = Kmm.toarray() + Kmo.toarray() @ T
    lam, Vm, s = _dense_pencil(_sym(Kr), _sym(M[m][:, m].toarray()), s)
    V = np.zeros((K.shape[0], Vm.shape[1]))
    V[m], V[o] = Vm, T @ Vm
    return lam, V, s


def eigensolve(Kaa, Maa, nmodes: int | None, *, fmin: float | None = None,
               fmax: float | None = None, dense_limit: int = DENSE_LIMIT):
    """Lowest eigenpairs of Kaa phi = lambda Maa phi (K symmetric positive semi-definite,
    M symmetric positive semi-definite: massless DOFs give infinite roots and are dropped).

    Dense: LAPACK ``dsygvd`` on the shifted pencil (M, K + sM), lambda = 1/mu - s, which
    tolerates singular M and rigid-body modes.  Sparse: ARPACK Lanczos in shift-invert mode
    about -s (scipy.sparse.linalg.eigsh; Ericsson & Ruhe 1980, Math. Comp. 35).  Eigenvalues
    are finally taken as Rayleigh quotients phi^T K phi / phi^T M phi, accurate to the square of
    the vector error.

    Returns (eigenvalues in range with vectors, vectors (n_a, k), all computed eigenvalues,
    shift, method).
    """
    n = Kaa.shape[0]
    s = _shift(Kaa, Maa)
    lam_lo = -np.inf if fmin is None else (2 * np.pi * fmin) ** 2 * np.sign(fmin)
    lam_hi = np.inf if fmax is None else (2 * np.pi * fmax) ** 2
    if n <= dense_limit:
        K = Kaa.toarray() if sp.issparse(Kaa) else np.asarray(Kaa)
        M = Maa.toarray() if sp.issparse(Maa) else np.asarray(Maa)
        K, M = _sym(K), _sym(M)
        lam, V, s = _dense_pencil(K, M, s)
        method = "dense (LAPACK generalized symmetric, shifted pencil)"
        all_lam = lam.copy()
    else:
        K, M = _sym(Kaa), _sym(Maa)
        A = (K + s * M).tocsc()
        try:
            lu = spla.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                           options={"SymmetricMode": True})
        except RuntimeError as exc:
            raise SolverError(f"K + sM is singular ({exc}): a mechanism without mass") from None
        OPinv = spla.LinearOperator(A.shape, matvec=lu.solve, dtype=float)
        want = nmodes if nmodes else 20
        want = min(want, n - 2)
        while True:
            ncv = min(n - 1, max(2 * want + 1, want + 20))
            # a fixed start vector: ARPACK's default is random, which made the last digits of
            # the modes depend on what ran before in the process
            v0 = np.cos(np.arange(n) * 0.7071067811865476) + 1.5
            try:
                mu, V = spla.eigsh(K, k=want, M=M, sigma=-s, which="LM", OPinv=OPinv,
                                   ncv=ncv, tol=1e-12, maxiter=max(1000, 20 * n), v0=v0)
            except spla.ArpackError as exc:
                # ARPACK cannot build a Krylov space longer than the rank of M (a mass on a
                # few DOFs only): solve exactly on the DOFs with mass instead
                lam, V, s = _condensed(K, M, s, dense_limit, exc)
                method = ("dense on the DOFs with mass (massless DOFs condensed exactly; "
                          "ARPACK failed on the singular mass)")
                break
            order = np.argsort(mu)
            lam, V = mu[order], V[:, order]
            method = "shift-invert Lanczos (ARPACK eigsh, SuperLU)"
            if nmodes or lam[-1] > lam_hi or want >= n - 2:
                break
            want = min(2 * want, n - 2)
        all_lam = lam.copy()
    # Rayleigh quotients and mass normalization
    KV = K @ V
    MV = M @ V
    gm = np.einsum("ij,ij->j", V, MV)
    gk = np.einsum("ij,ij->j", V, KV)
    lam = gk / gm
    V = V / np.sqrt(gm)
    sel = (lam >= lam_lo - 1e-9 * abs(s)) & (lam <= lam_hi)
    lam, V = lam[sel], V[:, sel]
    if nmodes is not None:
        lam, V = lam[:nmodes], V[:, :nmodes]
    return lam, V, all_lam, s, method


def solve_modes(model: Model, nmodes: int | None = None, *, subcase: int | None = None,
                method_id: int | None = None, gm: GMatrices | None = None,
                red: Reduction | None = None, strict: bool = False) -> Modes:
    """Normal modes of ``model`` as its deck asks (case-control METHOD -> EIGRL/EIGR).

    Parameters
    ----------
    nmodes : int, optional
        Number of modes (overrides ND of the EIGRL/EIGR card).
    subcase : int, optional
        Subcase whose METHOD/SPC/MPC selections are used (default: the first).
    strict : bool
        Refuse ``nmodes`` above the size of the a-set (before the eigen solution); otherwise
        the a-set's modes are returned, with a note in ``info.notes``.

    Raises
    ------
    ModelError
        ``nmodes`` below 1, or (``strict``) above the a-set size.
    """
    if nmodes is not None and int(nmodes) < 1:
        raise ModelError(f"the number of modes must be at least 1, got {nmodes}")
    try:
        return _solve_modes(model, nmodes, subcase, method_id, gm, red, strict)
    except ModelError as exc:
        if exc.source or model.locate is None or exc.card is None:
            raise
        src = model.locate(exc.card, exc.id)
        if not src:
            raise
        raise type(exc)(exc.message, card=exc.card, id=exc.id, field=exc.field,
                        source=src) from exc


def _solve_modes(model, nmodes, subcase, method_id, gm, red, strict=False):
    sc = model.subcase(subcase)
    mid = method_id if method_id is not None else sc.method
    card = None
    if mid is not None:
        card = model.methods.get(mid)
        if card is None:
            raise ModelError(f"METHOD {mid} selected in case control has no EIGRL/EIGR card",
                             card="EIGRL", id=mid)
    fmin = fmax = None
    nd = nmodes
    norm = "MASS"
    if card is not None:
        fmin = card.v1
        fmax = card.v2
        if nd is None:
            nd = card.nd
        norm = card.norm or "MASS"
        dense_method = card.card.split()[-1] in ("GIV", "MGIV", "HOU", "MHOU", "AHOU")
        if dense_method and card.nd:
            fmin = fmax = None  # ND governs for the tridiagonal methods (QRG EIGR)
    if nd is None and fmax is None and card is None:
        nd = 10
    gm = gm if gm is not None else assemble(model)
    red = red if red is not None else reduce(model, gm, subcase=sc)
    T = red.T
    Kaa = (T.T @ gm.Kgg @ T).tocsr()
    Maa = (T.T @ gm.Mgg @ T).tocsr()
    if T.shape[1] == 0:
        raise ModelError("every DOF is constrained: the a-set is empty", card="SPC")
    n_a = T.shape[1]
    if strict and nmodes is not None and nmodes > n_a:
        raise ModelError(f"{nmodes} modes were asked for but the a-set has only {n_a} DOFs, so "
                         f"there are at most {n_a} modes")
    want_all = card is not None and card.card.split()[-1] in ("GIV", "MGIV", "HOU", "MHOU",
                                                                "AHOU")
    limit = DENSE_ALL_LIMIT if want_all or (nd is not None and nd > n_a // 2) else DENSE_LIMIT
    lam, Va, all_lam, s, method = eigensolve(Kaa, Maa, nd, fmin=fmin, fmax=fmax,
                                             dense_limit=limit)
    phi_g = np.asarray(T @ Va)

    # quality: residuals and rigid-body / mechanism check
    R = Kaa @ Va - (Maa @ Va) * lam
    knorm = spla.norm(Kaa, 1) if sp.issparse(Kaa) else np.linalg.norm(Kaa, 1)
    mnorm = spla.norm(Maa, 1) if sp.issparse(Maa) else np.linalg.norm(Maa, 1)
    scale = (knorm + np.abs(lam) * mnorm) * np.linalg.norm(Va, axis=0)
    resid = np.linalg.norm(R, axis=0) / np.where(scale > 0, scale, 1.0)
    # zero roots: |lambda| below 1e-6 of the shift (1e-12 of the median DOF stiffness/mass
    # ratio): round-off of a rigid-body root is ~eps * lambda_max, far below the lowest elastic
    # root of any mesh a 64-bit solve can resolve
    zero = np.abs(lam) < 1e-6 * abs(s)
    notes = []
    if nmodes is not None and nmodes > n_a:
        notes.append(f"{nmodes} modes asked for, the a-set has only {n_a} DOFs: {lam.size} modes")
    n_rigid = int(zero.sum())
    if n_rigid:
        # a zero root is a rigid-body mode when it is a rigid motion on the DOFs the
        # constraints leave (all but the s-set): a DOF held by SPC / PS / AUTOSPC without
        # stiffness of its own (a solid's grid rotations on PS 456) stays 0 in a rigid mode
        free = np.setdiff1d(np.arange(gm.dofmap.ndof), red.s_dofs)
        D = rigid_body_matrix(gm.dofmap, gm.geom, np.zeros(3))[free]
        for j in np.flatnonzero(zero):
            u = phi_g[free, j]
            coef, *_ = np.linalg.lstsq(D, u, rcond=None)
            err = np.linalg.norm(D @ coef - u) / max(np.linalg.norm(u), 1e-300)
            if err > 1e-3:
                d = int(free[np.argmax(np.abs(u - D @ coef))])
                pid, comp = int(gm.dofmap.dof_point[d]), int(gm.dofmap.dof_comp[d])
                raise ModelError(
                    f"mechanism: mode {j + 1} has zero stiffness but is not a rigid-body motion "
                    f"(largest non-rigid motion at point {pid} component {comp}); constrain it "
                    "or connect it", card="GRID", id=pid)
        if n_rigid > 6:
            raise ModelError(f"{n_rigid} zero-frequency modes: more than 6 rigid-body modes "
                             "means a disconnected part or a mechanism", card="GRID")
        notes.append(f"{n_rigid} rigid-body mode(s)")
    if red.autospc:
        notes.append(f"AUTOSPC constrained {len(red.autospc)} DOF(s)")
    converged = bool(np.all(resid < 1e-6))

    # deck normalization for the printed generalized mass/stiffness (QRG EIGRL NORM)
    if norm.upper().startswith("MAX"):
        amax = np.max(np.abs(Va), axis=0)
        amax = np.where(amax > 0, amax, 1.0)
        gmass = 1.0 / amax**2
    else:
        gmass = np.ones(lam.size)
    gstiff = gmass * lam
    mp = mass_properties(gm.Mgg, gm.dofmap, gm.geom, grdpnt=model.param("GRDPNT"),
                         wtmass=gm.wtmass)
    info = EigenInfo(method, T.shape[1], gm.dofmap.ndof, s, resid, n_rigid, converged,
                     red.autospc, red.guyan, notes)
    return Modes(lam, phi_g, gmass, gstiff, all_lam, gm.dofmap.dof_point, gm.dofmap.dof_comp,
                 gm.geom.ids, gm.geom.xyz, gm.geom.T, norm.upper(), info, mp)
