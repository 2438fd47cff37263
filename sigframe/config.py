"""Pipeline configs: YAML in, validated typed objects out.

A config has one section per stage, each ``{name: ..., params: {...}}``, plus a
``run`` section::

    venue:   {name: image, params: {path: examples/venues/scene2.png}}
    route:   {name: tsp, params: {gamma_map: 150}}
    run:     {seed: 0, max_sim_time_s: 600}

Each section's ``params`` are validated against the ``Params`` model of the
plugin it names (extra keys forbidden). ``--set dotted.key=value`` overrides go
into the same tree before validation. Every error names the file, the YAML line
where there is one, the dotted path and the reason.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model

from .errors import ConfigError
from .rectify import WallViewParams
from .registry import ComponentInfo, ComponentRegistry, Kind, Params, default_registry
from .signage import VIEWS_KEPT
from .types import RobotSpec


class ComponentSpec(BaseModel):
    """One stage's choice: the plugin's registered name and its params."""

    model_config = ConfigDict(extra="forbid")

    name: str = Field(min_length=1)
    params: dict[str, Any] = Field(default_factory=dict)


class RunSection(BaseModel):
    """Episode-level settings shared by every stage."""

    model_config = ConfigDict(extra="forbid")

    seed: int = Field(0, ge=0, le=2**32 - 1, description="seed of every random choice of the episode")
    max_sim_time_s: float = Field(600.0, gt=0, le=86400, description="the episode stops at this simulated time (s)")
    out_dir: Path | None = Field(None, description="where outputs go (the CLI's --out wins)")
    step_s: float = Field(1.0, gt=0, le=2.0, description="simulated seconds between observations (perception rate)")
    perception_period_s: float = Field(1.0, gt=0, le=60, description="simulated seconds between spotter runs")
    wall_views: WallViewParams | None = Field(
        None,
        description="also spot the frame's walls seen askew, rectified from depth to a head-on view (sigframe/"
        "rectify.py): a forward camera passes a corridor's signs 55 deg or more off their normal (null: the "
        "camera's image only)",
    )
    replan_s: float = Field(2.0, gt=0, le=60, description="fixed replanning period (paper: a fixed replan rate)")
    viewpoint_distance_m: float = Field(3.0, gt=0, le=20, description="viewpoints stand this far in front of a sign")
    viewpoint_min_score: float = Field(0.5, ge=-1, le=1, description="text instances scoring this much get a viewpoint")
    viewpoint_scores: Literal["candidates", "all_landmarks", "placed_near"] = Field(
        "candidates",
        description="the recognition score a text instance's viewpoint carries (s_v of Eq. 4): 'candidates', its "
        "best match among Eq. 1's candidates (the h-hop neighbours of the last landmark and those the aligned map "
        "puts near it: the paper); 'all_landmarks', when none of those passes gamma_recall, its best match among "
        "the venue map's landmarks not found yet too, so that a weak reading of a landmark the distorted map "
        "puts elsewhere still asks for a closer look; 'placed_near', the same among the landmarks not found "
        "that the aligned venue map puts within control.unfound_place_sigmas standard deviations of the sign "
        "(the best of many names' matches is no probability of one; where the map puts a name is evidence) "
        "(beyond the paper; only what Eq. 1 accepts is recognised either way)",
    )
    viewpoint_facing: Literal["view", "facade"] = Field(
        "view",
        description="where a viewpoint stands: along the mean direction its sign was read from (view), or along "
        "the normal of the wall the map shows it on (facade: head-on, for signs read only askew)",
    )
    confirm_score: float | None = Field(
        None,
        ge=-1,
        le=1,
        description="a sign recognised with this score needs no viewpoint (null: the recognizer's gamma_recall, "
        "i.e. every recognised landmark is done)",
    )
    stuck_limit: int = Field(15, ge=1, le=10_000, description="consecutive planning failures before stopping as stuck")
    unrestricted_accept: float | None = Field(
        0.85,
        ge=-1,
        le=1,
        description="accept a match outside the h-hop candidates at this score (null: Eq. 1 strictly)",
    )
    candidate_radius_m: float | None = Field(
        15.0,
        gt=0,
        le=500,
        description="once the venue map is aligned, landmarks predicted this close to a sign are "
        "candidates too (Eq. 1 'based on the robot's real-time location'; null: h-hop only)",
    )
    subgoal_candidate_sigmas: float | None = Field(
        None,
        gt=0,
        le=100,
        description="the next landmark g, the one the robot is steering to, is a candidate too at a sign within "
        "this many of its standard deviations of where the aligned venue map puts it (at least "
        "candidate_radius_m): the route may go on to a landmark that is no h-hop neighbour of tau_{t-1} (one "
        "passed over, a replanned route), and a loosely aligned map puts it farther from its sign than "
        "candidate_radius_m (beyond the paper; null: only h-hop neighbours and candidate_radius_m)",
    )
    route_from: Literal["last_recognised", "last_found", "robot"] = Field(
        "last_recognised",
        description="the landmark the route goes on from to the next landmark g: 'last_recognised', tau_{t-1} "
        "of Eq. 1, which a found landmark read again becomes (the paper); 'last_found', the landmark found "
        "last, so that reading again two found signs near each other does not swing g between the two ways "
        "the route goes on from them; 'robot', the robot's own place, g the first of the shortest open path "
        "from it over the landmarks left (its first leg to where the aligned map puts each), chosen again as "
        "landmarks are found or passed over, so a robot that searched far from the last one found for a "
        "landmark it passed over goes on from where it is (beyond the paper; Eq. 1's candidates stay "
        "tau_{t-1}'s either way)",
    )
    subgoal_patience_s: float | None = Field(
        60.0,
        gt=0,
        le=86400,
        description="a next landmark not recognised this long after the robot came within control.subgoal_near_m of "
        "where the aligned map puts it is passed over until the rest of the route is done (null: never)",
    )
    subgoal_budget_factor: float | None = Field(
        None,
        gt=0,
        le=1000,
        description="a next landmark g not recognised after pulling the robot this many times the drive to it "
        "(at v_max, from where the robot was when g became it; at least control.subgoal_budget_min_s) is passed "
        "over as by subgoal_patience_s: one the robot cannot get near or cannot read does not hold the search "
        "(beyond the paper; null: never)",
    )
    subgoal_search_sigmas: float | None = Field(
        None,
        gt=0,
        le=100,
        description="once the walls where g's sign is looked for (its place, or the facade nearest to it: "
        "control.place_facade_m) have been seen without it (the share of subgoal_retire_seen), Eq. 3 steers to "
        "where its sign is most likely among the places not looked at yet: of the walls beside free space the "
        "camera has not seen (stretches of at least control.search_min_frontage_m) and the frontiers within "
        "this many of g's standard deviations (at least control.subgoal_seen_radius_m), the one nearest to g; "
        "g itself when none is there. A big shop's sign may face another side of its block than the one "
        "nearest to its place: the search goes round (beyond the paper; null: Eq. 3 steers to g)",
    )
    subgoal_budget_search_sigmas: float | None = Field(
        None,
        gt=0,
        le=100,
        description="with subgoal_budget_factor, the time given to g covers the search of where it may be too: "
        "the drive counted is the one to g plus this many of g's standard deviations (its current one), so a "
        "loosely placed g, whose sign may hang on a facade of its block far from the place, is not passed over "
        "while the robot looks at the nearest side only (beyond the paper; null: the drive to g alone)",
    )
    subgoal_retire_seen: float | None = Field(
        None,
        gt=0,
        le=1,
        description="retire the next landmark once this share of the walls within control.subgoal_seen_radius_m "
        "of its predicted place has been in the camera's view (control.read_range_m) and no sign of it was "
        "read; it comes back when the alignment moves its place by more than that radius (null: never)",
    )
    retired_widen: float | None = Field(
        None,
        gt=1,
        le=10,
        description="once the route has no landmark left to go to but landmarks retired by their seen place "
        "(run.subgoal_retire_seen) are not found, they come back as g with the radius their walls are looked at "
        "in (control.subgoal_seen_radius_m) times this, up to control.retired_max_radius_m: a sign passed "
        "edge-on beside a place predicted a few metres off is looked at head-on before the search ends (beyond "
        "the paper; null: they stay retired unless the alignment moves them)",
    )
    subgoal_retire_max_std_m: float | None = Field(
        None,
        gt=0,
        le=1000,
        description="retire g by its seen place (run.subgoal_retire_seen) only while the alignment puts it to "
        "within this standard deviation (m): looking round a place says nothing of a landmark the map puts "
        "there loosely; it is still passed over by run.subgoal_patience_s (null: whatever the deviation)",
    )
    revisit_min_score: float | None = Field(
        None,
        ge=-1,
        le=1,
        description="once no frontier is left, text instances scoring this much (below viewpoint_min_score) get "
        "viewpoints too: seen-but-unread signs are looked at again before the search ends explored (null: never)",
    )
    predicted_viewpoint_score: float | None = Field(
        None,
        ge=0,
        le=1,
        description="s_v of a viewpoint facing the wall nearest to where the aligned venue map puts the next "
        "landmark g (and, once no frontier is left, every landmark not found yet), once that wall is mapped: "
        "the venue map exploited like a sign candidate; g is retired once it was looked at from there and "
        "not read (beyond the paper; null: no such viewpoints)",
    )
    facade_viewpoint_score: float | None = Field(
        None,
        ge=0,
        le=1,
        description="once no frontier is left, s_v of viewpoints head-on to every stretch of wall beside free space "
        "the camera has not seen (within control.read_range_m and control.read_max_incidence_deg): the map is "
        "explored, its signs may not be, so the search ends explored only once they are looked at (beyond the "
        "paper; null: it ends when the frontiers do)",
    )
    subgoal_facade_score: float | None = Field(
        None,
        ge=0,
        le=1,
        description="s_v of viewpoints head-on to the walls the camera has not seen within "
        "control.subgoal_seen_radius_m of the next landmark's predicted place g: where its sign would hang "
        "(beyond the paper; null: none)",
    )
    subgoal_max_std_m: float | None = Field(
        None,
        gt=0,
        le=1000,
        description="steer toward the next landmark (Eq. 3) only when the aligned map puts it within "
        "this standard deviation (alignment.prediction_std), else explore by information gain; null, the "
        "default: always (10 m cost scene2 signs in the README's sweep)",
    )
    restore_dropped: bool = Field(
        False,
        description="keep fitting the landmarks the alignment dropped as false recognitions; one comes back when "
        "a fit that judges it (enough landmarks agree) has it agree with three or more found ones (beyond the "
        "paper; false: a dropped landmark stays dropped)",
    )
    anchor_min_score: float | None = Field(
        None,
        ge=0,
        le=1,
        description="a landmark recognised below this score is tentative until a view scores it this high: it "
        "neither enters the venue map's alignment nor counts as found on the route, so a weak match of an "
        "off-map shop's sign cannot steer g (with two landmarks the fit is exact and nothing can judge it) "
        "(beyond the paper; null: every recognised landmark anchors the map). Pair it with run.confirm_score "
        "so tentative signs get a viewpoint for a closer look",
    )
    landmark_sigma_m: float = Field(
        3.0,
        gt=0,
        le=100,
        description="how far a recognised sign's position is taken to be from where the venue map's "
        "distorted similarity puts it (the floor of the fit's rms in subgoal_max_std_m)",
    )
    recognition_min_views: int = Field(
        1,
        ge=1,
        le=VIEWS_KEPT,
        description="a text instance names a landmark (Eq. 1) only once it was seen in this many frames: a "
        "track is confirmed before it is believed, so one glimpse of a fragment, split from the rest of its "
        "sign until the bank's next merge, cannot ground a landmark (beyond the paper; 1: every view counts)",
    )
    switch_margin: float = Field(1.0, ge=0, le=100, description="a new goal must beat the current one by this utility")
    safety_margin_m: float = Field(
        0.25, ge=0, le=2, description="paths keep this much more than the robot radius from walls"
    )


class ControlSection(BaseModel):
    """How the agent keeps, gives up and replaces goals and gets unstuck (the loop of Algorithm 1, lines 13-14).

    The paper leaves these to the implementation; each is a named setting here
    so an experiment can state and vary it.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    goal_reached_m: float = Field(0.6, gt=0, le=5, description="a goal this close to the robot is reached")
    goal_kept_m: float = Field(
        2.0, gt=0, le=20, description="a frontier goal stays valid while a detected frontier is this close to it"
    )
    bump_limit: int = Field(3, ge=1, le=100, description="consecutive bumps on the way before the goal is set aside")
    bump_set_aside_s: float = Field(30.0, ge=0, le=3600, description="how long a goal blocked by bumps is set aside")
    set_aside_radius_m: float = Field(
        1.5, gt=0, le=20, description="frontiers this close to a set-aside goal are skipped"
    )
    goal_timeout_min_s: float = Field(30.0, gt=0, le=3600, description="a goal is always given this long")
    goal_timeout_factor: float = Field(
        3.0, ge=1, le=100, description="... or this many times the time to drive to it at v_max, if longer"
    )
    give_up_set_aside_s: float = Field(
        60.0, ge=0, le=3600, description="how long a timed-out or unreachable goal is set aside"
    )
    recovery_omega: float = Field(
        0.6, gt=0, le=10, description="turn rate (rad/s) in place, to see more, when there is no goal or path"
    )
    backoff_after_bumps: int | None = Field(
        None,
        ge=1,
        le=1000,
        description="bumped steps in a row, whatever the goal, after which the robot backs straight up for "
        "backoff_s: a robot touching the wall it faces is blocked for every path the follower drives forward "
        "along (None: never)",
    )
    backoff_heading: Literal["reverse", "open"] = Field(
        "reverse",
        description="which way a wedged robot backs off: reverse, straight back from the way it faces; open, along "
        "the heading of the map's most open line out (turning first, driving forwards or backwards, whichever "
        "turns less), for a robot pressed into a corner that straight back is blocked too",
    )
    backoff_s: float = Field(2.0, gt=0, le=60, description="how long a backing-up lasts (simulated seconds)")
    backoff_speed: float = Field(0.2, gt=0, le=5, description="backing-up speed (m/s), and retracing speed")
    retrace_after_backoffs: int | None = Field(
        None,
        ge=1,
        le=100,
        description="back-offs within retrace_window_s and 1 m of each other after which the robot drives back "
        "along its own track for retrace_m instead: a pocket entered through a neck the map draws a little "
        "off is left the way it was entered, which was free (beyond the paper; None: never)",
    )
    retrace_window_s: float = Field(60.0, gt=0, le=3600, description="how recent the back-offs that call for a retrace")
    retrace_m: float = Field(5.0, gt=0, le=100, description="how far back along its track a retrace drives (m)")
    stuck_min_s: float = Field(
        120.0,
        ge=0,
        le=86400,
        description="planning failures end the episode as stuck only after failing this long: longer than a "
        "pedestrian standing in a passage, and than give_up_set_aside_s, so set-aside goals are tried again",
    )
    tight_margin_m: float | None = Field(
        0.05,
        ge=0,
        le=2,
        description="a goal with no path at run.safety_margin_m is planned again keeping only this much more than "
        "the robot radius from walls (narrow passages, noisy walls); null: never",
    )
    read_range_m: float = Field(
        8.0,
        gt=0,
        le=100,
        description="walls the camera saw from within this range count as looked at (run.subgoal_retire_seen)",
    )
    read_max_incidence_deg: float | None = Field(
        None,
        gt=0,
        le=90,
        description="walls count as looked at only when the camera's ray met them within this angle of their "
        "normal: a sign passed edge-on along a corridor was not read (null: at any angle)",
    )
    facade_spacing_m: float = Field(
        4.0,
        gt=0.5,
        le=50,
        description="one facade viewpoint (run.facade_viewpoint_score, run.subgoal_facade_score) per square of "
        "this side holding unseen wall: the camera's 70 deg from 3 m in front covers about 4 m of it head-on",
    )
    facade_place_gain: float = Field(
        2.0,
        ge=0,
        le=100,
        description="a facade viewpoint made once no frontier is left scores run.facade_viewpoint_score times "
        "1 + this x exp(-d^2 / 2 sigma^2), d: its distance to where the aligned venue map puts a landmark not "
        "found yet, sigma: that place's standard deviation (at least subgoal_seen_radius_m): the venue map "
        "says which walls to look at first",
    )
    unfound_place_sigmas: float = Field(
        2.0,
        gt=0,
        le=10,
        description="run.viewpoint_scores 'placed_near': a sign's match with a landmark not found yet counts when "
        "the sign is within this many standard deviations (at least subgoal_seen_radius_m each) of where the "
        "aligned venue map puts the landmark",
    )
    subgoal_seen_radius_m: float = Field(
        5.0,
        gt=0,
        le=100,
        description="the walls within this of the next landmark's predicted place are where its sign would be",
    )
    retired_max_radius_m: float = Field(
        20.0,
        gt=0,
        le=500,
        description="the widest radius a retired landmark's walls are looked at in once it comes back "
        "(run.retired_widen); retired at it, it stays retired",
    )
    place_facade_m: float | None = Field(
        None,
        gt=0,
        le=500,
        description="a shop's place on the venue map lies in its block, and a large shop's far from its facade: "
        "when no wall beside free space is mapped within subgoal_seen_radius_m of g's predicted place but one "
        "is within this, and no frontier is nearer to g than that wall plus subgoal_seen_radius_m, g's walls "
        "(run.subgoal_retire_seen, run.subgoal_facade_score) are those around that wall, the facade the robot "
        "can look at (null: always around g, which a place deep in its block never lets be seen)",
    )
    place_facade_walled_in: bool = Field(
        False,
        description="the facade nearest to g stands in for it (control.place_facade_m) only where g lies in "
        "unknown space that no frontier of the planner's leads into (OccupancyGrid.walled_in, gaps under 1 m "
        "closed): the inside of a block, not unexplored space that a frontier farther away leads into, where the "
        "nearest mapped wall can be the far side of another corridor (beyond the paper; false: only the "
        "frontiers within that wall's distance plus subgoal_seen_radius_m keep g)",
    )
    face_tolerance_deg: float = Field(
        10.0,
        gt=0,
        le=180,
        description="a reached viewpoint is looked at once the robot faces its sign within this; it turns in "
        "place until then (at most one full turn)",
    )
    predicted_place_radius_m: float = Field(
        8.0,
        gt=0,
        le=100,
        description="a predicted-place viewpoint (run.predicted_viewpoint_score) faces a wall mapped within this "
        "of the landmark's predicted place (a shop's place on the venue map may lie deep in its block)",
    )
    subgoal_seen_min_walls_m: float = Field(
        2.0,
        gt=0,
        le=1000,
        description="a predicted place with less wall mapped around it than this (m of wall cells) is not seen yet",
    )
    search_min_frontage_m: float = Field(
        2.0,
        gt=0,
        le=100,
        description="run.subgoal_search_sigmas: an unseen stretch of wall shorter than this (m of wall cells, "
        "connected) is a gap between seen ones, not a side still to look at",
    )
    subgoal_budget_spares_approach: bool = Field(
        False,
        description="run.subgoal_budget_factor's time for g does not run out while the robot's goal is a "
        "viewpoint facing a wall where g's sign is looked for (within its seen radius plus "
        "run.viewpoint_distance_m), up to twice that time: a budget spent mostly before those walls were mapped "
        "otherwise passes g over metres short of the viewpoint that would read it (beyond the paper; false: "
        "the budget is kept wherever the robot is)",
    )
    subgoal_budget_min_s: float = Field(
        120.0, gt=0, le=86400, description="the least time run.subgoal_budget_factor gives a next landmark"
    )
    subgoal_near_m: float = Field(
        8.0,
        gt=0,
        le=100,
        description="within this of the next landmark's predicted place, run.subgoal_patience_s counts",
    )
    found_nearby_m: float = Field(
        6.0,
        ge=0,
        le=100,
        description="a weak match of a found landmark this close to it is another view of it: no viewpoint",
    )


