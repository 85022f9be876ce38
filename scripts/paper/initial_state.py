#!/usr/bin/python3
"""Write an initial state for `shoal run --init FILE` (issue 12, the mills without flow).

The paper says only that its initial conditions were "random". shoal's default is a uniform disc
of density 1 with uniform headings (MODEL.md section 2); this writes the alternatives:
  --shape disc|square    positions uniform in a disc or in a square
  --density RHO          fish per unit area (the disc's radius sqrt(N/(pi RHO)), the square's side
                         sqrt(N/RHO))
  --headings random|aligned|spread:W
                         uniform in [0, 2 pi), all 0, or uniform in [-W/2, W/2] (radians)
The file holds /frames/x, /frames/y, /frames/theta (1 x N), all that --init reads.

Usage: initial_state.py --N 100 --seed 1 [--shape disc] [--density 1] [--headings random] OUT.h5
"""
import argparse
import os

import h5py
import numpy as np


def state(n, seed, shape, density, headings):
    rng = np.random.default_rng(seed)
    if shape == "disc":
        radius = np.sqrt(n / (np.pi * density))
        r = radius * np.sqrt(rng.random(n))
        phi = 2 * np.pi * rng.random(n)
        x, y = r * np.cos(phi), r * np.sin(phi)
    elif shape == "square":
        side = np.sqrt(n / density)
        x, y = side * (rng.random(n) - 0.5), side * (rng.random(n) - 0.5)
    else:
        raise SystemExit(f"initial_state.py: unknown shape '{shape}' (disc or square)")
    if headings == "random":
        theta = 2 * np.pi * rng.random(n) - np.pi
    elif headings == "aligned":
        theta = np.zeros(n)
    elif headings.startswith("spread:"):
        width = float(headings.split(":", 1)[1])
        theta = width * (rng.random(n) - 0.5)
    else:
        raise SystemExit(f"initial_state.py: unknown headings '{headings}'")
    return x, y, theta


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--N", type=int, required=True)
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--shape", default="disc")
    ap.add_argument("--density", type=float, default=1.0)
    ap.add_argument("--headings", default="random")
    o = ap.parse_args()
    x, y, theta = state(o.N, o.seed, o.shape, o.density, o.headings)
    tmp = o.out + ".tmp"
    with h5py.File(tmp, "w") as f:
        for name, v in (("x", x), ("y", y), ("theta", theta)):
            f.create_dataset("/frames/" + name, data=v[None, :])
        f.attrs["initial_state"] = f"{o.shape} density {o.density} headings {o.headings} seed {o.seed}"
    os.replace(tmp, o.out)


if __name__ == "__main__":
    main()
