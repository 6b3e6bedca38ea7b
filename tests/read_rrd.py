"""Reads an emberpath recording back with the official rerun-sdk and prints what it holds as JSON."""
import json
import sys

from rerun.experimental import RrdReader

reader = RrdReader(sys.argv[1])
chunks = reader.stream().to_chunks()
entities = sorted({c.entity_path for c in chunks})
steps, route_steps, static = set(), [], sorted({c.entity_path for c in chunks if c.is_static})
for c in chunks:
    if c.is_static or "step" not in c.timeline_names:
        continue
    values = c.to_record_batch().column("step").to_pylist()
    steps.update(values)
    if c.entity_path == "/map/route":
        route_steps.extend(values)
print(json.dumps({
    "entities": entities,
    "static": static,
    "steps": sorted(steps),
    "route_steps": sorted(route_steps),
    "recordings": len(reader.recordings()),
    "blueprints": len(reader.blueprints()),
}))
