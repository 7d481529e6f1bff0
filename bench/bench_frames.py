"""The frames the benchmarks run: SCENE,WIDTH,HEIGHT,PRESET specs (shared by chip_speed.py and
model_cost.py)."""
import sys


def parse_frame(spec, shared, who):
    """(scene, width, height, preset) of `spec`; {shared} is the shared scenes folder. Exits
    with a message naming `who` on a malformed spec."""
    parts = spec.format(shared=shared).split(",")
    if len(parts) != 4:
        sys.exit(f"{who}: frame '{spec}': expected SCENE,WIDTH,HEIGHT,PRESET")
    try:
        return parts[0], int(parts[1]), int(parts[2]), parts[3]
    except ValueError:
        sys.exit(f"{who}: frame '{spec}': WIDTH and HEIGHT must be integers")
