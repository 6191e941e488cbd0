# Play a `bmac run --vtk DIR` animation off-screen: python3 vtk-pyvista-example.py DIR/strip.pvd out.gif
import os, sys; os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")  # no X server needed
import pyvista as pv
reader = pv.PVDReader(sys.argv[1])                   # each time: block 0 the strip, block 1 the pad
reader.set_active_time_value(reader.time_values[-1]); fit = reader.read().bounds  # frame the last (most curled) one
pl = pv.Plotter(off_screen=True); pl.open_gif(sys.argv[2], fps=10)   # or pl.open_movie("out.mp4") with imageio-ffmpeg
for t in reader.time_values:
    reader.set_active_time_value(t); strip, *pad = reader.read()
    pl.clear(); pl.add_mesh(strip, scalars="saturation", clim=[0, 1]); [pl.add_mesh(p, color="lightgrey") for p in pad]
    pl.add_text(f"t = {t:.2f} s"); pl.view_xz(bounds=fit); pl.write_frame()  # x to the right, tape side (+z) up
pl.close()
