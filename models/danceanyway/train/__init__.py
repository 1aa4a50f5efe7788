"""Training: `python -m danceanyway.train --stage bps|rps|traj --config paper|cpu|tiny`."""
