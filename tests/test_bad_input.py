"""Bad input at the level a user meets it: overrides of a run, frame tables, data files.

Every case is refused with a message naming the field, the value and what is valid, and
nothing is written: no result store, no frame table. A few go through the command line
for the exit status (2 for sfx's errors, Hydra's 1 for what it refuses at load).

``docs/bad_inputs.md`` is the table of these cases and their messages; regenerate it with
``python tests/test_bad_input.py`` (a test checks it is current).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import pandas as pd
import pytest
from hydra.errors import ConfigCompositionException, MissingConfigException

from sfx.config import compose
from sfx.errors import (
    InvalidBudget,
    InvalidConfig,
    InvalidData,
    StartInCollision,
    StartOutOfBounds,
    UnknownName,
)
from sfx.run import run, unknown_key

REPO = Path(__file__).resolve().parent.parent
FRAMES = REPO / "data" / "frames"
DOC = REPO / "docs" / "bad_inputs.md"
HYDRA = "Hydra, at load (before any run)"

Edit = Callable[[Path], None]


@dataclass(frozen=True)
class Case:
    """A bad input: overrides of one run, optionally on an edited copy of the frames."""

    tried: str
    overrides: tuple[str, ...] = ()
    error: type[Exception] = InvalidConfig
    expect: tuple[str, ...] = ()
    """Fragments of the message: the field, the value and what is valid."""
    edit: Edit | None = field(default=None, compare=False)
    """Edits the copy of ``data/frames`` (or writes a data file) before the run."""
    load: Callable[[Path], object] | None = field(default=None, compare=False)
    """Instead of a run: load the data file this callable reads from the folder."""


def _set_value(scenario: str, frame: int, coord: str, value: object) -> Edit:
    def edit(d: Path) -> None:
        t = pd.read_csv(d / f"{scenario}.csv", keep_default_na=False)
        t["value"] = t["value"].astype(object)
        t.loc[(t.frame == frame) & (t.body == "object") & (t.coord == coord), "value"] = value
        t.to_csv(d / f"{scenario}.csv", index=False)
    return edit


def _edits(*edits: Edit) -> Edit:
    def edit(d: Path) -> None:
        for e in edits:
            e(d)
    return edit


def _drop_column(scenario: str, column: str) -> Edit:
    def edit(d: Path) -> None:
        t = pd.read_csv(d / f"{scenario}.csv", keep_default_na=False)
        t.drop(columns=[column]).to_csv(d / f"{scenario}.csv", index=False)
    return edit


def _frame_column(scenario: str, value: object) -> Edit:
    def edit(d: Path) -> None:
        t = pd.read_csv(d / f"{scenario}.csv", keep_default_na=False)
        t["frame"] = t["frame"].astype(object)
        t.loc[0, "frame"] = value
        t.to_csv(d / f"{scenario}.csv", index=False)
    return edit


def _duplicate_first_row(scenario: str) -> Edit:
    def edit(d: Path) -> None:
        t = pd.read_csv(d / f"{scenario}.csv", keep_default_na=False)
        pd.concat([t.iloc[:1], t]).to_csv(d / f"{scenario}.csv", index=False)
    return edit


def _drop_obstacle_row(scenario: str) -> Edit:
    def edit(d: Path) -> None:
        t = pd.read_csv(d / f"{scenario}.csv", keep_default_na=False)
        obstacle = t[(t.frame == 0) & ~t.body.isin(["object", "param"])].index[0]
        t.drop(index=obstacle).to_csv(d / f"{scenario}.csv", index=False)
    return edit


def _truncate_note(scenario: str) -> Edit:
    def edit(d: Path) -> None:
        p = d / f"{scenario}.json"
        p.write_text(p.read_text()[:40])
    return edit


def _write_note(scenario: str, text: str) -> Edit:
    def edit(d: Path) -> None:
        (d / f"{scenario}.json").write_text(text)
    return edit


def _perturbation_file(change: Callable[[pd.DataFrame], pd.DataFrame]) -> Edit:
    from sfx.studies.physical import DEFAULT_FILE

    def edit(d: Path) -> None:
        change(pd.read_csv(DEFAULT_FILE)).to_csv(d / "levels.csv", index=False)
    return edit


def _load_levels(d: Path) -> object:
    from sfx.studies.physical import load_perturbation_levels

    return load_perturbation_levels(d / "levels.csv")


def _perturbation_config(override: str) -> Callable[[Path], object]:
    def load(_: Path) -> object:
        from sfx.bowls.perturbation import load_config

        return load_config("quick", [override])
    return load


def _perturbation_point(obj: str, bowl: str) -> Callable[[Path], object]:
    def load(d: Path) -> object:
        from sfx.bowls.perturbation import load_config, run_stored

        return run_stored(obj, bowl, load_config("smoke"), d / "store")
    return load


def _rename_first(column: str, name: str) -> Callable[[pd.DataFrame], pd.DataFrame]:
    return lambda df: df.assign(**{column: [name] + list(df[column][1:])})


S = "scenario="
CASES: tuple[Case, ...] = (
    # ------------------------------------------------------------ names and keys (Hydra)
    Case("unknown scenario", (S + "hooks",), MissingConfigException,
         ("scenario/hooks", "Available options in 'scenario'", "band", "hook", "tori")),
    Case("unknown estimator", ("estimator=anneal",), MissingConfigException,
         ("estimator/anneal", "binary", "conservative", "grid", "optimal")),
    Case("unknown planner", ("planner=aitstar",), MissingConfigException,
         ("planner/aitstar", "bitstar", "informed_rrtstar", "rrtstar", "sorrtstar")),
    Case("feasibility planner of conservative search", ("estimator=conservative",
         "estimator.planner=bitstar"), UnknownName,
         ("feasibility planner 'bitstar'", "rrt, rrtconnect")),
    Case("misspelled key", ("budget.time=3",), InvalidConfig,
         ("budget.time", "'3'", "iterations, time_s, trace_interval_s")),
    Case("misspelled scenario key", (S + "hook", "scenario.tube=0.01"), InvalidConfig,
         ("scenario.tube", "'0.01'", "tube_radius")),
    Case("misspelled top-level key", ("sede=3",), InvalidConfig,
         ("sede", "'3'", "budget", "seed")),
    Case("wrong type", ("budget.time_s=abc",), ConfigCompositionException,
         ("budget.time_s", "'abc'", "Float")),
    Case("n_b not an integer", (S + "band", "scenario.n_points=[3.5]"),
         ConfigCompositionException, ("scenario.n_points", "3.5", "Integer")),
    # ------------------------------------------------------------ budgets
    Case("zero time budget", ("budget.time_s=0",), InvalidBudget,
         ("budget.time_s", "0.0", "a positive number of seconds")),
    Case("negative iteration budget", ("budget.iterations=-5",), InvalidBudget,
         ("budget.iterations", "-5", "a positive integer or null")),
    Case("zero trace interval", ("budget.trace_interval_s=0",), InvalidBudget,
         ("budget.trace_interval_s", "0.0", "a positive number of seconds")),
    Case("zero time per RRT search", ("estimator=conservative",
         "estimator.iteration_time_s=0"), InvalidConfig,
         ("estimator.iteration_time_s", "0.0", "a positive number of seconds")),
    Case("zero iterations per RRT search", ("estimator=binary",
         "estimator.iterations_per_search=0"), InvalidConfig,
         ("estimator.iterations_per_search", "0", "a positive integer or null")),
    # ------------------------------------------------------------ estimator settings
    Case("negative e_eps (binary)", ("estimator=binary", "estimator.e_eps=-1"),
         InvalidConfig, ("estimator.e_eps", "-1.0", "a positive energy in J, or null")),
    Case("negative e_max (binary)", ("estimator=binary", "estimator.e_max=-1"),
         InvalidConfig, ("estimator.e_max", "-1.0", "a positive energy in J, or null")),
    Case("too few grid cells", ("estimator=grid", "estimator.cells=0"), InvalidConfig,
         ("estimator.cells", "0", "an integer >= 4")),
    Case("grid of 2000 cells on a 1 s budget (~30 s, cannot stop early)", ("estimator=grid",
         "estimator.cells=2000", "budget.time_s=1"), InvalidConfig,
         ("estimator.cells", "2000", "at most 1171 cells per axis", "limit: 11 s",
          "cannot stop early")),
    Case("refine fraction above 1", ("estimator.refine=2",), InvalidConfig,
         ("estimator.refine", "2.0", "[0, 1)")),
    Case("negative gamma", ("estimator.gamma=-1",), InvalidConfig,
         ("estimator.gamma", "-1", "")),
    # ------------------------------------------------------------ frames
    Case("frame index out of range", (S + "hook", "frame=99"), InvalidConfig,
         ("frame", "99", "an index 0..26 (or -27..-1) of scenario hook")),
    Case("negative frame index out of range", (S + "hook", "frame=-28"), InvalidConfig,
         ("frame", "-28", "an index 0..26 (or -27..-1)")),
    Case("unknown frame label", (S + "hook", "frame=Z"), InvalidConfig,
         ("frame", "'Z'", "a label of scenario hook: A, B, C")),
    Case("unknown band size", (S + "band", "frame=n12"), InvalidConfig,
         ("frame", "'n12'", "n3, n4, n5, n6, n7, n8, n9")),
    Case("fractional frame index", (S + "hook", "frame=1.5"), InvalidConfig,
         ("frame", "1.5", "(one frame, an integer)")),
    Case("list of frames", (S + "hook", "frame=[1,2]"), InvalidConfig,
         ("frame", "[1, 2]", "(one frame, an integer)")),
    Case("band of 100000 points (74.5 GiB of pairwise arrays)", (S + "band",
         "scenario.n_points=[100000]"), InvalidConfig,
         ("scenario.n_points", "[100000]", "each >= 3 and <= 1000", "3 n_b DoF")),
    Case("frame of a one-frame scenario", (S + "ellipses", "frame=3"), InvalidConfig,
         ("frame", "3", "an index 0..0")),
    Case("frame table without its value column", (S + "hook",), InvalidData,
         ("hook.csv", "column 'value'", "missing", "columns ['frame', 'label'"),
         edit=_drop_column("hook", "value")),
    Case("non-numeric value in a frame table", (S + "hook",), InvalidData,
         ("hook.csv", "column 'value', row 2", "'abc'", "a number"),
         edit=_set_value("hook", 0, "x", "abc")),
    # ------------------------------------------------------------ start and goal
    Case("emptied value in a frame table", (S + "hook",), InvalidData,
         ("hook.csv", "column 'value', row 3", "''", "a number"),
         edit=_set_value("hook", 0, "y", "")),
    Case("infinite value in a frame table", (S + "hook",), InvalidData,
         ("hook.csv", "column 'value', row 4", "inf", "a finite number"),
         edit=_set_value("hook", 0, "z", "inf")),
    Case("absurd value in a frame table (1e300 m)", (S + "hook",), InvalidData,
         ("hook.csv", "column 'value', row 2", "1e+300", "magnitude <= 1e+12"),
         edit=_set_value("hook", 0, "x", 1e300)),
    Case("fractional frame index in a frame table", (S + "band",), InvalidData,
         ("band.csv", "column 'frame', row 2", "0.5", "a non-negative integer"),
         edit=_frame_column("band", 0.5)),
    Case("duplicated row in a frame table", (S + "hook",), InvalidData,
         ("hook.csv", "column 'frame, body, k'", "duplicated rows"),
         edit=_duplicate_first_row("hook")),
    Case("obstacle pose of 6 numbers in a frame table", (S + "fish",), InvalidData,
         ("fish.csv", "frame 0", "an obstacle pose of 7 rows"),
         edit=_drop_obstacle_row("fish")),
    Case("truncated frame note", (S + "hook",), InvalidData,
         ("hook.json", "a JSON object (the note of how the frames were made"),
         edit=_truncate_note("hook")),
    Case("frame note that is not an object", (S + "mask",), InvalidData,
         ("mask.json", "'params'", "a JSON object whose 'params' is an object"),
         edit=_write_note("mask", '{"params": [1, 2]}')),
    Case("start in collision (2D)", ("scenario.ellipses=[[0.0,0.0,0.1,0.1]]",),
         StartInCollision, ("start = [0.0, 0.0]", "in collision", "collision-free")),
    Case("start in collision (mask strap in the head)", (S + "mask",), StartInCollision,
         ("start = [0.0, -0.1, 0.0", "in collision", "collision-free"),
         edit=_edits(_set_value("mask", 0, "x0", 0.0), _set_value("mask", 0, "y0", -0.1),
                     _set_value("mask", 0, "z0", 0.0))),
    Case("start out of bounds (hook ring moved 5 m)", (S + "hook",), StartOutOfBounds,
         ("start[0] (x) = 5.0", "out of bounds", "valid range is [-0.148"),
         edit=_set_value("hook", 0, "x", 5.0)),
    Case("start quaternion not unit", (S + "hook",), InvalidConfig,
         ("start quaternion", "0.2]", "unit norm"), edit=_set_value("hook", 0, "qw", 0.2)),
    Case("goal overlapping an obstacle (2D)", ("scenario.ellipses=[[1.0,0.0,0.1,0.1]]",),
         InvalidConfig, ("scenario.ellipses[0]", "[1.0, 0.0, 0.1, 0.1]",
                         "clear of the goal segment")),
    Case("goal overlapping an obstacle (mask goal in the head)",
         (S + "mask", "scenario.goal_centre=[0.3,-0.05,0.0]"), InvalidConfig,
         ("scenario.goal_centre", "[0.3, -0.05, 0.0]", "clear of the obstacles", "the head")),
    Case("goal not below the start's energy (no relaxed strap fits)",
         (S + "mask", "scenario.goal_centre=[-0.4,0.5,0.5]"), InvalidConfig,
         ("scenario.goal_centre", "[-0.4, 0.5, 0.5]", "lie relaxed", "E(x_init)")),
    # ------------------------------------------------------------ geometry: ellipses
    Case("empty ellipse list", ("scenario.ellipses=[]",), InvalidConfig,
         ("scenario.ellipses", "[]", "a non-empty list of [cx, cy, rx, ry] rows")),
    Case("negative ellipse semi-axis", ("scenario.ellipses=[[0.5,0.5,-0.1,0.2]]",),
         InvalidConfig, ("scenario.ellipses[0]", "[0.5, 0.5, -0.1, 0.2]", "must be > 0")),
    Case("ellipse row of 3 numbers", ("scenario.ellipses=[[0.5,0.5,0.1]]",), InvalidConfig,
         ("scenario.ellipses", "[[0.5, 0.5, 0.1]]", "[cx, cy, rx, ry] rows")),
    Case("NaN in an ellipse", ("scenario.ellipses=[[0.5,0.5,nan,0.1]]",), InvalidConfig,
         ("scenario.ellipses", "nan", "finite numbers only")),
    Case("unknown ellipse instance", ("scenario.instance=maybe",), InvalidConfig,
         ("scenario.instance", "'maybe'", "one of fixed, random, given")),
    Case("negative mass", ("scenario.mass=-1",), InvalidConfig,
         ("scenario.mass", "-1.0", "a finite number >= 0", "kg")),
    Case("negative certificate step", ("scenario.resolution=-0.01",), InvalidConfig,
         ("scenario.resolution", "-0.01", ">= 1e-06", "Certificate step, m")),
    # ------------------------------------------------------------ geometry: hook
    Case("negative tube radius (hook)", (S + "hook", "scenario.tube_radius=-0.01"),
         InvalidConfig, ("scenario.tube_radius", "-0.01", "a finite number >= 0", "tube_radius: m")),
    Case("ring of 3 capsules (hook)", (S + "hook", "scenario.n_segments=3"), InvalidConfig,
         ("scenario.n_segments", "3", "an integer >= 6")),
    Case("negative motion-checking step (hook)", (S + "hook", "scenario.resolution=-1"),
         InvalidConfig, ("scenario.resolution", "-1.0", ">= 1e-06", "motion-checking step, m")),
    # ------------------------------------------------------------ geometry: band
    Case("empty list of band sizes", (S + "band", "scenario.n_points=[]"), InvalidConfig,
         ("scenario.n_points", "[]", "a non-empty list of integers >= 3")),
    Case("band of 2 points (n_b < 3)", (S + "band", "scenario.n_points=[2,4]"),
         InvalidConfig, ("scenario.n_points", "[2, 4]", "each >= 3 and <= 1000")),
    Case("negative frustum radius", (S + "band", "scenario.base_radius=-0.1"),
         InvalidConfig, ("scenario.base_radius", "-0.1", "a finite number >= 0", "(m)")),
    Case("negative band stiffness", (S + "band", "scenario.stiffness=-2"), InvalidConfig,
         ("scenario.stiffness", "-2.0", "a positive number or null")),
    # ------------------------------------------------------------ geometry: mask
    Case("2 rest lengths for 7 springs (mask)", (S + "mask",
         "scenario.rest_lengths=[0.5,0.05]"), InvalidConfig,
         ("scenario.rest_lengths", "[0.5, 0.05]", "seven positive lengths")),
    Case("empty rest lengths (mask)", (S + "mask", "scenario.rest_lengths=[]"),
         InvalidConfig, ("scenario.rest_lengths", "[]", "seven positive lengths")),
    Case("goal centre of 2 numbers (mask)", (S + "mask", "scenario.goal_centre=[0.6,0.0]"),
         InvalidConfig, ("scenario.goal_centre", "[0.6, 0.0]", "three numbers")),
    # ------------------------------------------------------------ geometry: fish
    Case("no joint limits (fish)", (S + "fish", "scenario.limits=[]"), InvalidConfig,
         ("scenario.limits", "[]", "positive numbers")),
    Case("negative link radius (fish)", (S + "fish", "scenario.link_radius=-0.01"),
         InvalidConfig, ("scenario.link_radius", "-0.01", "a finite number >= 0", "m, kg")),
    Case("table size of 2 numbers (fish)", (S + "fish", "scenario.table_size=[0.6,0.6]"),
         InvalidConfig, ("scenario.table_size", "[0.6, 0.6]", "3 lengths > 0")),
    # ------------------------------------------------------------ geometry: bowl and tori
    Case("no bowls", (S + "bowl", "scenario.bowls=[]"), InvalidConfig,
         ("scenario.bowls", "[]", "a non-empty list of distinct names")),
    Case("unknown bowl", (S + "bowl", "scenario.bowls=[S,XL]"), InvalidConfig,
         ("scenario.bowls", "['S', 'XL']", "['S', 'M', 'L']")),
    Case("unknown object", (S + "bowl", "scenario.objects=[spoon]"), InvalidConfig,
         ("scenario.objects", "['spoon']", "'tennis_ball', 'tape_roll', 'glue_stick', 'banana'")),
    Case("unknown frame set", (S + "bowl", "scenario.frame_set=resting"), InvalidConfig,
         ("scenario.frame_set", "'resting'", "one of ['start', 'settled']")),
    Case("negative clearance", (S + "bowl", "scenario.clearance=-1e-05"), InvalidConfig,
         ("scenario.clearance", "-1e-05", "a finite number >= 0", "m, the gap")),
    Case("start pose in collision after the lift (max_lift 0.1 mm)",
         (S + "bowl", "scenario.max_lift=0.0001", "scenario.bowls=[S]",
          "scenario.objects=[banana]"), InvalidConfig,
         ("scenario.max_lift", "0.0001", "frees the start pose of banana in bowl S")),
    Case("no cuts (tori)", (S + "tori", "scenario.cuts=[]"), InvalidConfig,
         ("scenario.cuts", "[]", "a non-empty list of distinct cuts")),
    Case("cut of 50 degrees (tori)", (S + "tori", "scenario.cuts=[45,50]"),
         InvalidConfig, ("scenario.cuts", "[45, 50]", "[45, 60, 90, 120]")),
    Case("point too long for the gill loop (hookfish)", (S + "hookfish",
         "scenario.tip_height=0.03"), InvalidConfig,
         ("scenario.tip_height", "0.03", "a point short enough to pass through the loop")),
    Case("fingers reaching the other palm (cube)", (S + "cube",
         "scenario.finger_a_length=0.06"), InvalidConfig,
         ("scenario.finger_a_length", "0.06", "< cube_size = 0.057 m")),
    Case("release pin wider than the window (snaplock)", (S + "snaplock",
         "scenario.pin_width=0.006"), InvalidConfig,
         ("scenario.pin_width", "0.006", "narrower than the window")),
    Case("snap arm too close to the tongue (snaplock)", (S + "snaplock",
         "scenario.arm_gap=0.0005"), InvalidConfig,
         ("scenario.arm_gap", "0.0005", "a slot deep enough for the arm to clear the lip")),
    # ------------------------------------------------------------ geometry: radish, starfish, rope
    Case("radishes splayed by 70 degrees (radish)", (S + "radish", "scenario.splay_deg=70"),
         InvalidConfig, ("scenario.splay_deg", "70.0", "an angle in [0, 60) degrees")),
    Case("taproot thicker than its bulb (radish)", (S + "radish", "scenario.tail_radius=0.03"),
         InvalidConfig, ("scenario.tail_radius", "0.03", "a tail thinner than its bulb")),
    Case("band of 2 points (radish)", (S + "radish", "scenario.n_points=2"), InvalidConfig,
         ("scenario.n_points", "2", "an integer >= 3")),
    Case("one joint limit for two links (starfish)", (S + "starfish", "scenario.limits=[0.6]"),
         InvalidConfig, ("scenario.limits", "[0.6]", "2 positive numbers")),
    Case("starfish wider than the bowl (starfish)",
         (S + "starfish", "scenario.link_lengths=[0.08,0.08]"), InvalidConfig,
         ("scenario.link_lengths", "[0.08, 0.08]", "narrower than the bowl's rim")),
    Case("rim at 5 degrees (starfish)", (S + "starfish", "scenario.rim_deg=5"), InvalidConfig,
         ("scenario.rim_deg", "5.0", "an angle in [10, 80] degrees")),
    Case("fingers closed past 1 (rope)", (S + "rope", "scenario.closing=1.5"), InvalidConfig,
         ("scenario.closing", "1.5", "a fraction in [0, 1]")),
    Case("a bag on point 9 of 6 (rope)", (S + "rope", "scenario.bag_points=[2,9]"),
         InvalidConfig, ("scenario.bag_points", "[2, 9]", "distinct point indices in 0..5")),
    Case("negative bag mass (rope)", (S + "rope", "scenario.bag_mass=-0.45"), InvalidConfig,
         ("scenario.bag_mass", "-0.45", "a finite number >= 0", "kg")),
    # ------------------------------------------------------------ perturbation trials
    Case("negative speed limit (perturbation)", (), InvalidConfig,
         ("joint_speed_limit[0]", "-0.5", "a speed in (0, 2.175] rad/s"),
         load=_perturbation_config("joint_speed_limit=[-0.5,0.65,0.65,0.65,0.78,0.78,0.78]")),
    Case("tau step 0 (perturbation)", (), InvalidConfig,
         ("tau_step", "0", "a finite number > 0"), load=_perturbation_config("tau_step=0")),
    Case("unknown bowl (perturbation)", (), UnknownName,
         ("bowl", "XL", "L, M, S"), load=_perturbation_point("tennis_ball", "XL")),
    Case("unknown object (perturbation)", (), UnknownName,
         ("object", "teapot", "tennis_ball"), load=_perturbation_point("teapot", "S")),
    # ------------------------------------------------------------ recorded data files
    Case("perturbation file without its tool column", (), InvalidData,
         ("levels.csv", "column 'tool'", "'missing'", "columns object, tool"),
         edit=_perturbation_file(lambda d: d.drop(columns=["tool"])), load=_load_levels),
    Case("non-numeric perturbation level", (), InvalidData,
         ("column 'perturbation_level_mean', row 2", "'x'", "a finite number"),
         edit=_perturbation_file(lambda d: d.assign(
             perturbation_level_mean=["x"] + list(d["perturbation_level_mean"][1:]))),
         load=_load_levels),
    Case("unknown object in the perturbation file", (), InvalidData,
         ("column 'object', row 2", "'spoon'", "one of ball, glue, banana, tape"),
         edit=_perturbation_file(_rename_first("object", "spoon")), load=_load_levels),
    # ------------------------------------------------------------ schema-derived checks
    Case("NaN friction (hook)", (S + "hook", "scenario.friction=nan"), InvalidConfig,
         ("scenario.friction", "nan", "a finite number >= 0", "Coulomb coefficient")),
    Case("NaN drop height (hook)", (S + "hook", "scenario.drop_height=nan"), InvalidConfig,
         ("scenario.drop_height", "nan", "a finite number >= 0", ", m")),
    Case("infinite simulation step (fish)", (S + "fish", "scenario.sim_dt=inf"),
         InvalidConfig, ("scenario.sim_dt", "inf", "a finite number >= 0")),
    Case("NaN in a key-frame list (fish)", (S + "fish",
         "scenario.hand_keys=[[0.0,nan,0.0,0.0]]"), InvalidConfig,
         ("scenario.hand_keys", "nan", "finite numbers only")),
    Case("negative drop tilt stays allowed, NaN does not (bowl)",
         (S + "bowl", "scenario.drop_tilt_deg=nan"), InvalidConfig,
         ("scenario.drop_tilt_deg", "nan", "deg")),
    Case("negative roadmap batch (roadmap)", ("estimator=roadmap",
         "estimator.samples_per_batch=-1"), InvalidConfig,
         ("estimator.samples_per_batch", "-1", "an integer >= 1 and <= 1000000")),
    Case("roadmap batch of 1e8 samples (26 GiB)", ("estimator=roadmap",
         "estimator.samples_per_batch=100000000"), InvalidConfig,
         ("estimator.samples_per_batch", "100000000", "<= 1000000", "26 GiB")),
    Case("NaN time per RRT search (binary)", ("estimator=binary",
         "estimator.iteration_time_s=nan"), InvalidConfig,
         ("estimator.iteration_time_s", "nan", "a finite number >= 0")),
    Case("NaN BIT* rewire factor", ("planner.rewire_factor=nan",), InvalidConfig,
         ("planner.rewire_factor", "nan", "finite")),
    # ------------------------------------------------------------ overflow
    Case("mass of 1e308 kg (m g overflows)", ("scenario.mass=1e308",), InvalidConfig,
         ("scenario.mass", "1e+308", "<= 1e+12", "kg")),
    Case("gravity of 1e300 (hook)", (S + "hook", "scenario.g=1e300"), InvalidConfig,
         ("scenario.g", "1e+300", "<= 1e+12", "m/s^2")),
    Case("gamma of 1e308 (the hybrid cost overflows)", ("estimator.gamma=1e308",),
         InvalidConfig, ("estimator.gamma", "1e+308", "<= 1e+12", "hybrid cost")),
    Case("band stiffness of 1e300", (S + "band", "scenario.stiffness=1e300"), InvalidConfig,
         ("scenario.stiffness", "1e+300", "magnitude <= 1e+12", "N/m")),
    Case("motion-checking step of 1e-12 m (hook)", (S + "hook", "scenario.resolution=1e-12"),
         InvalidConfig, ("scenario.resolution", "1e-12", ">= 1e-06", "motion-checking step")),
    # ------------------------------------------------------------ seeds
    Case("negative seed", ("seed=-1",), InvalidConfig,
         ("seed", "-1", "an integer in [0, 2147483646]")),
    Case("seed above OMPL's range", ("seed=2147483647",), InvalidConfig,
         ("seed", "2147483647", "larger seeds repeat smaller ones")),
    Case("seed of 20 digits", ("seed=99999999999999999999",), InvalidConfig,
         ("seed", "99999999999999999999", "an integer in [0, 2147483646]")),
    Case("negative instance seed (ellipses)", ("scenario.instance_seed=-3",), InvalidConfig,
         ("scenario.instance_seed", "-3", "an integer >= 0 and <= 2147483646")),
    Case("duplicated row in the perturbation file", (), InvalidData,
         ("levels.csv", "column 'object, tool', row [2, 18]", "object=ball, tool=bowl_S",
          "duplicated rows (identical)"),
         edit=_perturbation_file(lambda d: pd.concat([d, d.iloc[:1]], ignore_index=True)),
         load=_load_levels),
    Case("two conflicting rows for one object and tool", (), InvalidData,
         ("levels.csv", "row [2, 18]", "object=ball, tool=bowl_S",
          "conflicting rows (different values)"),
         edit=_perturbation_file(lambda d: pd.concat(
             [d, d.iloc[:1].assign(perturbation_level_mean=0.9)], ignore_index=True)),
         load=_load_levels),
    Case("one trial recorded twice (per-trial file)", (), InvalidData,
         ("levels.csv", "column 'object, tool, trial'", "trial=1", "conflicting rows"),
         edit=_perturbation_file(lambda d: pd.DataFrame({
             "object": ["ball"] * 3, "tool": ["bowl_S"] * 3, "trial": [1, 1, 2],
             "perturbation_level": [0.4, 0.5, 0.45]})),
         load=_load_levels),
    # ------------------------------------------------------------ planner settings
    Case("negative BIT* batch size", ("planner.samples_per_batch=-5",), InvalidConfig,
         ("planner.samples_per_batch", "-5", "positive")),
    Case("negative rewire factor", ("planner.rewire_factor=-1",), InvalidConfig,
         ("planner.rewire_factor", "-1", "positive")),
)


# ----------------------------------------------------------------------------- running


def _snapshot(d: Path) -> dict[str, float]:
    return {str(p.relative_to(d)): p.stat().st_mtime for p in d.rglob("*")} if d.exists() else {}


def attempt(case: Case, tmp: Path) -> BaseException | None:
    """Run (or load) ``case`` in ``tmp``; the exception raised, or None. Asserts that
    nothing was written: no store, no new or changed frame table."""
    frames, store = tmp / "frames", tmp / "store"
    shutil.copytree(FRAMES, frames)
    if case.edit is not None:
        case.edit(frames)
    before = _snapshot(frames)
    try:
        if case.load is not None:
            case.load(frames)
        elif (err := unknown_key(list(case.overrides))) is not None:
            raise err  # what the CLI reports before Hydra composes
        else:
            short = [] if any(o.startswith("budget.time_s=") for o in case.overrides) else [
                "budget.time_s=0.5"]  # a case that is not refused ends soon
            run(compose([*case.overrides, f"store={store}", f"frames_dir={frames}", *short]))
    except Exception as err:  # noqa: BLE001 - the test inspects it
        assert not store.exists(), f"{case.tried}: the store was written"
        assert _snapshot(frames) == before, f"{case.tried}: frame tables were written"
        return err
    return None


def message_of(err: BaseException, tmp: Path) -> str:
    """The message as the CLI prints it (with Hydra's cause), paths made generic."""
    text = str(err)
    if isinstance(err, ConfigCompositionException) and err.__cause__ is not None:
        text += "\n" + str(err.__cause__)
    return text.replace(str(tmp), "<tmp>").replace(str(REPO), "<repo>")


def where(err: BaseException) -> str:
    """Where it was caught: sfx's innermost function on the traceback, or Hydra."""
    if isinstance(err, ConfigCompositionException | MissingConfigException):
        return HYDRA
    frames = [f for f in traceback.extract_tb(err.__traceback__) if "/sfx/" in f.filename]
    if not frames:  # raised by the test from what the CLI's check returned
        return "sfx.run.unknown_key (the CLI, before Hydra)"
    f = frames[-1]
    module = "sfx." + f.filename.split("/sfx/", 1)[1].removesuffix(".py").replace("/", ".")
    return f"{module}.{f.name}"


OUTCOMES: dict[str, tuple[str, str, str] | None] = {}
"""Per case: (error type, where caught, message), or None if accepted (filled by the
tests, read by the doc's test so that no case runs twice)."""


def outcome(case: Case, tmp: Path) -> tuple[BaseException | None, tuple[str, str, str] | None]:
    err = attempt(case, tmp)
    out = None if err is None else (type(err).__name__, where(err), message_of(err, tmp))
    OUTCOMES[case.tried] = out
    return err, out


def check(case: Case, tmp: Path) -> str:
    err, out = outcome(case, tmp)
    assert out is not None, f"{case.tried}: accepted"
    assert isinstance(err, case.error), f"{case.tried}: {type(err).__name__}: {err}"
    for fragment in case.expect:
        assert fragment in out[2], f"{case.tried}: {fragment!r} not in {out[2]!r}"
    return out[2]


@pytest.mark.parametrize("case", CASES, ids=[c.tried for c in CASES])
def test_bad_input_is_refused_naming_field_value_and_valid(case, tmp_path):
    check(case, tmp_path)


# ----------------------------------------------------------------------------- the CLI


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sfx.run", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize(("args", "status", "message"), [
    (("scenario=hook", "frame=Z"), 2,
     "error: frame = 'Z' is invalid: an index 0..26, 'all', or a label of scenario hook"),
    (("scenario.ellipses=[[1.0,0.0,0.1,0.1]]",), 2,
     "error: scenario.ellipses[0] = [1.0, 0.0, 0.1, 0.1] is invalid: an ellipse clear of"),
    (("estimator.gama=0.1",), 2,
     "error: estimator.gama = '0.1' is invalid: 'gama' is not a key of estimator; its keys "
     "are: gamma, name, refine, seed_path"),
    (("planner=aitstar",), 1, "Could not find 'planner/aitstar'"),
])
def test_cli_exit_status_and_nothing_stored(args, status, message, tmp_path):
    p = cli(*args, f"store={tmp_path}/s", f"hydra.run.dir={tmp_path}/run", cwd=tmp_path)
    assert p.returncode == status, p.stderr
    assert message in p.stderr
    assert p.stdout.strip() == ""
    assert not (tmp_path / "s").exists()


