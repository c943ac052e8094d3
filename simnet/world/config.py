"""Scenario section ``world``: a discriminated union on ``kind``.

- ``walkers`` — random-waypoint walking of a fixed number of people in a rectangle;
- ``walkway`` — a map of corridors between named points; people arrive at entry points by
  Poisson processes, walk along the corridors to a goal (an exit) and leave. Cameras placed
  along different corridors have non-overlapping views (the DukeMTMC-like setting);
- ``dataset`` — replay of a recorded dataset (MOTChallenge, multi-camera folders, DukeMTMC
  ``trainval.mat``, generic CSV): positions and boxes come from the files.

Every kind carries ``appearance`` (what identities look like, shared by all cameras).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from simnet.configbase import Section


class SpeedConfig(Section):
    """Walking speed distribution (normal, truncated to [min, max]), m/s."""

    mean: float = Field(1.3, gt=0)
    std: float = Field(0.25, ge=0)
    min: float = Field(0.3, gt=0)
    max: float = Field(2.5, gt=0)

    @model_validator(mode="after")
    def _ordered(self) -> SpeedConfig:
        if not self.min <= self.mean <= self.max:
            raise ValueError(f"need min <= mean <= max, got {self.min}, {self.mean}, {self.max}")
        return self


class SteeringConfig(Section):
    """How walkers steer: velocity relaxation, turn rate, optional collision avoidance."""

    relaxation: float = Field(0.5, gt=0, description="time to adapt to the desired velocity, s")
    max_turn_rate: float = Field(
        180.0, gt=0, description="fastest change of facing direction, degrees/s"
    )
    avoidance: bool = Field(False, description="repel walkers that come close (social force)")
    avoidance_strength: float = Field(2.0, ge=0, description="repulsion at contact, m/s^2")
    avoidance_range: float = Field(0.5, gt=0, description="decay length of the repulsion, m")
    avoidance_cutoff: float = Field(4.0, gt=0, description="ignore walkers farther than this, m")
    avoidance_horizon: float = Field(
        2.0, ge=0, description="look-ahead for the predicted closest approach, s"
    )


class IdentityAppearanceConfig(Section):
    """What identities look like (shared by every camera); see simnet.sensing.appearance.

    ``preset`` names a calibrated parameter set (:data:`simnet.sensing.calibrated.PRESETS`):
    it fills every key of this section that the scenario does not give (and the sensors'
    ``appearance.noise`` and the pose-estimator errors of their ``keypoints``); keys given
    beside it override the preset's.
    """

    preset: Literal["pets-cnn", "colour-hist"] | None = Field(
        None, description="calibrated parameter set (null = the values below, hand-set)"
    )
    n_facets: int = Field(8, ge=1, description="viewing directions with their own embedding")
    orientation_strength: float = Field(
        0.5, ge=0, description="how much the viewing angle changes the look (0 = none)"
    )
    separability: float = Field(1.0, ge=0, description="identity spread relative to the mean")
    mirror_symmetric: bool = Field(
        True, description="left and right profiles look the same (facets over back→front)"
    )
    drift: float = Field(
        0.0, ge=0, description="temporally correlated look drift relative to the mean (0 = none)"
    )
    drift_time: float = Field(
        5.0, gt=0, description="correlation time of the drift (exponential covariance), s"
    )
    effective_dim: float | None = Field(
        None,
        gt=1,
        description="participation ratio of the spectrum of drift, noise and camera shift; "
        "null = isotropic; at most sensors[i].detector.feature_dim",
    )
    identity_dim: float | None = Field(
        None,
        gt=1,
        description="participation ratio of the identity/facet spectrum; null = effective_dim",
    )
    lookalike_clusters: int = Field(
        0, ge=0, description="look-alike clusters of identities (0 = none)"
    )
    lookalike_share: float = Field(
        0.0, ge=0, lt=1, description="share of an identity's spread its cluster centre gives"
    )
    occlusion_mix: float = Field(
        0.0, ge=0, description="a box covered by c mixes in min(1, this * c) of the occluder's look"
    )
    lookalike_sway: float = Field(
        0.0,
        ge=0,
        description="time-correlated sway of a person's own (within-cluster) identity part, "
        "which makes their variation point at their look-alikes (0 = none)",
    )
    jitter: float = Field(
        0.0,
        ge=0,
        description="fast look drift relative to the mean (pose, gait, framing; 0 = none)",
    )
    jitter_time: float = Field(0.5, gt=0, description="correlation time of the jitter, s")

    @model_validator(mode="before")
    @classmethod
    def _fill_from_preset(cls, data: object) -> object:
        """Keys the scenario leaves out come from the named preset."""
        if not isinstance(data, dict) or data.get("preset") is None:
            return data
        from simnet.sensing.calibrated import PRESET_WORLD_KEYS, PRESETS

        preset = PRESETS.get(str(data["preset"]))
        if preset is None:
            return data  # the Literal check reports it
        return {**{k: preset[k] for k in PRESET_WORLD_KEYS}, **data}


class SyntheticWorldConfig(Section):
    """Fields shared by the synthetic worlds (walkers, walkway)."""

    speed: SpeedConfig = SpeedConfig()
    height: tuple[float, float] = Field((1.75, 0.08), description="body height mean, std, m")
    width: tuple[float, float] = Field((0.5, 0.05), description="body width mean, std, m")
    steering: SteeringConfig = SteeringConfig()
    dt: float = Field(0.04, gt=0, le=1.0, description="internal integration step, s")
    appearance: IdentityAppearanceConfig = IdentityAppearanceConfig()


class WalkersWorldConfig(SyntheticWorldConfig):
    """Random-waypoint walkers in a rectangle."""

    kind: Literal["walkers"] = "walkers"
    region: tuple[float, float, float, float] = Field(
        (0.0, 0.0, 40.0, 30.0), description="xmin, ymin, xmax, ymax of the walkable area, m"
    )
    n_walkers: int = Field(20, ge=0, description="people present at any time")
    pause: tuple[float, float] = Field(
        (0.0, 2.0), description="pause at each waypoint, uniform between min and max, s"
    )

    @model_validator(mode="after")
    def _region(self) -> WalkersWorldConfig:
        x0, y0, x1, y1 = self.region
        if not (x1 > x0 and y1 > y0):
            raise ValueError(f"region must have xmax > xmin and ymax > ymin, got {self.region}")
        if not 0 <= self.pause[0] <= self.pause[1]:
            raise ValueError(f"pause must satisfy 0 <= min <= max, got {self.pause}")
        return self


class CorridorConfig(Section):
    """A straight walkway between two named points."""

    a: str = Field(min_length=1, description="one end (a point name)")
    b: str = Field(min_length=1, description="other end (a point name)")
    width: float = Field(3.0, gt=0, description="walkable width, m")


class EntryConfig(Section):
    """An entry point with its Poisson arrival rate."""

    point: str = Field(min_length=1)
    rate: float = Field(0.1, ge=0, description="arrivals per second")


def _campus_points() -> dict[str, tuple[float, float]]:
    return {
        "west": (0.0, 20.0),
        "j1": (25.0, 20.0),
        "j2": (60.0, 20.0),
        "east": (90.0, 20.0),
        "north1": (25.0, 50.0),
        "south1": (25.0, -10.0),
        "north2": (60.0, 50.0),
        "south2": (60.0, -10.0),
    }


def _campus_corridors() -> list[CorridorConfig]:
    pairs = [
        ("west", "j1"),
        ("j1", "j2"),
        ("j2", "east"),
        ("j1", "north1"),
        ("j1", "south1"),
        ("j2", "north2"),
        ("j2", "south2"),
    ]
    return [CorridorConfig(a=a, b=b, width=4.0) for a, b in pairs]


def _campus_entries() -> list[EntryConfig]:
    names = ["west", "east", "north1", "south1", "north2", "south2"]
    return [EntryConfig(point=p, rate=0.05) for p in names]


class WalkwayWorldConfig(SyntheticWorldConfig):
    """People arriving at entries, walking corridors to a goal, leaving (Duke-like).

    The default map is a campus: an east-west walkway with two crossing north-south walkways
    (8 points, 7 corridors, 6 entries/exits).
    """

    kind: Literal["walkway"] = "walkway"
    points: dict[str, tuple[float, float]] = Field(
        default_factory=_campus_points, description="named map points (x, y), m"
    )
    corridors: list[CorridorConfig] = Field(default_factory=_campus_corridors, min_length=1)
    entries: list[EntryConfig] = Field(default_factory=_campus_entries, min_length=1)
    exits: list[str] | None = Field(
        None, description="goal points people leave at; default: every entry point"
    )
    lane_spread: float = Field(
        0.8, ge=0, le=1, description="lateral offsets span this fraction of a corridor's width"
    )
    warm_up: float = Field(60.0, ge=0, description="simulated time before t=0 to fill the map, s")
    max_people: int = Field(500, ge=1, description="arrivals beyond this many present are dropped")

    @model_validator(mode="after")
    def _names(self) -> WalkwayWorldConfig:
        known = set(self.points)
        used = [c.a for c in self.corridors] + [c.b for c in self.corridors]
        used += [e.point for e in self.entries] + list(self.exits or [])
        unknown = sorted({n for n in used if n not in known})
        if unknown:
            raise ValueError(f"unknown map point(s) {unknown}; known: {sorted(known)}")
        return self


class CsvColumnsConfig(Section):
    """Column names of a generic CSV track file (one row per box)."""

    frame: str = "frame"
    id: str = "id"
    left: str = "left"
    top: str = "top"
    width: str = "width"
    height: str = "height"
    x: str | None = Field(None, description="world x column, m (optional)")
    y: str | None = Field(None, description="world y column, m (optional)")
    camera: str | None = Field(None, description="camera column for multi-camera files")
    score: str | None = Field(None, description="detector score column (detection files)")


class DatasetWorldConfig(Section):
    """Replay of a recorded dataset; see :mod:`simnet.datasets` for the layouts.

    ``sequence`` is resolved under the data root: ``root`` if given (relative paths against
    the scenario's folder, ``$VARS`` expanded), else ``$SIMNET_DATA``, else
    ``<repo>/../shared/data``. Examples: ``sequence: mot15/TUD-Stadtmitte`` (format ``mot``),
    ``sequence: duke/trainval.mat`` (format ``duke``), ``sequence: mycams`` (format
    ``multicam``: one MOTChallenge folder per camera, global ids), ``sequence: tracks.csv``
    (format ``csv``).
    """

    kind: Literal["dataset"] = "dataset"
    format: Literal["mot", "multicam", "duke", "csv"] = "mot"
    root: str | None = Field(None, description="data root; default $SIMNET_DATA")
    sequence: str = Field(min_length=1, description="path under the data root")
    flavour: Literal["auto", "mot15", "mot16", "mot17"] = Field(
        "auto", description="MOTChallenge column semantics; auto = from the path"
    )
    detections: str | None = Field(
        None, description="detection file of the csv format (same columns plus score)"
    )
    fps: float | None = Field(
        None, gt=0, description="frame rate; required for csv, else overrides the recording's"
    )
    image_size: tuple[int, int] | None = Field(
        None, description="width, height px (csv only, required there)"
    )
    columns: CsvColumnsConfig = CsvColumnsConfig()
    duke_cameras: list[int] | None = Field(
        None,
        description=(
            "Duke cameras to load (1-8); camera c is named `camera<c>` (`camera1` … `camera8`),"
            " the name a sensor gives as `source.camera`"
        ),
    )
    duke_frames: tuple[int, int] | None = Field(
        None, description="first and last global Duke frame to load"
    )
    heading_window: int = Field(
        5, ge=1, description="half window (frames) of the motion-based heading estimate"
    )
    assumed_hfov: float = Field(
        60.0, gt=0, lt=180, description="field of view assumed for image-plane headings, deg"
    )
    appearance: IdentityAppearanceConfig = IdentityAppearanceConfig()


WorldConfig = Annotated[
    WalkersWorldConfig | WalkwayWorldConfig | DatasetWorldConfig, Field(discriminator="kind")
]
"""The ``world`` section: use ``pydantic.TypeAdapter(WorldConfig)`` to validate a mapping."""
