"""The short fuzz run of the binding (the long one is scripts/fuzz with
ONBEAT_FUZZ_PYTHON): a few hundred generated calls of every entry point, none of which
may panic (PanicException or the guard's "internal error") or take over a second."""

import pytest
from conftest import native_or_skip
from fuzz_binding import FUNCTIONS, run_in_process


@pytest.mark.parametrize("function", sorted(FUNCTIONS))
def test_entry_point_survives_generated_calls(function):
    nat = native_or_skip()
    findings, accepted = run_in_process(nat, function, seed=20261215, calls=300)
    assert not findings, f"{function}: {findings[:5]}"
    # Some calls must get through the argument checks, or the generator is broken.
    assert accepted > 0, f"{function}: no call was accepted"


@pytest.mark.parametrize("function", ["features", "rhythm"])
def test_an_analysis_rate_that_would_exhaust_memory_is_an_error(function):
    """The long fuzz run found `features(pos, input_fps=60, fps=1e9)` aborting the whole
    process on a 10^9-frame allocation (replay `features 36896`, `features 48373`)."""
    import numpy as np

    nat = native_or_skip()
    pos = np.zeros((61, 2, 3))
    pos[:, 1, 1] = 1.0
    with pytest.raises(ValueError, match=r"1000000000 fps.*more than the 2000000 allowed"):
        getattr(nat, function)(pos, input_fps=60.0, fps=1e9)


def test_an_iteration_budget_past_the_bound_is_refused_before_training():
    """The long fuzz run found `gpdm_fit(y, max_iterations=2**31, tolerance=5e-324)`
    training for minutes (replay `gpdm_fit 225236`): the budget is now refused by name;
    the bound itself trains (here stopped early by the default tolerance)."""
    import numpy as np

    nat = native_or_skip()
    t = np.linspace(0.0, 4.0 * np.pi, 24)
    y = np.stack([np.sin(t), np.cos(t), np.sin(2.0 * t)], axis=1)
    with pytest.raises(ValueError, match=r"max_iterations: 2147483648 is above 10000"):
        nat.gpdm_fit(y, max_iterations=2**31, tolerance=5e-324)
    fit = nat.gpdm_fit(y, latent_dim=2, max_iterations=10_000)
    assert 0 < fit["iterations"] < 10_000


@pytest.mark.parametrize("index", [9672, 18159, 47633, 95385])
def test_a_transfer_whose_output_would_exhaust_memory_is_an_error(index):
    """The long fuzz run (seed 1) found these transfers aborting the process: an output
    rate of 10^9 fps over a length known only in the pipeline (9672, 18159, 47633: 25-32
    GB), and a 5-frame target stated at 10^9 fps continued over the song (95385: 1.2 TB).
    Each is now an OnbeatError naming the frame bound."""
    from fuzz_binding import context, inputs_rng

    nat = native_or_skip()
    with pytest.raises(ValueError, match=r"frames allowed|more than the 2000000 allowed"):
        FUNCTIONS["transfer"](nat, inputs_rng(1, "transfer", index), context(nat))


def test_a_rhythm_at_an_absurd_rate_allocates_no_more_than_the_clip():
    """The long fuzz run (seed 1, call 869526) found `rhythm` on 71 frames at 10^9 fps
    aborting the process on an 8.7 GB table of the beat DP; now the clip's own error."""
    from fuzz_binding import context, inputs_rng

    nat = native_or_skip()
    with pytest.raises(ValueError, match=r"beat\(s\) fit in 71 frames"):
        FUNCTIONS["rhythm"](nat, inputs_rng(1, "rhythm", 869526), context(nat))