PipelineConfigModel: type[BaseModel] = create_model(  # one optional section per Kind
    "PipelineConfigModel",
    __config__=ConfigDict(extra="forbid"),
    run=(RunSection, Field(default_factory=RunSection)),
    control=(ControlSection, Field(default_factory=ControlSection)),
    **{kind.value: (ComponentSpec | None, None) for kind in Kind},
)


@dataclass(frozen=True)
class ResolvedComponent:
    """A config section bound to its registered class and validated params."""

    info: ComponentInfo
    params: Params

    def build(self, robot: RobotSpec | None = None) -> Any:
        """Instantiate the component (nerfstudio-style: the config builds its target) for ``robot``."""
        return self.info.cls(self.params, robot=robot)


@dataclass(frozen=True)
class PipelineConfig:
    """A validated config: the components chosen for each present stage and ``run``."""

    source: str
    data: dict[str, Any]  # the tree after overrides, as validated
    components: Mapping[Kind, ResolvedComponent]
    run: RunSection
    control: ControlSection = field(default_factory=ControlSection)

    def component(self, kind: Kind | str) -> ResolvedComponent:
        kind = Kind(kind)
        try:
            return self.components[kind]
        except KeyError:
            raise ConfigError(
                f"{self.source}: {kind.value}: section missing; this command needs a "
                f"'{kind.value}: {{name: ..., params: {{...}}}}' section"
            ) from None

    def to_yaml(self) -> str:
        """The fully resolved config (defaults filled in), for reproducible outputs."""
        out: dict[str, Any] = {}
        for kind, comp in self.components.items():
            out[kind.value] = {"name": comp.info.name, "params": comp.params.model_dump(mode="json")}
        out["run"] = self.run.model_dump(mode="json")
        out["control"] = self.control.model_dump(mode="json")
        return yaml.safe_dump(out, sort_keys=False, allow_unicode=True)