# ----------------------------------------------------------------------------- the doc


def _cell(text: str) -> str:
    return re.sub(r"\s+", " ", text).strip().replace("|", "\\|")


def doc_rows(tmp: Path) -> list[str]:
    rows = []
    for i, case in enumerate(CASES):
        if case.tried not in OUTCOMES:
            d = tmp / f"case{i}"
            d.mkdir()
            outcome(case, d)
        out = OUTCOMES[case.tried]
        tried = " ".join(case.overrides)
        if case.edit is not None:
            tried = f"{case.tried} (`{tried}`)" if tried else case.tried
        else:
            tried = f"{case.tried}: `{tried}`"
        if out is None:
            rows.append(f"| {_cell(tried)} | not refused | runs (see below) |")
            continue
        kind, caught, text = out
        rows.append(f"| {_cell(tried)} | {_cell(caught)} | {kind}: {_cell(text)} |")
    return rows


HEADER = """# Bad inputs and what sfx says

Generated by `python tests/test_bad_input.py` from the cases of that file (each run in
its own store and frames folder: every case leaves both untouched). From the command line
(`python -m sfx.run ...`) an error prints `error: <message>` and exits with status 2;
Hydra's own refusals (unknown group options, wrong types) exit with status 1. Paths are
shown as `<tmp>` (the case's folder) and `<repo>`.

| input tried | where it is caught | message |
|---|---|---|
"""

