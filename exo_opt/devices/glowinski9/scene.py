"""The glowinski9 study's 3-D playback scene: variants 1-3 of Sect. 3 (Fig. 9-11) on the arm with the exoskeleton."""

from __future__ import annotations

MOTIONS = ("variant1", "variant2", "variant3")
ABOUT = ("variants 1, 2 and 3 of Sect. 3 (Fig. 9-11) in turn on the arm with the exoskeleton, 2 s each with the "
         "cosine timing of eq. (15): the human segments translucent, the exoskeleton rods inside them, the drives "
         "z2-z8 red on their axes (sizes from Table 4, see exo_opt/devices/glowinski9/model.py part_visuals).")


def page() -> str:
    """The playback HTML (a string) of the three variants, with the exoskeleton."""
    from ...playback import design_clip, design_playback_html
    from .model import design

    d = design()
    clips = [design_clip(d, d.motion(name)) for name in MOTIONS]
    return design_playback_html(d, clips, exo=True, title="glowinski9 with the exoskeleton (Sect. 3)")