# ---------------------------------------------------------------- loading

Locations = dict[tuple[str, ...], str]  # dotted path -> "file:line" or "--set ..."


def read_yaml(path: str | Path, _chain: tuple[Path, ...] = ()) -> tuple[dict[str, Any], Locations]:
    """Read a YAML mapping and the source line of every key in it.

    A top-level ``base: OTHER.yaml`` (relative to this file) is read first and
    this file's keys are merged over it; a section that names another plugin
    replaces the base's section whole, since its params belong to the old one.
    """
    path = Path(path)
    if path.resolve() in _chain:
        raise ConfigError(f"{path}: `base` chain loops back: {' -> '.join(map(str, (*_chain, path)))}")
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such config file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise ConfigError(f"{path}: cannot read config: {err}") from None
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"{path}:{mark.line + 1}" if mark is not None else str(path)
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        raise ConfigError(f"{where}: malformed YAML: {problem}") from None
    if data is None:
        raise ConfigError(f"{path}: config is empty")
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: config must be a mapping of sections, got {type(data).__name__}")
    locations: Locations = {}
    _collect_locations(node, (), str(path), locations)
    base = data.pop("base", None)
    if base is None:
        return data, locations
    if not isinstance(base, str):
        raise ConfigError(f"{locations[('base',)]}: base: must be a path to another config, got {base!r}")
    base_data, base_locations = read_yaml(path.parent / base, (*_chain, path.resolve()))
    locations.pop(("base",), None)
    return _merge_over(base_data, data), {**base_locations, **locations}


