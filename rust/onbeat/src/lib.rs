//! onbeat pipeline: load, analyse, match and re-time.
