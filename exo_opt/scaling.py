"""Subjects of another body mass and height, mapped onto a design's model in the Context.

A design's [subject] table (exo_opt.design.SubjectScaling) names the human segment bodies, the
exoskeleton bodies that follow the segment lengths (telescopic links) and the joints whose frame
offsets are segment lengths. A subject of body mass M and height H scales, uniformly against the
design's reference subject (s_m = M / M_ref, s_L = H / H_ref):

- segments: mass x s_m, centre of mass x s_L, central inertia x s_m s_L^2;
- telescopic bodies: mass kept, centre of mass x s_L, central inertia x s_L^2;
- length joints: the translations of both joint frames x s_L.

Everything is set in the Context from the model's default parameters (so repeated calls do not
compound); nothing is re-parsed. A uniform scaling, not a regression: Winter's segment fractions
make it exact for segment mass and length proportions (Winter 2009, Table 4.1).

`set_person` maps a named percentile person (exo_opt.anthropometry.PEOPLE: stature and body
mass of the 5th / 50th / 95th percentile, female and male) the same way. Models without a design
file map subjects through their own Context setters (the ntu4 spring model takes an
anthropometry.Subject, e.g. `arm_subject(person)` with Clauser's segment masses).
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ExoOptError

BODY_MASS_RANGE_KG = (20.0, 250.0)  # adult range; outside it a uniform scaling is not credible
HEIGHT_RANGE_M = (1.0, 2.3)


def check_subject(body_mass_kg: float, height_m: float) -> None:
    """Refuse a non-physical subject (booleans, non-numbers, NaN, outside the adult ranges above)."""
    if (type(body_mass_kg) is float and type(height_m) is float  # the common case, decided at once (a population
            and BODY_MASS_RANGE_KG[0] <= body_mass_kg <= BODY_MASS_RANGE_KG[1]  # sweep checks every subject; NaN
            and HEIGHT_RANGE_M[0] <= height_m <= HEIGHT_RANGE_M[1]):  # fails these comparisons)
        return
    for value, (lo, hi), what, unit in ((body_mass_kg, BODY_MASS_RANGE_KG, "body mass", "kg"),
                                        (height_m, HEIGHT_RANGE_M, "height", "m")):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
                or not (math.isfinite(float(value)) and lo <= float(value) <= hi):
            raise ExoOptError(f"{what} {value!r} {unit} is outside {lo:g}-{hi:g} {unit}; give the subject's "
                              f"{what} in {unit}")


def set_subject(design, plant, context, body_mass_kg: float, height_m: float) -> None:
    """Scale the design's human segments (and telescopic links, length joints) to a subject, in `context`."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.tree import RotationalInertia, SpatialInertia

    s = design.subject
    if s is None:
        raise ExoOptError(f"design {design.name} has no [subject] table, so subjects of other sizes cannot be "
                          "mapped onto it; add [subject] (reference_body_mass_kg, reference_height_m, segments)")
    check_subject(body_mass_kg, height_m)
    s_m, s_L = body_mass_kg / s.reference_body_mass_kg, height_m / s.reference_height_m
    for names, mass_scale in ((s.segments, s_m), (s.telescopic, 1.0)):
        for name in names:
            if not plant.HasBodyNamed(name):  # e.g. the exoskeleton links in the arm-only model
                continue
            body = plant.GetBodyByName(name)
            M = body.default_spatial_inertia()
            I = M.Shift(M.get_com()).CalcRotationalInertia().CopyToFullMatrix3() * (mass_scale * s_L**2)
            body.SetSpatialInertiaInBodyFrame(context, SpatialInertia.MakeFromCentralInertia(
                M.get_mass() * mass_scale, M.get_com() * s_L,
                RotationalInertia(I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])))
    for name in s.length_joints:
        if not plant.HasJointNamed(name):
            continue
        joint = plant.GetJointByName(name)
        for frame in (joint.frame_on_parent(), joint.frame_on_child()):
            if hasattr(frame, "SetPoseInParentFrame"):  # a fixed offset frame (a body frame has no offset)
                X = frame.GetFixedPoseInBodyFrame()
                frame.SetPoseInParentFrame(context, RigidTransform(X.rotation(), X.translation() * s_L))


def set_person(design, plant, context, person) -> None:
    """Scale the design's human segments to a percentile person (anthropometry.Person: stature, body mass)."""
    set_subject(design, plant, context, person.body_mass_kg, person.stature_m)
