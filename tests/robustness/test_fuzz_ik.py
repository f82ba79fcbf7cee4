"""IK fuzzing, fast version (the full 100,000-case run is benchmarks/fuzz_ik.py)."""

import numpy as np
import pytest

from human_model import InvalidTargetError
from human_model.ik import IKOptions, solve_ik

from .ik_fuzz_cases import KINDS, make_case

CASES_PER_KIND = 40


@pytest.mark.parametrize("kind", KINDS)
def test_ik_never_returns_nan_never_violates_limits_never_raises_on_finite_targets(
    human_small, kind
):
    rng = np.random.default_rng(hash(kind) % 2**32)
    opts = IKOptions()
    met = 0
    for _ in range(CASES_PER_KIND):
        q0, targets, expect_error = make_case(human_small, rng, kind)
        if expect_error:
            with pytest.raises(InvalidTargetError, match="finite"):
                solve_ik(human_small, q0, targets, opts)
            continue
        res = solve_ik(human_small, q0, targets, opts)
        assert np.all(np.isfinite(res.q))
        assert human_small.within_limits(res.q)
        assert res.iterations <= opts.max_iterations
        assert all(np.isfinite(r.position_m) for r in res.residuals.values())
        met += res.position_error_m < 2e-3
    if kind in ("reachable", "both_hands"):  # targets from in-limit postures: reachable
        assert met >= 0.95 * CASES_PER_KIND
