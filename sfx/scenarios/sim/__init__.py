"""Compiled simulation kernels of the scenarios (imported when frames are made)."""