FOOTER = """
API-level checks of the same kind (a goal box above the start's energy or outside the
bounds, a goal not below every obstacle) are in `tests/test_errors.py`.
"""


# ----------------------------------------------------------------------------- faults


def _grid(store: Path, cells: int = 60) -> list[str]:
    return ["estimator=grid", f"estimator.cells={cells}", f"store={store}"]


def _fault_truncated_entry(tmp: Path) -> tuple[str, str]:
    first = run(compose(_grid(tmp / "s")))
    entry = next((tmp / "s").glob("*/*.json"))
    entry.write_text(entry.read_text()[:200])
    again = run(compose(_grid(tmp / "s")))
    kept = sorted(p.relative_to(tmp / "s").parts[:2] for p in (tmp / "s").rglob(".quarantine/*/*"))
    assert again.escape_energy == first.escape_energy
    return "recovered", (f"set aside in `<store>/{'/'.join(kept[0])}/` with a warning and "
                         f"recomputed: escape_energy {again.escape_energy:.6g} J again")


def _fault_other_schema(tmp: Path) -> tuple[str, str]:
    run(compose(_grid(tmp / "s")))
    entry = next((tmp / "s").glob("*/*.json"))
    entry.write_text('{"version": 1, "rows": []}')
    from sfx.store import read_entry

    try:
        read_entry(entry)
    except InvalidData as err:
        why = str(err).replace(str(tmp), "<tmp>")
    again = run(compose(_grid(tmp / "s")))
    return "recovered", f"{why}; set aside and recomputed ({again.escape_energy:.6g} J)"


