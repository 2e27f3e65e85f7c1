"""Reference formulations of the model's physics, used only by the tests.

The product computes every formula once, in ``nonprehensile.model._kernels`` (compiled);
these are independent second formulations written with NumPy and plain floats, against
which the tests check it:

* :mod:`reference.contact` – the contact dynamics of a combination by world-frame
  Newton–Euler (full linear system in the accelerations and the forces) and by the
  thesis's palm-frame form with the fictitious forces, with the corner kinematics and the
  inequality margins written again;
* :mod:`reference.impact` – the plastic frictional impact solved on Python lists;
* :mod:`reference.geometry` – the role corners and their kinematics with complex numbers,
  the role corners found by searching the four corners.
"""
