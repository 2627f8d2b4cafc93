"""Where an erosion failure starts: the largest stress ratio q/p' inside the eroded zone (cells with
fe > 0) of a solution VTU written by suffusion-fe, with its place, p' and fe, and the spread of q/p'
over the zone. Reads deal.II's zlib-compressed binary VTU with numpy alone.

usage: zone_stress_ratio.py SOLUTION.vtu"""
import base64
import re
import sys
import zlib

import numpy as np

TYPES = {"Float32": np.float32, "Float64": np.float64, "Int32": np.int32, "UInt32": np.uint32,
         "Int64": np.int64, "UInt8": np.uint8}


def read_arrays(path):
    """Every DataArray of the file by name (the points as 'points'), one row per point."""
    with open(path) as file:
        text = file.read()
    arrays = {}
    pattern = (r'<DataArray type="(\w+)"(?: Name="(\w+)")?(?: NumberOfComponents="(\d+)")?[^>]*'
               r'format="binary">\s*(.*?)\s*</DataArray>')
    for kind, name, components, body in re.findall(pattern, text, re.S):
        # One compressed block: a 16-byte header (24 base64 characters), then the zlib stream.
        values = np.frombuffer(zlib.decompress(base64.b64decode(body[24:])), TYPES[kind])
        arrays[name or "points"] = values.reshape(-1, int(components)) if components else values
    return arrays


def main(path):
    arrays = read_arrays(path)
    zone = arrays["eroded_fraction"] > 0
    if not zone.any():
        sys.exit(f"{path}: no eroded cell (fe = 0 everywhere)")
    ratio = np.where(zone, arrays["stress_ratio"], -np.inf)
    peak = int(np.argmax(ratio))
    x, y = arrays["points"][peak][:2]
    print(f"largest q/p' in the eroded zone: {ratio[peak]:.3f} at x = {x:.2f}, y = {y:.2f} m, "
          f"p' = {arrays['mean_effective_stress'][peak] / 1e3:.1f} kPa, fe = {arrays['eroded_fraction'][peak]:.4f}")
    median, upper = np.percentile(arrays["stress_ratio"][zone], [50, 90])
    print(f"q/p' over the zone: median {median:.3f}, 90th percentile {upper:.3f}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