def _fault_export_bad_entries(tmp: Path) -> tuple[str, str]:
    import json as _json

    from sfx.export import to_table

    store = tmp / "s"
    for cells in (40, 50, 60):
        run(compose(_grid(store, cells)))
    entries = sorted(store.glob("*/*.json"))
    entries[0].write_text(entries[0].read_text()[:100])
    d = _json.loads(entries[1].read_text())
    d["seed"] = 2**64
    entries[1].write_text(_json.dumps(d))
    skipped: list = []
    df = to_table(store, skipped=skipped)
    return "correct answer", (f"{len(df)} row exported, {len(skipped)} bad entries skipped and "
                              "counted on stderr (`skipped 2 bad store entries (not "
                              "exported)`), exit status 0; the store is not changed")


def _fault_store_is_a_file(tmp: Path) -> tuple[str, str]:
    (tmp / "file").write_text("x")
    try:
        run(compose(["budget.time_s=30", f"store={tmp / 'file'}"]))
    except InvalidConfig as err:
        return "refused before planning", str(err).replace(str(tmp), "<tmp>")
    raise AssertionError("accepted")


def _fault_export_into_folder(tmp: Path) -> tuple[str, str]:
    from sfx.export import export_table

    run(compose(_grid(tmp / "s")))
    (tmp / "out.csv").mkdir()
    try:
        export_table(tmp / "s", tmp / "out.csv")
    except InvalidConfig as err:
        assert not list(tmp.glob(".*tmp"))
        return "refused, no temporary left", str(err).replace(str(tmp), "<tmp>")
    raise AssertionError("accepted")


