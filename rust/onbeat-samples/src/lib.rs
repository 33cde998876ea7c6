//! Procedural sample motions with a known answer: a walker and a dancer bouncing at a known tempo.
