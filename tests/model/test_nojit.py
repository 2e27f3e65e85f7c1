"""The model runs as plain Python with NUMBA_DISABLE_JIT=1 (for debugging the kernels)."""

import os
import subprocess
import sys
import textwrap


def test_model_runs_without_jit():
    code = textwrap.dedent("""
        import numba, numpy as np
        from nonprehensile.model import (Params, active_combinations, contact_dynamics,
                                         flat_rest_state, guards, impact, state_derivative)
        from nonprehensile.model import _kernels as K
        assert not hasattr(K.solve, "py_func"), "the kernels were compiled"
        p = Params(); z = flat_rest_state(p)
        assert active_combinations(p, z, (4.4, 0.0, 0.0)) == ["FN"]
        sol = contact_dynamics(p, z, (4.3, 0.0, 0.0), "FF")
        assert sol.consistent and abs(sol.qdd_o).max() < 1e-9
        assert np.allclose(state_derivative(p, z, (0.0, 0.0, 0.0), "FF"), 0.0)
        g = {g.name: g for g in guards(p, "FF")}["separation_B"]
        assert abs(g(z, (4.344, 0.0, 0.0))) < 1e-3
        assert impact(p, flat_rest_state(p, qd_o=(0.0, -0.5, 0.0))).combination == "FF"
        print("ok")
    """)
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "ok"
