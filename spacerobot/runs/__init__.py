"""Running scenarios: one run, its results, batch studies, progress, output files.

The pipeline of one run (load the robot, find the start, plan, compute torques, replay,
collect), its ``Result`` (the result-file contract, saving, loading, summaries), studies
expanded into batches on any executor, progress bars and all-or-nothing output writes. It
hands results to the plots, the viewer and the command line.
"""