def _merge_over(base: dict[str, Any], top: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in top.items():
        old = out.get(key)
        same_plugin = not (
            isinstance(value, dict) and isinstance(old, dict) and "name" in value and value["name"] != old.get("name")
        )
        if isinstance(value, dict) and isinstance(old, dict) and same_plugin:
            out[key] = _merge_over(old, value)
        else:
            out[key] = value
    return out


def _collect_locations(node: yaml.Node, prefix: tuple[str, ...], src: str, out: Locations) -> None:
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = prefix + (str(key_node.value),)
            out[key] = f"{src}:{key_node.start_mark.line + 1}"
            _collect_locations(value_node, key, src, out)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            key = prefix + (str(i),)
            out[key] = f"{src}:{item.start_mark.line + 1}"
            _collect_locations(item, key, src, out)


def apply_overrides(
    data: dict[str, Any], overrides: Iterable[str], locations: Locations | None = None
) -> dict[str, Any]:
    """Return a copy of ``data`` with each ``dotted.key=value`` override set.

    Values are parsed as YAML scalars/flow collections (``3`` is an int, ``[1, 2]``
    a list, ``null`` None); quote a value to keep it a string.
    """
    out = _deep_copy(data)
    for item in overrides:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ConfigError(f"--set {item!r}: expected dotted.key=value")
        parts = key.split(".")
        if any(not p for p in parts):
            raise ConfigError(f"--set {item!r}: empty component in key {key!r}")
        try:
            value = yaml.safe_load(raw) if raw.strip() else ""
        except yaml.YAMLError as err:
            raise ConfigError(f"--set {item!r}: value is not valid YAML: {err}") from None
        node = out
        for depth, part in enumerate(parts[:-1]):
            child = node.get(part)
            if child is None:
                child = node[part] = {}
            if not isinstance(child, dict):
                at = ".".join(parts[: depth + 1])
                raise ConfigError(f"--set {item!r}: {at} is a {type(child).__name__}, not a section")
            node = child
        node[parts[-1]] = value
        if locations is not None:
            locations[tuple(parts)] = f"--set {key}"
    return out


def resolve_config(
    data: dict[str, Any],
    registry: ComponentRegistry | None = None,
    source: str = "<config>",
    locations: Locations | None = None,
) -> PipelineConfig:
    """Validate a config tree against the registry; all problems reported at once."""
    registry = registry or default_registry()
    locations = locations or {}
    problems: list[str] = []
    try:
        model = PipelineConfigModel.model_validate(data)
    except ValidationError as err:
        problems.extend(_format_errors(err, (), source, locations, PipelineConfigModel))
        raise ConfigError("\n".join(problems)) from None

    components: dict[Kind, ResolvedComponent] = {}
    for kind in Kind:
        spec: ComponentSpec | None = getattr(model, kind.value)
        if spec is None:
            continue
        name_path = (kind.value, "name")
        try:
            info = registry.get(kind, spec.name, where=_where(name_path, source, locations))
        except Exception as err:  # PluginError: message already names the place
            problems.append(str(err))
            continue
        try:
            params = info.cls.Params.model_validate(spec.params)
        except ValidationError as err:
            problems.extend(_format_errors(err, (kind.value, "params"), source, locations, info.cls.Params))
            continue
        components[kind] = ResolvedComponent(info, params)
    if problems:
        raise ConfigError("\n".join(problems))
    return PipelineConfig(source=source, data=data, components=components, run=model.run, control=model.control)


def load_config(
    path: str | Path,
    overrides: Iterable[str] = (),
    registry: ComponentRegistry | None = None,
) -> PipelineConfig:
    """Read, override and validate a YAML config file."""
    data, locations = read_yaml(path)
    data = apply_overrides(data, overrides, locations)
    return resolve_config(data, registry, str(path), locations)


# ---------------------------------------------------------------- error text


def _where(path: tuple[str, ...], source: str, locations: Locations) -> str:
    dotted = ".".join(path)
    for n in range(len(path), 0, -1):  # the nearest key that has a line
        if path[:n] in locations:
            return f"{locations[path[:n]]}: {dotted}"
    return f"{source}: {dotted}"


def _format_errors(
    err: ValidationError,
    prefix: tuple[str, ...],
    source: str,
    locations: Locations,
    model: type[BaseModel],
) -> list[str]:
    lines = []
    for e in err.errors():
        loc = prefix + tuple(str(p) for p in e["loc"])
        if e["type"] == "extra_forbidden":
            allowed = _allowed_keys(model, tuple(str(p) for p in e["loc"][:-1]))
            reason = "unknown key" + (f"; allowed: {', '.join(allowed)}" if allowed else "")
        elif e["type"] == "missing":
            reason = "required but missing"
        else:
            reason = e["msg"]
            if "input" in e and not isinstance(e["input"], (dict, list)):
                reason += f" (got {e['input']!r})"
        lines.append(f"{_where(loc, source, locations)}: {reason}")
    return lines


def _allowed_keys(model: type[BaseModel], loc: tuple[str, ...]) -> list[str]:
    for part in loc:  # walk into nested models where the annotation is one
        field = model.model_fields.get(part)
        ann = getattr(field, "annotation", None)
        candidates = [ann, *getattr(ann, "__args__", ())]
        nested = [c for c in candidates if isinstance(c, type) and issubclass(c, BaseModel)]
        if not nested:
            return []
        model = nested[0]
    return list(model.model_fields)


def _deep_copy(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _deep_copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_deep_copy(v) for v in value]
    return value
