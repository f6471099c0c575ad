"""Synthetic Kinect-like RGB-D scenes of world states."""
