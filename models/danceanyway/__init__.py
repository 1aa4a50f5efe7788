"""DanceAnyWay training, export and evaluation in Python (the web app runs the exported ONNX)."""
