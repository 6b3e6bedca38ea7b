"""Reads an emberpath recording back with the official rerun-sdk and prints what it holds as JSON."""
import json
import sys

import pyarrow.compute as pc

from rerun.experimental import RrdReader

reader = RrdReader(sys.argv[1])
chunks = reader.stream().to_chunks()
entities = sorted({c.entity_path for c in chunks})
steps, route_steps, static = set(), [], sorted({c.entity_path for c in chunks if c.is_static})
# The fire types seen on the map and the most spot fires shown at once.
fire_types, spot_fires_max = set(), 0
for c in chunks:
    if c.is_static or "step" not in c.timeline_names:
        continue
    batch = c.to_record_batch()
    values = batch.column("step").to_pylist()
    steps.update(values)
    if c.entity_path == "/map/route":
        route_steps.extend(values)
    if c.entity_path == "/map/fire_type":
        pixels = batch.column("SegmentationImage:buffer").flatten().flatten()
        fire_types.update(pc.unique(pixels).to_pylist())
    if c.entity_path == "/map/spot_fires":
        counts = pc.list_value_length(batch.column("Points2D:positions"))
        spot_fires_max = max([spot_fires_max] + [n or 0 for n in counts.to_pylist()])
print(json.dumps({
    "entities": entities,
    "static": static,
    "steps": sorted(steps),
    "route_steps": sorted(route_steps),
    "fire_types": sorted(fire_types),
    "spot_fires_max": spot_fires_max,
    "recordings": len(reader.recordings()),
    "blueprints": len(reader.blueprints()),
}))
