"""sfx: quasi-static soft fixture analysis (Dong & Pokorny, ICRA 2024).

Certified upper bounds of escape energy for rigid and deformable objects held by
fixtures, by conservative search (Algo. 1), binary search (Algo. 2) and energy-biased
optimal planning on OMPL planners.
"""

__version__ = "0.1.0"
