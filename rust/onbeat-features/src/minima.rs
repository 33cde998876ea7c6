//! Local minima of a feature curve, with the filters that keep only real key moments.

/// Interior local minima of `y`: frames lower than the frame before and not higher than
/// the frame after, where a flat run of equal values counts once, at its middle. The first
/// and last frames are never minima: with a neighbour on one side only there is no telling
/// whether the clip cut a key moment or a slope.
pub(crate) fn local_minima(y: &[f64]) -> Vec<usize> {
    let n = y.len();
    let mut out = Vec::new();
    let mut i = 1;
    while i + 1 < n {
        if y[i] < y[i - 1] {
            // Walk over a flat run y[i] == y[i + 1] == ...
            let mut e = i;
            while e + 1 < n && y[e + 1] == y[i] {
                e += 1;
            }
            if e + 1 < n && y[e + 1] > y[i] {
                out.push((i + e) / 2);
            }
            i = e + 1;
        } else {
            i += 1;
        }
    }
    out
}

/// Prominence of the minimum at `i` (cost: the distance to the nearest lower point on
/// each side, so at worst linear in the clip per minimum): how far the curve must rise before it can reach a
/// lower point. A dip of mocap jitter inside a slope has a tiny prominence; the valley of
/// a step a large one. Each side is searched up to the first lower point; a side that
/// reaches the end of the clip first says nothing (the clip cut the rise short, so a key
/// moment near an end would otherwise always look shallow) and only the other side counts.
/// A minimum with no lower point on either side (the lowest of the clip) takes the larger
/// of its two rises.
pub(crate) fn prominence(y: &[f64], i: usize) -> f64 {
    let v = y[i];
    // (rise, closed): the highest value before a lower point, and whether one was found.
    let side = |values: &mut dyn Iterator<Item = &f64>| -> (f64, bool) {
        let mut rise = v;
        for &x in values {
            if x < v {
                return (rise - v, true);
            }
            rise = rise.max(x);
        }
        (rise - v, false)
    };
    let left = side(&mut y[..i].iter().rev());
    let right = side(&mut y[i + 1..].iter());
    match (left, right) {
        ((l, true), (r, true)) => l.min(r),
        ((l, true), (_, false)) => l,
        ((_, false), (r, true)) => r,
        ((l, false), (r, false)) => l.max(r),
    }
}

/// Keep the minima with prominence at least `min_prominence`, then, lowest first, drop
/// any minimum closer than `min_separation` frames to one already kept. Returns frames in
/// increasing order.
pub(crate) fn filter_minima(
    y: &[f64],
    minima: &[usize],
    min_prominence: f64,
    min_separation: usize,
) -> Vec<usize> {
    let mut candidates: Vec<usize> = minima
        .iter()
        .copied()
        .filter(|&i| prominence(y, i) >= min_prominence)
        .collect();
    candidates.sort_by(|&a, &b| y[a].total_cmp(&y[b]).then(a.cmp(&b)));
    // Kept frames in order, so the neighbour check is a range query: O(K log K).
    let mut kept = std::collections::BTreeSet::new();
    for i in candidates {
        let lo = (i + 1).saturating_sub(min_separation);
        let hi = i.saturating_add(min_separation);
        if min_separation == 0 || kept.range(lo..hi).next().is_none() {
            kept.insert(i);
        }
    }
    kept.into_iter().collect()
}

/// Gaussian smoothing with standard deviation `sigma` frames (edges mirrored, so the ends
/// are not pulled towards zero). `sigma == 0` returns the curve unchanged.
pub(crate) fn smooth(y: &[f64], sigma: f64) -> Vec<f64> {
    if sigma <= 0.0 || y.len() < 2 {
        return y.to_vec();
    }
    let n = y.len() as isize;
    let radius = (3.0 * sigma).ceil() as isize;
    let kernel: Vec<f64> = (-radius..=radius)
        .map(|k| (-0.5 * (k as f64 / sigma).powi(2)).exp())
        .collect();
    let total: f64 = kernel.iter().sum();
    let mirror = |mut k: isize| -> usize {
        // Reflect about the end frames until inside (handles radius > n).
        loop {
            if k < 0 {
                k = -k;
            } else if k >= n {
                k = 2 * (n - 1) - k;
            } else {
                return k as usize;
            }
        }
    };
    (0..n)
        .map(|i| {
            kernel
                .iter()
                .zip(-radius..=radius)
                .map(|(w, k)| w * y[mirror(i + k)])
                .sum::<f64>()
                / total
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minima_skip_ends_and_count_plateaus_once() {
        let y = [0.0, 1.0, 0.5, 0.5, 0.5, 2.0, 1.0, 3.0, 2.0];
        assert_eq!(local_minima(&y), vec![3, 6]);
        // A plateau that runs into the end is no minimum.
        assert_eq!(local_minima(&[2.0, 1.0, 1.0, 1.0]), Vec::<usize>::new());
    }

    #[test]
    fn prominence_is_the_rise_to_a_lower_point() {
        let y = [3.0, 1.0, 2.0, 0.0, 4.0, 2.5, 3.0];
        assert_eq!(prominence(&y, 1), 1.0); // rises to 2 before reaching 0
        assert_eq!(prominence(&y, 3), 4.0); // the lowest: the larger of 3 and 4
                                            // Right of 5 the clip ends: only the left rise (to 4) counts.
        assert_eq!(prominence(&y, 5), 1.5);
    }

    #[test]
    fn filters_drop_shallow_and_crowded_minima() {
        let y = [3.0, 1.0, 1.1, 1.05, 2.0, 0.0, 4.0];
        let m = local_minima(&y);
        assert_eq!(m, vec![1, 3, 5]);
        assert_eq!(filter_minima(&y, &m, 0.1, 0), vec![1, 5]);
        assert_eq!(filter_minima(&y, &m, 0.0, 3), vec![1, 5]);
        assert_eq!(filter_minima(&y, &m, 0.0, 5), vec![5]);
    }

    #[test]
    fn smoothing_keeps_constants_and_mass() {
        let y = vec![2.0; 10];
        for v in smooth(&y, 1.5) {
            assert!((v - 2.0).abs() < 1e-12);
        }
        let spike: Vec<f64> = (0..21).map(|i| if i == 10 { 1.0 } else { 0.0 }).collect();
        let s = smooth(&spike, 1.0);
        assert!((s.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        assert!(s[10] < 1.0 && s[9] > 0.0);
    }
}
