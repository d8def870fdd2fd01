"""cosize._fitted (issue 24): a spring fit is made once per content, its coefficients those of the fit itself."""

from __future__ import annotations

import numpy as np
import pytest

from exo_opt.actuators import cosize
from exo_opt.errors import ExoOptError
from exo_opt.springs.parallel import fit_coefficients, fit_peak_coefficients


def _samples(rng, n=60):
    t = np.linspace(0.0, 1.0, n)
    q = np.sin(2 * t) + 0.3
    return [(t, q, 2.0 * np.sin(q) + 0.1 * rng.normal(size=n))]


@pytest.mark.parametrize("fit", [fit_coefficients, fit_peak_coefficients])
def test_a_fit_is_made_once_per_content_with_the_fits_own_bits(fit, monkeypatch):
    monkeypatch.setattr(cosize, "_FITTED", {})
    rng = np.random.default_rng(1)
    samples = _samples(rng)
    calls = []

    def counted(*a):
        calls.append(a)
        return fit(*a)

    lo, hi = (-3.0, -3.0), (3.0, 3.0)
    first = cosize._fitted(counted, "zfl", samples, lo, hi)
    assert first.tobytes() == np.asarray(fit("zfl", samples, lo, hi)).tobytes()
    copy = [tuple(np.array(x) for x in s) for s in samples]  # the same numbers in other arrays: kept
    assert cosize._fitted(counted, "zfl", copy, lo, hi) is first and len(calls) == 1
    assert not first.flags.writeable
    other = [(t, q, tau + 1e-12) for t, q, tau in samples]  # one ulp-scale change of the torque: fitted again
    cosize._fitted(counted, "zfl", other, lo, hi)
    cosize._fitted(counted, "zfl", samples, (-2.0, -3.0), hi)  # other bounds: fitted again
    cosize._fitted(counted, "torsion", samples, lo, hi)  # other kind: fitted again
    assert len(calls) == 4


def test_a_refused_fit_is_not_kept(monkeypatch):
    monkeypatch.setattr(cosize, "_FITTED", {})
    calls = []

    def refusing(*a):
        calls.append(a)
        raise ExoOptError("peak fit of a zfl spring: infeasible")

    samples = _samples(np.random.default_rng(2))
    for _ in range(2):
        with pytest.raises(ExoOptError):
            cosize._fitted(refusing, "zfl", samples, (-1.0, -1.0), (1.0, 1.0))
    assert len(calls) == 2 and not cosize._FITTED
