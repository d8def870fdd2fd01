"""The ntu4 study's 3-D playback scene: the four exercises on the exoskeleton with its springs K1-K3 drawn.

The springs are those `exo-opt springs ntu4 --subject male --payload 1` selects for the model's
subject and dumbbell (the design of the packaged SDF); each exercise uses its own attachment
lengths (the triceps extension the curl's, Sect. 3.2.3), so the springs are tracks whose ends the
plant's kinematics give at every sample (exo_opt.playback.TrackMarker).
"""

from __future__ import annotations

import numpy as np

ABOUT = ("the lateral raise, frontal raise, curl and triceps extension in turn (2 s each, the design's cosine "
         "timing), with the springs K1-K3 (green) at the attachment lengths `exo-opt springs ntu4 --subject male "
         "--payload 1` gives for each exercise; the 1 kg dumbbell they emulate is drawn at the palm (black).")
SPRING_RADIUS_M = 0.004  # drawing radius of the springs


def spring_tracks(plant, context, setup, q: np.ndarray):
    """TrackMarkers K1-K3: both ends of each spring (exo_opt.devices.ntu4.model.spring_points) in the world."""
    from ...playback import TrackMarker
    from .model import spring_points

    points = spring_points(setup)
    ends = np.zeros((len(points), 2, len(q), 3))
    mbp = plant.plant
    for k, qk in enumerate(q):
        mbp.SetPositions(context, qk)
        for i, (_, body_a, p_a, body_b, p_b) in enumerate(points):
            ends[i, 0, k] = mbp.EvalBodyPoseInWorld(context, mbp.GetBodyByName(body_a)).multiply(p_a)
            ends[i, 1, k] = mbp.EvalBodyPoseInWorld(context, mbp.GetBodyByName(body_b)).multiply(p_b)
    return tuple(TrackMarker(f"K{i + 1}", ends[i, 0], ends[i, 1], SPRING_RADIUS_M) for i in range(len(points)))


def page() -> str:
    """The playback HTML (a string) of the four exercises with their springs."""
    from ...anthropometry import SUBJECTS
    from ...playback import design_clip, design_playback_html
    from .model import EXERCISES, design, load, new_context
    from .spring_catalog import design_for

    d = design()
    springs, _ = design_for(SUBJECTS["male"], 1.0)
    plant = load()
    context = new_context(plant, SUBJECTS["male"], 1.0, exo=True)
    clips = [design_clip(d, d.motion(name), tracks=lambda joints, q, name=name:
                         spring_tracks(plant, context, springs.setup_for(name), q)) for name in EXERCISES]
    return design_playback_html(d, clips, title="ntu4: the four exercises with springs K1-K3")
