"""Dance dataset pipeline: motion capture + songs → 10 fps training windows.

Entry points: `python -m danceanyway.data.build` (builds a dataset folder) and
`danceanyway.data.windows.load_windows(root, split)` (reads one split back).
"""
