"""Reads shoal's files as a notebook would (h5py, Debian's python3-h5py) and checks that every
string attribute comes back as str, not bytes, and that every dataset has a one-line `units` and
`description`. Usage: h5py_attributes.py FILE.h5 ...; prints what is wrong, exits 1 if anything."""
import sys

import h5py

problems = []
for name in sys.argv[1:]:
    with h5py.File(name, "r") as f:
        objects = [("/", f)]
        f.visititems(lambda path, obj: objects.append((path, obj)))
        for path, obj in objects:
            for key, value in obj.attrs.items():
                if isinstance(value, bytes) or getattr(value, "dtype", None) is not None and \
                        value.dtype.kind == "S":
                    problems.append(f"{name}:{path} @{key} is bytes ({value!r})")
            if isinstance(obj, h5py.Dataset):
                for key in ("units", "description"):
                    value = obj.attrs.get(key)
                    if not isinstance(value, str) or not value or "\n" in value:
                        problems.append(f"{name}:{path} has no one-line str @{key} ({value!r})")
for p in problems:
    print(p)
sys.exit(1 if problems else 0)
