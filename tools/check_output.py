#!/usr/bin/python3
"""Print what a hemoscale output file holds: root attributes, then every dataset with shape,
type, units and min/max.

    /usr/bin/python3 tools/check_output.py out/run/fluid_000000100.h5 [out/run/series.h5 ...]

Debian's /usr/bin/python3 has h5py (python3-h5py); other Pythons may not.
"""
import sys

try:
    import h5py
    import numpy as np
except ImportError as e:  # pragma: no cover
    sys.exit(f"check_output.py: {e}; run it with /usr/bin/python3 (Debian python3-h5py)")


def text(v):
    if isinstance(v, bytes):
        v = v.decode("utf-8", "replace")
    s = str(v)
    if "\n" in s or len(s) > 60:
        first = s.splitlines()[0] if s else ""
        return f"{first[:50]!r}... ({len(s)} characters)"
    return s


def show(path):
    with h5py.File(path, "r") as f:
        print(path)
        for k in sorted(f.attrs):
            print(f"  @{k} = {text(f.attrs[k])}")

        def visit(name, obj):
            if not isinstance(obj, h5py.Dataset):
                return
            units = text(obj.attrs.get("units", ""))
            line = f"  {name:24s} {str(obj.shape):22s} {str(obj.dtype):8s} [{units}]"
            if obj.size:
                a = obj[()]
                finite = np.isfinite(a) if a.dtype.kind == "f" else np.ones(a.shape, bool)
                if finite.any():
                    line += f"  min {a[finite].min():.6g} max {a[finite].max():.6g}"
                if not finite.all():
                    line += f"  ({int((~finite).sum())} not finite)"
            print(line)

        f.visititems(visit)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    for p in sys.argv[1:]:
        show(p)
