"""sfx: quasi-static soft fixture analysis (Dong & Pokorny, ICRA 2024).

Certified upper bounds of escape energy for rigid and deformable objects held by
fixtures, by conservative search (Algo. 1), binary search (Algo. 2) and energy-biased
optimal planning on OMPL planners.
"""

from sfx import floatenv as _floatenv

_floatenv.pin()  # before anything in sfx imports numpy: results independent of the CPU model

__version__ = "0.1.0"
