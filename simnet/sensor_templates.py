"""``sensors: {count: N, template: …}``: many similar sensors from one template in YAML.

A swarm of a thousand drones is one template, not a thousand copies::

    sensors:
      count: 1000
      id_format: "drone{index:04d}"     # default "s{index}"
      template:                        # one sensor, without its id
        platform:
          kind: drone
          pose: {z: 30, pitch: -55}
          mobility: {kind: random_waypoint, box: [0, 0, 2000, 2000], vmin: 2, vmax: 10}
        camera: {fps: 10}
      placement: {box: [0, 0, 2000, 2000]}   # optional: start positions, uniform in the box

Expansion happens before validation: the scenario holds ``count`` ordinary sensors
(``sensors[i]``), sensor ``i`` a copy of the template with id ``id_format.format(index=i)``
and, with ``placement``, ``platform.pose.x`` / ``y`` drawn uniformly in the box from the
stream ``scenario/sensor_placement`` of the scenario's seed (so the same seed gives the same
swarm). Errors inside the template are reported at the template's keys.
"""

from __future__ import annotations

import copy
from typing import Any

from simnet.rng import component_rng
from simnet.yamlsource import KeyPath

TEMPLATE_KEYS = ("count", "id_format", "template", "placement")
MAX_COUNT = 100_000


class TemplateError(ValueError):
    """A malformed ``sensors`` template; ``path`` is the offending key."""

    def __init__(self, path: KeyPath, message: str) -> None:
        self.path = path
        super().__init__(message)


def is_template(sensors: Any) -> bool:
    """Whether a ``sensors`` value is a template mapping (rather than a list)."""
    return isinstance(sensors, dict)


def expand_sensors(sensors: dict[str, Any], seed: int) -> list[dict[str, Any]]:
    """The list of sensor mappings a template stands for (see the module doc).

    Raises
    ------
    TemplateError
        Unknown key, bad ``count``, ``id_format``, ``template`` or ``placement``.
    """
    for key in sensors:
        if key not in TEMPLATE_KEYS:
            raise TemplateError(
                ("sensors", key),
                f"unknown key {key!r} in a sensor template (expected {', '.join(TEMPLATE_KEYS)})",
            )
    count = sensors.get("count")
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= MAX_COUNT:
        raise TemplateError(("sensors", "count"), f"must be an integer in 1..{MAX_COUNT}")
    template = sensors.get("template", {})
    if not isinstance(template, dict):
        raise TemplateError(("sensors", "template"), "must be a mapping (one sensor)")
    if "id" in template:
        raise TemplateError(("sensors", "template", "id"), "ids come from id_format")
    id_format = sensors.get("id_format", "s{index}")
    try:
        ids = [str(id_format).format(index=i) for i in range(count)]
    except (KeyError, IndexError, ValueError) as exc:
        raise TemplateError(("sensors", "id_format"), f"bad format ({exc})") from None
    xy = _placement(sensors.get("placement"), count, seed)
    out = []
    for i, sensor_id in enumerate(ids):
        item = copy.deepcopy(template)
        item["id"] = sensor_id
        if xy is not None:
            platform = item.setdefault("platform", {})
            pose = platform.setdefault("pose", {}) if isinstance(platform, dict) else None
            if not isinstance(pose, dict):
                raise TemplateError(("sensors", "template", "platform"), "must be a mapping")
            pose["x"], pose["y"] = xy[i]
        out.append(item)
    return out


def _placement(spec: Any, count: int, seed: int) -> list[tuple[float, float]] | None:
    if spec is None:
        return None
    box = spec.get("box") if isinstance(spec, dict) else None
    if not isinstance(box, list | tuple) or len(box) != 4:
        raise TemplateError(("sensors", "placement"), "expected {box: [xmin, ymin, xmax, ymax]}")
    if set(spec) - {"box"}:
        raise TemplateError(("sensors", "placement"), "only 'box' is accepted")
    try:
        x0, y0, x1, y1 = (float(v) for v in box)
    except (TypeError, ValueError):
        raise TemplateError(("sensors", "placement", "box"), "must be four numbers") from None
    if not (x1 > x0 and y1 > y0):
        raise TemplateError(("sensors", "placement", "box"), "needs xmax > xmin and ymax > ymin")
    rng = component_rng(int(seed), "scenario/sensor_placement")
    pts = rng.uniform((x0, y0), (x1, y1), (count, 2))
    return [(round(float(x), 6), round(float(y), 6)) for x, y in pts]


def template_path(path: KeyPath) -> KeyPath:
    """Where an error at ``sensors[i].…`` of an expanded template lives in the YAML."""
    if len(path) >= 2 and path[0] == "sensors" and isinstance(path[1], int):
        rest = path[2:]
        if rest[:1] == ("id",):
            return ("sensors", "id_format")
        return ("sensors", "template", *rest)
    return path
