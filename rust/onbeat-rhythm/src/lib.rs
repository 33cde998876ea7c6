//! Rhythm points of a motion: short-term PCA, candidate extrema, and beats refined around a reference period.
