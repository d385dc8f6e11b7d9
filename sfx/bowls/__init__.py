"""The paper's physical experiment (fig-phys): the printed bowls with their handle post, the
objects and tori placed in them, and the robot perturbation trials.

- :mod:`sfx.bowls.facts`: the measured geometry, masses and start poses, read from
  ``data/recorded/physical_experiment_geometry.csv`` (provenance in ``data/README.md``).
"""
