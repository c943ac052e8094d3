"""The scenario format: a validated pydantic model of a scenario YAML file.

``load_scenario(path, overrides)`` returns a :class:`LoadedScenario` (the model plus
the folder relative paths resolve against). Every error is an
:class:`~simnet.errors.InputError` naming the file, line and key path, e.g.
``campus.yaml:14: sensors[1].camera.fps: must be greater than 0 (got 0)``.
"""

from __future__ import annotations

import copy
import difflib
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import Field, ValidationError, model_validator

from simnet.configbase import SafeName, Section
from simnet.errors import InputError
from simnet.fusion.config import FusionConfig
from simnet.network.config import NetworkConfig
from simnet.output_config import OutputConfig
from simnet.platform import PlatformConfig
from simnet.sensing.config import SensorConfig
from simnet.sensor_templates import TemplateError, expand_sensors, is_template, template_path
from simnet.validation_errors import first_error
from simnet.world.config import WorldConfig
from simnet.yamlsource import KeyPath, YamlSource, format_key, load_yaml, parse_value


class TrackerConfig(Section):
    """The per-node tracker, chosen by registry id."""

    id: str = Field("sort", description="registered tracker id (see `trackers.available_trackers`)")
    params: dict[str, Any] = Field(default_factory=dict, description="tracker parameters")
    frame: Literal["auto", "image", "ground"] = Field(
        "auto",
        description="image: boxes in pixels; ground: positions in metres from the estimated "
        "pose (docs/ground.md); auto: ground on moving platforms when the tracker has a "
        "ground variant, image otherwise",
    )

    def frame_for(self, platform: PlatformConfig) -> str:
        """The frame a node on ``platform`` tracks in."""
        if self.frame != "auto":
            return self.frame
        from trackers.registry import ground_trackers

        return "ground" if platform.moving and self.id in ground_trackers() else "image"


class Scenario(Section):
    """A complete simulation scenario."""

    name: SafeName = Field(
        min_length=1, description="scenario name (a safe file name: the run folder)"
    )
    description: str = Field("", description="free text")
    seed: int = Field(0, ge=0, description="the run's one random seed")
    duration: float = Field(gt=0, description="simulated time, s")
    world: WorldConfig = Field(default_factory=lambda: {"kind": "walkers"}, validate_default=True)
    sensors: list[SensorConfig] = Field(
        min_length=1,
        description="camera nodes: a list, or {count, id_format, template, placement} to "
        "generate count sensors from one template (simnet.sensor_templates)",
    )
    network: NetworkConfig = Field(default_factory=dict, validate_default=True)
    tracker: TrackerConfig = Field(default_factory=lambda: TrackerConfig())
    fusion: FusionConfig = Field(default_factory=dict, validate_default=True)
    output: OutputConfig = Field(default_factory=dict, validate_default=True)

    @model_validator(mode="after")
    def _preset_sensor_keys(self) -> Scenario:
        """A calibrated ``world.appearance.preset`` sets the sensors' unset appearance keys."""
        from simnet.sensing.calibrated import apply_sensor_preset

        apply_sensor_preset(self.world.appearance.preset, self.sensors)
        return self

    def resolved_yaml(self) -> str:
        """The scenario with every default filled in, as YAML text (libyaml's emitter when
        available: the same text as PyYAML's, ~10x faster for a 1000-sensor swarm)."""
        dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
        data = self.model_dump(mode="json")
        return yaml.dump(data, Dumper=dumper, sort_keys=False, allow_unicode=True)


@dataclass(frozen=True)
class LoadedScenario:
    """A validated scenario and the folder its relative paths resolve against."""

    scenario: Scenario
    file: Path
    base_dir: Path
    source: YamlSource | None = field(default=None, compare=False, repr=False)
    """The parsed file (key lines), for locating later errors; None when built in memory."""


# --- overrides ------------------------------------------------------------------------------


def parse_key_path(text: str) -> KeyPath:
    """``sensors[1].camera.fps`` → ``("sensors", 1, "camera", "fps")``."""
    path: list[str | int] = []
    for part in text.split("."):
        name, *indices = part.split("[")
        if name:
            path.append(name)
        elif not indices:
            raise ValueError(f"empty key in {text!r}")
        for idx in indices:
            if not idx.endswith("]") or not idx[:-1].lstrip("-").isdigit():
                raise ValueError(f"bad index in {text!r}")
            path.append(int(idx[:-1]))
    if not path:
        raise ValueError("empty key")
    return tuple(path)