def _fault_grid_memory(tmp: Path) -> tuple[str, str]:
    from sfx.estimators.grid import check_resources

    try:
        check_resources(2, 100_000, None, memory=16 * 2**30)
    except InvalidConfig as err:
        return "refused before allocating", f"{err} (on a machine with 16 GiB available)"
    raise AssertionError("accepted")


def _fault_two_values_one_key(tmp: Path) -> tuple[str, str]:
    import logging
    from dataclasses import replace as _replace

    from sfx.store import ResultStore

    r = run(compose(_grid(tmp / "s")))
    seen: list[str] = []

    class Grab(logging.Handler):
        def emit(self, record: logging.LogRecord) -> None:
            seen.append(record.getMessage())

    h = Grab()
    logging.getLogger("sfx.store").addHandler(h)
    try:
        ResultStore(tmp / "s").put(_replace(r, escape_energy=1.0, wall_time_s=9.0))
    finally:
        logging.getLogger("sfx.store").removeHandler(h)
    text = seen[0].replace(str(tmp), "<tmp>")
    return "explicit (warning)", re.sub(r"wall \d+\.\d+ s", "wall <t> s", text)


def _fault_starved(tmp: Path) -> tuple[str, str]:
    import math as _math
    from dataclasses import replace as _replace

    from sfx.store import ResultStore

    cfg = compose(["budget.iterations=2000", "budget.time_s=20", f"store={tmp / 's'}"])
    good = run(cfg)
    ResultStore(tmp / "s").put(_replace(good, escape_energy=_math.inf, certified=False,
                                        iterations=2, path=None))
    again = run(cfg)
    return "recovered", (f"a stored 'no certified path' after 2 iterations is not reused: "
                         f"recomputed, {again.escape_energy:.6g} J (certified)")


