//! Feature points of a motion: weight effort, motion span and motion density, weighted by the user.
