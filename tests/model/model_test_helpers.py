"""Shared helpers for the model tests (imported by name; tests/model is on sys.path)."""
import numpy as np

from nonprehensile.model import make_state, role_corners_body, rotation
def one_corner_state(params, th, thd, slip, palm=(0.0,) * 6, x_o=0.0):
    """Object with the pivot corner (A if th > 0 else B) on the palm, normal velocity 0."""
    i = 0 if th > 0 else 1
    rho = rotation(th) @ role_corners_body(params, th)[i]
    y = params.w_m - rho[1]
    qd = (slip + thd * rho[1], -thd * rho[0], thd)
    return make_state((x_o, y, th), qd, palm[:3], palm[3:])


def rel_close(a, b, rtol=1e-9):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = 1.0 + max(np.max(np.abs(a)), np.max(np.abs(b)))
    return bool(np.all(np.abs(a - b) <= rtol * scale))
