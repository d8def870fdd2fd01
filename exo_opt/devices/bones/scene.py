"""The bones study's 3-D playback scene: the Sect. 5.6 drop with the Diamond Structure's rods and cylinders.

The two rods run from TEC / BEC on the upper arm through the grounded yokes YT / YB to TTV / BTV,
and the four Diamond cylinders from TTV / BTV to their grounded bases (eqs. (4.3)-(4.5)): no body
of the plant carries TTV or BTV, so they are tracks from exo_opt.devices.bones.kinematics.points at
every sample. The elbow cylinder joins CEB on the upper arm to CER on the forearm (a line marker,
model.elbow_cylinder_points). World frame = {F0} (bones.sdf). Radii: the cylinders' 1.5 in bore and
7/16 in rod (assumption 6), halved.
"""

from __future__ import annotations

import numpy as np

ABOUT = ("the Sect. 5.6 drop (pitch 45 -> -45 deg, elbow flexed 40 deg, 2 s cosine timing): the rods (thin) slide "
         "through the grounded yokes, the four Diamond cylinders and the elbow cylinder (green, drawn at their bore) "
         "follow from eqs. (4.3)-(4.11).")
CYLINDERS = (("TTV", "ctl0"), ("TTV", "ctr0"), ("BTV", "cbl0"), ("BTV", "cbr0"))  # eq. (4.5) order, cylinders 1-4


def mechanism_tracks(q: np.ndarray, geom=None):
    """TrackMarkers of the two rods and the four Diamond cylinders over joint positions q (N, 4), {F0} m."""
    from ...playback import TrackMarker
    from . import kinematics as kin
    from .model import BORE_M, DEFAULT_GEOMETRY, ROD_M

    geom = geom or DEFAULT_GEOMETRY
    pts = [kin.points(qk, geom) for qk in np.asarray(q, float)]
    tracks = [TrackMarker(f"rod_{a}", np.array([p[a] for p in pts]), np.array([p[b] for p in pts]), ROD_M / 2)
              for a, b in (("TEC", "TTV"), ("BEC", "BTV"))]
    for i, (end, base) in enumerate(CYLINDERS, start=1):
        fixed = np.tile(geom.frame_point(base), (len(pts), 1))
        tracks.append(TrackMarker(f"cylinder_{i}", fixed, np.array([p[end] for p in pts]), BORE_M / 2))
    return tuple(tracks)


def markers(geom=None):
    """The elbow cylinder as a line between its pins on the exoskeleton upper arm and forearm."""
    from ...playback import LineMarker
    from .model import BORE_M, DEFAULT_GEOMETRY, elbow_cylinder_points

    ceb, cer = elbow_cylinder_points(geom or DEFAULT_GEOMETRY)
    return (LineMarker("cylinder_5_elbow", "exo_upper_arm", tuple(ceb), "exo_forearm", tuple(cer), BORE_M / 2),)


def page() -> str:
    """The playback HTML (a string) of the drop."""
    from ...playback import design_clip, design_playback_html
    from .model import JOINT_NAMES, design

    d = design()
    def tracks(joints, q):  # the plant's joint order -> theta = [yaw, pitch, roll, elbow]
        return mechanism_tracks(q[:, [joints.index(j) for j in JOINT_NAMES]])

    clip = design_clip(d, d.motion("drop"), tracks=tracks)
    return design_playback_html(d, [clip], title="BONES: the Sect. 5.6 drop", markers=markers())
