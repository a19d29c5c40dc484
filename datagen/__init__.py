"""Gearbox digital twin and labelled vibration dataset generator."""
__version__ = "0.4.0"