def _fault_swept_budget(tmp: Path) -> tuple[str, str]:
    from sfx.run import cluster_overrides

    extra = cluster_overrides(["-m", "hydra/launcher=slurm", "budget.time_s=400,900",
                               "frame=range(44)", "seed=range(30)"])
    return "correct answer", f"the CLI adds `{' '.join(extra)}` (the largest budget's limit; " \
        "arrays of at most 1000 tasks)"


def _fault_dotted_host(tmp: Path) -> tuple[str, str]:
    import subprocess as _sp

    import sfx.store as store_mod

    p = _sp.Popen([sys.executable, "-c", "pass"])
    p.wait()
    d = tmp / "hook"
    d.mkdir()
    old = store_mod._HOST, store_mod._HOST_TAG
    store_mod._HOST, store_mod._HOST_TAG = "node01.cluster.local", "node01_cluster_local"
    try:
        for tag in ("node01_cluster_local", "node01.cluster.local"):
            (d / f".{'a' * 20}.json.{tag}.{p.pid}.abc123.tmp").write_text("x")
        n = store_mod.remove_stale_temporaries(tmp)
    finally:
        store_mod._HOST, store_mod._HOST_TAG = old
    return "recovered", (f"{n} temporaries of a dead writer on node01.cluster.local removed "
                         "(new dotless and older dotted names)")


