//! Slopes of a piecewise-linear curve through points, shared by the time map's tangent
//! rules and the steady map's plateau speeds (a leaf module, so neither imports the
//! other for it).

/// Slopes of the segments between consecutive points, `n - 1` of them.
pub(crate) fn secants(x: &[f64], y: &[f64]) -> Vec<f64> {
    (0..x.len().saturating_sub(1))
        .map(|k| (y[k + 1] - y[k]) / (x[k + 1] - x[k]))
        .collect()
}

/// One value per point from the slopes of the segments either side of it (the one
/// segment's twice at the ends): `rule(left, right)`. A single point gets 1 (there is no
/// segment: the map is a shift).
pub(crate) fn per_point(x: &[f64], y: &[f64], rule: impl Fn(f64, f64) -> f64) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return vec![1.0; n];
    }
    let d = secants(x, y);
    (0..n)
        .map(|k| rule(d[k.saturating_sub(1)], d[k.min(n - 2)]))
        .collect()
}
