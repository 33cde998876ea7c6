//! Gaussian process dynamical models (Wang, Fleet & Hertzmann 2008): MAP learning and latent-space re-timing.