def _fault_file_mode(tmp: Path) -> tuple[str, str]:
    import os as _os

    from sfx.store import write_atomic

    mask = _os.umask(0o022)
    _os.umask(mask)
    write_atomic(tmp / "x" / "entry.json", "{}")
    mode = (tmp / "x" / "entry.json").stat().st_mode & 0o777
    assert mode == 0o666 & ~mask
    return "correct answer", ("store files are written with the mode of a normal open (0666 "
                              "less the umask: 0644 under umask 0022), not mkstemp's 0600")


FAULTS: tuple[tuple[str, str, Callable[[Path], tuple[str, str]]], ...] = (
    ("4 resources", "grid of 100000 cells per axis", _fault_grid_memory),
    ("5 files", "truncated store entry, same command rerun", _fault_truncated_entry),
    ("5 files", "store entry of another schema", _fault_other_schema),
    ("5 files", "export of a store with a truncated entry and a 20-digit seed",
     _fault_export_bad_entries),
    ("6 writes", "store= naming a regular file (30 s budget)", _fault_store_is_a_file),
    ("6 writes", "sfx.export --out naming an existing folder", _fault_export_into_folder),
    ("8 bookkeeping", "two different values written for one key", _fault_two_values_one_key),
    ("8 bookkeeping", "a budget-starved stored result", _fault_starved),
    ("9 SLURM", "a sweep of budget.time_s=400,900 over 1320 runs", _fault_swept_budget),
    ("9 SLURM", "stale temporaries of host node01.cluster.local", _fault_dotted_host),
    ("9 SLURM", "store files of a group-shared store", _fault_file_mode),
)
"""Faults outside a config's values (issue 18): what sfx does, measured when the doc is
generated (``tests/test_faults.py`` and ``tests/test_cluster_faults.py`` test more)."""


