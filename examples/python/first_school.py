"""A first school from Python: run 200 fish for 20 time units, analyse the run, read its
polarization and clusters back as arrays, and draw its time series.

    PYTHONPATH=build/python python3 examples/python/first_school.py [FOLDER]

FOLDER (default: the current folder) receives school.h5, its analysis, its summary and
series.png. It exits non-zero if a step of the way does not give what it should.
"""
import os
import sys

import numpy as np

import shoal
import shoal.io
import shoal.plot

folder = sys.argv[1] if len(sys.argv) > 1 else "."
os.makedirs(folder, exist_ok=True)
run_path = os.path.join(folder, "school.h5")

# The command line's options as keywords: the same file bit for bit as `shoal run` would write.
run = shoal.run(N=200, T=20, save_every=50, seed=3, out=run_path, overwrite=True, quiet=True)
print(f"ran {run['N']} fish for {run['steps']} steps: mean P {run['mean_polarization']:.3f}")

summary = shoal.analyze(run_path, overwrite=True, quiet=True)
print(f"P over the last 80 % of the frames: {summary['polarization_mean_last80']:.3f}, "
      f"{summary['clusters_mean']:.1f} clusters a frame")

trajectory = shoal.io.read_trajectory(run_path)
analysis = shoal.io.read_analysis(os.path.join(folder, "school.analysis.h5"))
polarization = analysis.series["polarization"]
assert len(polarization) == len(analysis.time) == trajectory.frame_count, "P of every frame"
assert np.all((polarization >= 0) & (polarization <= 1)), "P lies in [0, 1]"
last = trajectory.frame(len(trajectory.time) - 1)
print(f"{trajectory.frame_count} frames; the last at t = {last.time:g}, "
      f"its school {np.ptp(last.x):.1f} wide")

figure = shoal.plot.series(analysis)
figure.savefig(os.path.join(folder, "series.png"))
print("wrote", os.path.join(folder, "series.png"))
