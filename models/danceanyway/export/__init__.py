"""ONNX export of the networks plus the spec, seed bank and parity fixture the web app loads."""
