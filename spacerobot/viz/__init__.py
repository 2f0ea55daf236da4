"""Looking at results: figures, study plots and meshcat playback.

Figures like the paper's, study plots of a metric against a swept value, and browser
playback with meshcat (a self-contained HTML animation, or a live viewer on a local
server). It is the last stage: it takes results and writes figures and pages.
"""