def fault_rows(tmp: Path) -> list[str]:
    rows = []
    for i, (klass, tried, action) in enumerate(FAULTS):
        d = tmp / f"fault{i}"
        d.mkdir()
        kind, text = action(d)
        rows.append(f"| {klass} | {_cell(tried)} | {kind} | {_cell(text)} |")
    return rows


FAULTS_HEADER = """
## Faults

Files, writes, resources and the cluster path (each tried in its own folder):

| class | fault | outcome | what sfx says or does |
|---|---|---|---|
"""


def render_doc(tmp: Path) -> str:
    return (HEADER + "\n".join(doc_rows(tmp)) + "\n" + FOOTER + FAULTS_HEADER
            + "\n".join(fault_rows(tmp)) + "\n")


@cache
def _doc_text() -> str:
    return DOC.read_text() if DOC.exists() else ""


def test_doc_table_is_current(tmp_path):
    assert render_doc(tmp_path) == _doc_text(), (
        "docs/bad_inputs.md is stale: run python tests/test_bad_input.py")


if __name__ == "__main__":
    import tempfile

    with tempfile.TemporaryDirectory() as t:
        DOC.parent.mkdir(parents=True, exist_ok=True)
        DOC.write_text(render_doc(Path(t)))
    print(f"wrote {DOC}")  # noqa: T201
