"""Mends from the independent review of stop 31's merge, each a refusal or a message that was wrong before."""

import os
import re
import subprocess
import sys

import numpy as np
import pytest

from exo_opt.errors import ExoOptError, InputError
from exo_opt.paths import REPO_ROOT
from exo_opt.quantities import Quantity


def test_a_whole_number_past_float_precision_is_not_given_wrong_digits():
    """'1e30' is refused as not written in digits, without the float's digits (1000000000000000019884624838656 is
    not what the user meant); below 2**53 the digits are exact and given."""
    q = Quantity("count", "int", lo=0, hi=500)
    with pytest.raises(InputError, match=r"'1e30' is not written as a whole number \(digits only\)"):
        q.parse("1e30")
    with pytest.raises(InputError, match=re.escape("(9007199254740992 in digits)")):
        q.parse("9007199254740992.0")


def test_a_population_axis_of_count_one_with_two_ends_is_refused():
    """START:STOP:1 kept START alone and dropped STOP silently; now refused (START:START:1 and a list still work)."""
    from exo_opt.sweeps.population import parse_values

    with pytest.raises(ExoOptError, match=r"--body-mass-kg: '20:250:1': COUNT 1 gives START alone"):
        parse_values("20:250:1", "--body-mass-kg")
    assert parse_values("70:70:1", "--body-mass-kg") == [70.0]
    assert parse_values("70", "--body-mass-kg") == [70.0]


def test_an_empty_random_table_is_a_missing_n_not_no_table():
    from test_sweep_config import plan

    with pytest.raises(ExoOptError, match=r"\[sweep.random\].n"):
        plan('[sweep]\ntask = "springs"\nmodel = "ntu4"\n[sweep.random]\n')


def test_the_png_encoder_refuses_what_is_not_a_non_empty_uint8_rgba_image():
    from exo_opt.report_writer import encode_png

    assert encode_png(np.zeros((1, 1, 4), np.uint8), 100)[:8] == b"\x89PNG\r\n\x1a\n"
    for bad in (np.zeros((0, 5, 4), np.uint8), np.zeros((5, 0, 4), np.uint8), np.full((2, 2, 4), 300.7),
                np.zeros((2, 2, 3), np.uint8)):
        with pytest.raises(ValueError, match="non-empty"):
            encode_png(bad, 100)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc only")
@pytest.mark.parametrize("env", [{"GLIBC_TUNABLES": "glibc.malloc.mmap_threshold=65536"},
                                 {"MALLOC_TRIM_THRESHOLD_": "1000000"}])
def test_the_users_own_malloc_settings_win(env):
    code = "from exo_opt.memory import keep_freed_memory, _MALLOC; print(keep_freed_memory(), _MALLOC['tuned'])"
    clean = {k: v for k, v in os.environ.items() if not k.startswith("MALLOC_") and k != "GLIBC_TUNABLES"}
    out = subprocess.run([sys.executable, "-c", code], env={**clean, **env, "PYTHONPATH": str(REPO_ROOT)},
                         capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"], out
