"""Run by pvpython (ParaView's Python): opens a file with the reader ParaView picks for it
(OpenDataFile, as the GUI's File > Open does where one reader claims the name) and prints, as
JSON, that reader, its time steps, each step's point count, coordinates and arrays, and saves a
screenshot. Usage: xvfb-run -a -s "-screen 0 1024x768x24" pvpython paraview_check.py RUN.xdmf2 SHOT.png"""
import json
import sys

from paraview import servermanager
from paraview.simple import (ColorBy, GetActiveViewOrCreate, OpenDataFile, Render, ResetCamera,
                             SaveScreenshot, Show)
from paraview.vtk.numpy_interface import dataset_adapter as dsa

xdmf, shot = sys.argv[1], sys.argv[2]
reader = OpenDataFile(xdmf)
name = reader.GetXMLName()  # XdmfReader: the "Xdmf Reader"; Xdmf3ReaderS/T: the Xdmf3 readers
times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
steps = []
for t in times:
    reader.UpdatePipeline(t)
    data = dsa.WrapDataObject(servermanager.Fetch(reader))
    steps.append({"time": t, "points": int(data.GetNumberOfPoints()),
                  "x": data.Points[:, 0].tolist(), "y": data.Points[:, 1].tolist(),
                  "arrays": sorted(data.PointData.keys()),
                  "heading": data.PointData["heading"][:, :2].tolist()
                  if "heading" in data.PointData.keys() else None,
                  "cluster": data.PointData["cluster"].tolist()
                  if "cluster" in data.PointData.keys() else None})
view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [400, 300]
view.Background = [1, 1, 1]
view.OrientationAxesVisibility = 0
display = Show(reader, view)
display.SetRepresentationType("Points")
display.PointSize = 4
ColorBy(display, ("POINTS", "theta"))
view.ViewTime = times[-1]
ResetCamera(view)
Render(view)
SaveScreenshot(shot, view, ImageResolution=[400, 300])
print("RESULT " + json.dumps({"reader": name, "times": times, "steps": steps}))
