"""Report figures are legible: every panel has a y-axis label with its unit (exo_opt.plots.check_figures).

Every study's run() passes its figures through check_figures before writing them, so the study runs
of the suite (ntu in test_ntu_study, bones in test_bones_cli and test_studies_compare, cramer in
test_cramer_cli) fail on an unlabelled panel. glowinski's and lan's full studies take minutes; their
figure functions are opened here on computed results where that is cheap (glowinski: the three
variants, the timing laws, the population), and `exo-opt study all` checks the rest.
"""

import matplotlib.pyplot as plt
import numpy as np
import pytest

from exo_opt.plots import check_figures, unlabelled_panels


def test_the_check_finds_unlabelled_panels_and_colorbars():
    fig, axes = plt.subplots(1, 3)
    axes[0].set_ylabel("torque (N·m)")
    axes[1].set_title("no label")
    axes[2].axis("off")  # a text panel: exempt
    assert unlabelled_panels(fig) == ["no label"]
    cs = axes[0].contourf(np.random.default_rng(0).random((4, 4)))
    bar = fig.colorbar(cs, ax=axes[0])
    assert len(unlabelled_panels(fig)) == 2  # the colorbar has no label either
    bar.set_label("ratio (–)")
    with pytest.raises(ValueError, match="f: no label"):
        check_figures({"f": fig})
    plt.close(fig)
    fig, axes = plt.subplots(1, 3, sharey=True)
    axes[0].set_ylabel("servo angle (deg)")
    assert unlabelled_panels(fig) == []  # sharey: the row's one label serves every panel
    plt.close(fig)
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    ax.set_ylabel("y (mm)")
    assert unlabelled_panels(fig) == ["panel 1"]  # 3-D: the vertical axis is z
    ax.set_zlabel("z (mm)")
    assert unlabelled_panels(fig) == []
    plt.close(fig)


def test_glowinski_figures_label_every_panel():
    from exo_opt.devices.glowinski9 import model as dev
    from exo_opt.devices.glowinski9 import study

    design = dev.design()
    figs = {}
    for m in design.motions:
        arm, exo = (dev.torques_for_motion(m.name, exo=e, samples=study.SAMPLES) for e in (False, True))
        figs[m.name] = study.variant_figure(m, arm, exo, study._paths(exo.q))
    figs["timing"] = study.timing_figure(study.timing_cases())
    figs["population"] = study.population_figure(study.population())
    try:
        assert {k: unlabelled_panels(f) for k, f in figs.items() if unlabelled_panels(f)} == {}
        # overlapping torque curves (joints near 0 N·m) are told apart by line style, not colour alone
        styles = {line.get_linestyle() for line in figs["variant1"].axes[3].get_lines()}
        assert len(styles) >= 3
    finally:
        for f in figs.values():
            plt.close(f)


def test_every_study_checks_its_figures_before_writing():
    import inspect

    from exo_opt.device import resolve
    from exo_opt.studies import studies

    from exo_opt.studies.playback_section import write_with_playback

    assert "check_figures(" in inspect.getsource(write_with_playback)
    for name, ref in studies().items():
        source = inspect.getsource(resolve(ref))
        module = resolve(ref.partition(":")[0])
        if "write(compute()" in source and hasattr(module, "write"):  # run = write(compute()) (exo_opt.studies.runner)
            source = inspect.getsource(module.write)
        assert "check_figures(" in source or "write_with_playback(" in source, \
            f"study {name} writes figures without check_figures"
