"""Experiment entry points (``python -m copac_cpp.experiments.<name>``)."""
