r"""Is the reference document's rigid inertia tensor reachable with its own masses? (issue 17)

The document (``shared/spec/000_9bc9668ea5b11ab1.txt``, sec. 4.1.2) gives the rigid inertia
tensor of its FEM about the CG, Ixx 14.52, Iyy 61.90, Izz 73.09, Ixz -0.63 kg m^2, with the
aircraft symmetric about the xz plane (y_CG = 0).  For any mass distribution
(:math:`I_{xx} = \sum m (y^2 + z^2)`, :math:`I_{yy} = \sum m (x^2 + z^2)`,
:math:`I_{zz} = \sum m (x^2 + y^2)`, about the CG, local inertias included as distributed
mass; Goldstein, *Classical Mechanics*, 3rd ed., sec. 5.3)

.. math::  \sum m\,y^2 = (I_{xx} + I_{zz} - I_{yy}) / 2

so the tensor fixes the lateral second moment of the mass: 12.86 kg m^2
(:func:`document_lateral_moment`).  :func:`lateral_moment_bound` bounds the lateral moment a
model can have with the document's component masses: every component outside the fuselage
(wings, ailerons, pods, tail: table 4.4's half-wing 1.33 kg, the 0.7 kg pod, flutterlab's tail
estimates) counted by its roll inertia about the x axis (which is :math:`\ge \sum m y^2` of it),
and all the remaining mass (the fuselage, 55 kg) put as far out as the fuselage reaches, the wing
root station :math:`|y| = 0.29` m (table 3.2: the wing frames start at the wing-fuselage
intersection).  When that bound stays below 12.86 kg m^2, no mass distribution with the
document's masses and planform has the document's Ixx and Izz; the nominal X-DIA therefore does
not match them (``XdiaParams.match_inertia`` forces them with a lumped roll inertia that no
body of that width can hold).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flutterlab.model import Model

__all__ = ["LateralMomentBound", "document_lateral_moment", "lateral_moment_bound"]


@dataclass(frozen=True)
class LateralMomentBound:
    """``document``: sum m y^2 the sec. 4.1.2 tensor needs; ``components``: the roll inertia
    of the model's components outside the fuselage (their mass ``components_mass``);
    ``fuselage_mass`` at ``fuselage_half_width``; ``bound`` = ``components`` + ``fuselage_mass``
    ``fuselage_half_width``^2 (kg, m, kg m^2)."""

    document: float
    components: float
    components_mass: float
    fuselage_mass: float
    fuselage_half_width: float
    bound: float

    @property
    def reachable(self) -> bool:
        return self.bound >= self.document

    def to_dict(self) -> dict:
        return {"document_sum_m_y2": self.document, "components_roll_inertia": self.components,
                "components_mass": self.components_mass, "fuselage_mass": self.fuselage_mass,
                "fuselage_half_width": self.fuselage_half_width, "bound": self.bound,
                "reachable": self.reachable}


def document_lateral_moment(inertia_cg) -> float:
    """:math:`\\sum m y^2 = (I_{xx} + I_{zz} - I_{yy}) / 2` of an inertia tensor about the CG
    (y_CG = 0)."""
    J = np.asarray(inertia_cg, float)
    return 0.5 * float(J[0, 0] + J[2, 2] - J[1, 1])


def lateral_moment_bound(model: Model, inertia_cg, total_mass: float,
                         fuselage_half_width: float) -> LateralMomentBound:
    """The largest lateral second moment a model with the masses of ``model``'s components
    outside the fuselage can have (see the module docstring).

    Parameters
    ----------
    model : Model
        An X-DIA model (:func:`~flutterlab.examples.xdia.build_xdia`); its components are told
        apart by the builder's id scheme (:func:`~flutterlab.examples.xdia.gvt_pairing.
        component_of_point`).
    inertia_cg : (3, 3) the document's tensor about the CG.
    total_mass : the document's total mass (table 4.4).
    fuselage_half_width : how far from the plane of symmetry the fuselage's mass may lie.
    """
    import scipy.sparse as sp

    from flutterlab.examples.xdia.gvt_pairing import component_of_point
    from flutterlab.fem import assemble
    from flutterlab.fem.dofs import rigid_body_matrix

    gm = assemble(model)
    outside = np.array([component_of_point(p) not in ("fuselage", "other")
                        for p in gm.dofmap.dof_point], float)
    S = sp.diags(outside)
    D = rigid_body_matrix(gm.dofmap, gm.geom, np.zeros(3))
    M0 = D.T @ ((S @ gm.Mgg @ S) @ D) / gm.wtmass
    m_out, roll = float(M0[0, 0]), float(M0[3, 3])      # mass; roll inertia about the x axis
    m_fus = float(total_mass) - m_out
    bound = roll + m_fus * float(fuselage_half_width) ** 2
    return LateralMomentBound(document_lateral_moment(inertia_cg), roll, m_out, m_fus,
                              float(fuselage_half_width), bound)