def apply_override(
    data: dict[str, Any],
    assignment: str,
    file: Path,
    created: list[KeyPath] | None = None,
) -> KeyPath:
    """Apply one ``key.path=value`` (value parsed as YAML) to ``data`` in place.

    Missing mappings on the way are created; their key paths are appended to ``created``.
    """
    if "=" not in assignment:
        raise InputError(f"--set {assignment!r}: expected key.path=value", file)
    key, value_text = assignment.split("=", 1)
    try:
        path = parse_key_path(key.strip())
    except ValueError as exc:
        raise InputError(f"--set {assignment!r}: {exc}", file) from None
    try:
        value = parse_value(value_text)
    except InputError as exc:
        raise InputError(f"--set {key.strip()}: {exc.message}", file) from None
    node: Any = data
    for i, part in enumerate(path[:-1]):
        nxt = path[i + 1]
        if isinstance(part, int):
            if not isinstance(node, list) or not -len(node) <= part < len(node):
                raise InputError(f"--set {key}: no item {format_key(path[: i + 1])}", file)
            node = node[part]
        else:
            if not isinstance(node, dict):
                raise InputError(f"--set {key}: {format_key(path[:i])} is not a mapping", file)
            if part not in node or node[part] is None:
                node[part] = [] if isinstance(nxt, int) else {}
                if created is not None:
                    created.append(path[: i + 1])
            node = node[part]
    last = path[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or not -len(node) <= last < len(node):
            raise InputError(f"--set {key}: no item {format_key(path)}", file)
    elif not isinstance(node, dict):
        raise InputError(f"--set {key}: {format_key(path[:-1])} is not a mapping", file)
    node[last] = value
    return path


def _apply_all(data: dict[str, Any], overrides: list[str], file: Path) -> set[KeyPath]:
    """Apply ``--set`` overrides in order, inferring and switching ``kind`` where needed."""
    from simnet.kinds import infer_kind, switch_kind, value_at

    overridden: set[KeyPath] = set()
    for item in overrides:
        try:
            path = parse_key_path(item.split("=", 1)[0].strip())
        except ValueError:
            path = ()
        old = value_at(data, path[:-1]) if path[-1:] == ("kind",) else None
        old_kind = old.get("kind") if isinstance(old, dict) else None
        created: list[KeyPath] = []
        overridden.add(apply_override(data, item, file, created))
        created.append(path)  # a mapping given whole (``world={n_walkers: 3}``) may lack a kind
        infer_kind(Scenario, data, created)
        if old_kind is not None:
            switch_kind(Scenario, data, path, old_kind)
    return overridden


# --- loading --------------------------------------------------------------------------------


def load_scenario(file: str | Path, overrides: list[str] | None = None) -> LoadedScenario:
    """Read, override and validate a scenario file.

    Parameters
    ----------
    file : str or Path
        The scenario YAML.
    overrides : list of str, optional
        ``key.path=value`` assignments applied before validation (``--set``).

    Raises
    ------
    InputError
        For any problem, located by file, line and key path.
    """
    src = load_yaml(file, what="scenario")
    return validate_source(src, overrides or [])


def validate_source(src: YamlSource, overrides: list[str]) -> LoadedScenario:
    """Validate parsed YAML (see :func:`load_scenario`)."""
    if not isinstance(src.data, dict):
        got = type(src.data).__name__
        raise src.error((), f"a scenario must be a mapping of keys (got {_kind(got)})")
    data = copy.deepcopy(src.data) if overrides else src.data  # validation does not mutate
    overridden = _apply_all(data, overrides, src.file)
    templated = is_template(data.get("sensors"))
    if templated:
        seed = data.get("seed", 0)
        try:
            sensors = expand_sensors(data["sensors"], seed if isinstance(seed, int) else 0)
        except TemplateError as exc:
            raise _located(src, exc.path, str(exc), overridden) from None
        data = {**data, "sensors": sensors}
    where = template_path if templated else (lambda p: p)
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        path, message = first_error(exc, data, Scenario)
        if templated:  # one error per generated sensor is one error in the template
            message = _count_template_errors(exc, data, message)
        raise _located(src, where(path), message, overridden) from None
    located = _check_references(scenario)
    if located is not None:
        path, message = located
        raise _located(src, where(path), message, overridden)
    return LoadedScenario(scenario, src.file, src.file.resolve().parent, src)


def _count_template_errors(exc: ValidationError, data: dict[str, Any], message: str) -> str:
    """``message`` with its "(and n more errors)" counting distinct template keys."""
    from simnet.validation_errors import data_path

    base = re.sub(r" \(and \d+ more errors?\)$", "", message)
    paths = {template_path(data_path(tuple(e["loc"]), data)) for e in exc.errors()}
    more = len(paths) - 1
    return base if more < 1 else f"{base} (and {more} more error{'s' if more > 1 else ''})"


def _kind(type_name: str) -> str:
    return {"list": "a list", "str": "a string", "int": "a number", "float": "a number"}.get(
        type_name, type_name
    )


def _located(src: YamlSource, path: KeyPath, message: str, overridden: set[KeyPath]) -> InputError:
    for o in overridden:
        if path[: len(o)] == o:
            return InputError(message, src.file, None, f"--set {format_key(path)}")
    if path and (*path, "kind") in overridden:  # a bad kind given with --set x.kind=...
        return InputError(message, src.file, None, f"--set {format_key((*path, 'kind'))}")
    return src.error(path, message)


def _check_references(scenario: Scenario) -> tuple[KeyPath, str] | None:
    """Cross-field checks pydantic cannot express: unique ids, known nodes, known tracker."""
    seen: dict[str, int] = {}
    for i, sensor in enumerate(scenario.sensors):
        if sensor.id in seen:
            return ("sensors", i, "id"), (
                f"duplicate sensor id {sensor.id!r} (first used by sensors[{seen[sensor.id]}])"
            )
        seen[sensor.id] = i
    from simnet.network import config as network_config

    referenced = getattr(network_config, "referenced_nodes", lambda cfg: [])
    for key, node in referenced(scenario.network):
        if node not in seen:
            hint = _did_you_mean(node, list(seen))
            return parse_key_path(key), f"unknown node {node!r}{hint}"
    centre = scenario.fusion.central.node
    if centre is not None and centre not in seen:
        hint = _did_you_mean(centre, list(seen))
        return ("fusion", "central", "node"), f"unknown node {centre!r}{hint}"
    frames = {scenario.tracker.frame_for(s.platform) for s in scenario.sensors}
    if frames == {"ground"}:
        return _check_ground(scenario)
    return _check_tracker(scenario.tracker) or _check_ground(scenario)


def _check_ground(scenario: Scenario) -> tuple[KeyPath, str] | None:
    """Ground-frame nodes: the tracker has a ground variant that accepts its params."""
    from trackers import make_tracker
    from trackers.registry import ground_trackers, tracker_parameters

    cfg = scenario.tracker
    frames = [cfg.frame_for(s.platform) for s in scenario.sensors]
    if "ground" not in frames:
        return None
    known = ground_trackers()
    if cfg.id not in known:
        return ("tracker", "frame"), (
            f"tracker {cfg.id!r} has no ground-frame variant (available: {', '.join(known)})"
        )
    accepted = tracker_parameters(cfg.id, frame="ground")
    for key in cfg.params:
        if key not in accepted:
            return ("tracker", "params", key), (
                f"unknown parameter for the ground-frame tracker {cfg.id!r} "
                f"(accepted: {', '.join(sorted(accepted)) or 'none'})"
            )
    try:
        make_tracker(cfg.id, cfg.params, frame="ground")
    except (TypeError, ValueError) as exc:
        return ("tracker", "params"), f"rejected by the ground tracker {cfg.id!r}: {exc}"
    return None


def _check_tracker(cfg: TrackerConfig) -> tuple[KeyPath, str] | None:
    """The tracker id is registered and its params are accepted by its constructor."""
    from trackers import available_trackers, make_tracker
    from trackers.registry import tracker_parameters

    known = available_trackers()
    if cfg.id not in known:
        hint = _did_you_mean(cfg.id, known)
        return (
            "tracker",
            "id",
        ), f"unknown tracker {cfg.id!r}{hint} (available: {', '.join(known)})"
    accepted = tracker_parameters(cfg.id)
    for key in cfg.params:
        if key not in accepted:
            hint = _did_you_mean(key, list(accepted))
            return ("tracker", "params", key), (
                f"unknown parameter for tracker {cfg.id!r}{hint} "
                f"(accepted: {', '.join(sorted(accepted)) or 'none'})"
            )
    try:
        make_tracker(cfg.id, cfg.params)
    except (TypeError, ValueError) as exc:
        return ("tracker", "params"), f"rejected by tracker {cfg.id!r}: {exc}"
    return None


def _did_you_mean(word: str, choices: list[str]) -> str:
    close = difflib.get_close_matches(word, choices, n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""
