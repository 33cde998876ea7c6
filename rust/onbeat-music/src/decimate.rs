//! Integer decimation of rates above 32 kHz (44.1 and 48 kHz files), before the
//! spectrogram: beat onsets live below a few kHz, and half the samples is half the
//! spectrogram's cost.
//!
//! The filter's outputs are independent, so they are computed in groups of [`LANES`]
//! with the group's sums in vector registers over all taps, in tap order from 0 (the
//! order of a plain loop over the taps: every kernel, SSE2, AVX or scalar, gives the same
//! bits, and so does any number of threads). Measured on a 3.5-minute 44.1 kHz song
//! (`examples/music_bench`): 100 ms with the index divisions and the compiler's own
//! vectorisation, 61 ms without the divisions, and the explicit kernels below.

/// Integer decimation of rates above 32 kHz to 16-32 kHz, after a windowed-sinc low-pass
/// at 0.9 of the new Nyquist frequency (Blackman window, 8 zero crossings each side).
///
/// Computed in polyphase form: the input is split into its `d` phases (every d-th
/// sample), so that tap `i = q d + p` multiplies a contiguous run of phase `p`
/// (`out[j] += tap * phase_p[j + q]`), and 16 outputs at a time are summed in
/// registers over all taps: a loop the compiler vectorises, where one dot product per
/// output sample spends most of its time on the horizontal sum (and a pass per tap over
/// a block of outputs, the previous form, on loads and stores).
pub(crate) fn decimate(x: &[f32], rate: f64) -> (Vec<f32>, f64) {
    decimate_on(x, rate, 0)
}

/// [`decimate`] on `threads` threads (0: [`crate::split::threads_for`]'s choice).
pub(crate) fn decimate_on(x: &[f32], rate: f64, threads: usize) -> (Vec<f32>, f64) {
    let d = (rate / 16000.0).floor().max(1.0) as usize;
    let d = if rate > 32000.0 { d.max(2) } else { 1 };
    if d == 1 {
        return (x.to_vec(), rate);
    }
    let cutoff = 0.45 / d as f64; // cycles per input sample
    let half = 8 * d;
    let taps: Vec<f32> = (0..=2 * half)
        .map(|i| {
            let k = i as f64 - half as f64;
            let sinc = if k == 0.0 {
                2.0 * cutoff
            } else {
                (2.0 * std::f64::consts::PI * cutoff * k).sin() / (std::f64::consts::PI * k)
            };
            let w = 0.42 - 0.5 * (std::f64::consts::PI * i as f64 / half as f64).cos()
                + 0.08 * (2.0 * std::f64::consts::PI * i as f64 / half as f64).cos();
            (sinc * w) as f32
        })
        .collect();
    let out_len = x.len().div_ceil(d);
    // Output j is sum_i taps[i] * padded[j d + i] with padded = `half` zeros, x, zeros.
    // With i = q d + p: sum_p sum_q taps[q d + p] * phase_p[j + q], phase_p[m] =
    // padded[m d + p]. Each tap's phase and offset are looked up, not divided out: two
    // integer divisions per tap and group of outputs were most of the decimation's time.
    let table: Vec<(usize, usize, f32)> = taps
        .iter()
        .enumerate()
        .map(|(i, &tap)| (i % d, i / d, tap))
        .collect();
    let filter = Polyphase {
        x,
        d,
        half,
        reach: (taps.len() - 1) / d,
        table,
    };
    let mut out = vec![0.0f32; out_len];
    let threads = match threads {
        0 => crate::split::threads_for(out_len),
        n => n,
    };
    crate::split::for_pieces(&mut out, BLOCK, threads, |first, piece| {
        filter.piece(first, piece)
    });
    (out, rate / d as f64)
}

/// Outputs per register group: 32 f32 sums, 4 AVX or 8 SSE2 registers.
const LANES: usize = 32;

/// Outputs per block: the block's phases (`d` runs of a little more than BLOCK samples)
/// stay in the first-level cache while the kernel reads them once per tap. Built per
/// block, they replace whole-song phase copies (a sequential third of the decimation).
const BLOCK: usize = 64 * LANES;

/// The decimation filter of one input, in polyphase form.
struct Polyphase<'a> {
    x: &'a [f32],
    /// Decimation factor.
    d: usize,
    /// Taps each side of the centre.
    half: usize,
    /// Largest phase offset `q` of a tap.
    reach: usize,
    /// (phase p, offset q, tap) in tap order.
    table: Vec<(usize, usize, f32)>,
}

impl Polyphase<'_> {
    /// Outputs `first..first + out.len()` (`first` a multiple of [`BLOCK`]), block by
    /// block.
    fn piece(&self, first: usize, out: &mut [f32]) {
        let mut phases = vec![vec![0.0f32; BLOCK + self.reach + 1]; self.d];
        for (b, block) in out.chunks_mut(BLOCK).enumerate() {
            let j_first = first + b * BLOCK;
            let len = block.len() + self.reach + 1;
            for (p, phase) in phases.iter_mut().enumerate() {
                self.fill_phase(p, j_first, &mut phase[..len]);
            }
            kernel::piece(&phases, &self.table, 0, block);
        }
    }

    /// `phase[i] = x[(j_first + i) d + p - half]` where that is inside `x`, else 0.
    fn fill_phase(&self, p: usize, j_first: usize, phase: &mut [f32]) {
        let (d, n) = (self.d as isize, self.x.len() as isize);
        let start = j_first as isize * d + p as isize - self.half as isize;
        let end = start + (phase.len() as isize - 1) * d;
        if start >= 0 && end < n {
            let run = &self.x[start as usize..=end as usize];
            for (o, s) in phase.iter_mut().zip(run.iter().step_by(self.d)) {
                *o = *s;
            }
        } else {
            for (i, o) in phase.iter_mut().enumerate() {
                let k = start + i as isize * d;
                *o = if (0..n).contains(&k) {
                    self.x[k as usize]
                } else {
                    0.0
                };
            }
        }
    }
}

/// The filter kernels: `out[j] = sum over the table's (p, q, tap) of tap *
/// phases[p][first + j + q]`, for outputs `first..first + out.len()` (`first` a multiple
/// of [`LANES`]), each sum `acc + tap * x` in table order.
mod kernel {
    use super::LANES;

    /// The kernel of this CPU: AVX where the CPU has it (checked at run time: the wheel
    /// is built for the x86-64 baseline), else SSE2 (every x86-64), else scalar.
    pub(super) fn piece(
        phases: &[Vec<f32>],
        table: &[(usize, usize, f32)],
        first: usize,
        out: &mut [f32],
    ) {
        let whole = out.len() - out.len() % LANES;
        let (groups, rest) = out.split_at_mut(whole);
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx") {
                // SAFETY: the CPU has AVX (checked just above).
                unsafe { x86::groups_avx(phases, table, first, groups) };
            } else {
                // SAFETY: SSE2 is part of x86-64.
                unsafe { x86::groups_sse2(phases, table, first, groups) };
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        scalar(phases, table, first, groups);
        scalar(phases, table, first + whole, rest);
    }

    /// One output at a time (the tail, and CPUs other than x86-64).
    pub(super) fn scalar(
        phases: &[Vec<f32>],
        table: &[(usize, usize, f32)],
        first: usize,
        out: &mut [f32],
    ) {
        for (jj, o) in out.iter_mut().enumerate() {
            let j = first + jj;
            let mut acc = 0.0f32;
            for &(p, q, tap) in table {
                acc += tap * phases[p][j + q];
            }
            *o = acc;
        }
    }

    #[cfg(target_arch = "x86_64")]
    mod x86 {
        use super::LANES;
        use std::arch::x86_64::*;

        /// The source run of tap (p, q) for the group at output `j0`: LANES samples.
        #[inline(always)]
        fn run(phases: &[Vec<f32>], p: usize, q: usize, j0: usize) -> &[f32; LANES] {
            phases[p][j0 + q..j0 + q + LANES]
                .try_into()
                .expect("a run of LANES samples")
        }

        /// One kernel per instruction set, the same loop with its intrinsics: `width`
        /// floats per register, LANES / width registers of sums per group.
        macro_rules! groups_kernel {
            ($(#[$doc:meta])* $name:ident, $feature:literal, $width:literal,
             $zero:ident, $splat:ident, $load:ident, $mul:ident, $add:ident, $store:ident) => {
                $(#[$doc])*
                #[target_feature(enable = $feature)]
                pub(super) unsafe fn $name(
                    phases: &[Vec<f32>],
                    table: &[(usize, usize, f32)],
                    first: usize,
                    groups: &mut [f32],
                ) {
                    for (g, group) in groups.chunks_exact_mut(LANES).enumerate() {
                        let j0 = first + g * LANES;
                        let mut acc = [$zero(); LANES / $width];
                        for &(p, q, tap) in table {
                            let src = run(phases, p, q, j0);
                            let t = $splat(tap);
                            for (k, a) in acc.iter_mut().enumerate() {
                                // SAFETY: src holds LANES = width * acc.len() floats.
                                let x = unsafe { $load(src.as_ptr().add($width * k)) };
                                *a = $add(*a, $mul(t, x));
                            }
                        }
                        for (k, a) in acc.iter().enumerate() {
                            // SAFETY: group holds LANES = width * acc.len() floats.
                            unsafe { $store(group.as_mut_ptr().add($width * k), *a) };
                        }
                    }
                }
            };
        }

        groups_kernel!(
            /// # Safety
            /// The CPU must have AVX. `groups.len()` is a multiple of LANES.
            groups_avx, "avx", 8, _mm256_setzero_ps, _mm256_set1_ps, _mm256_loadu_ps,
            _mm256_mul_ps, _mm256_add_ps, _mm256_storeu_ps
        );
        groups_kernel!(
            /// # Safety
            /// SSE2 (every x86-64 CPU). `groups.len()` is a multiple of LANES.
            groups_sse2, "sse2", 4, _mm_setzero_ps, _mm_set1_ps, _mm_loadu_ps, _mm_mul_ps,
            _mm_add_ps, _mm_storeu_ps
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vector_kernels_give_the_scalar_bits() {
        let x: Vec<f32> = (0..5000).map(|i| ((i as f32) * 0.37).sin() * 0.7).collect();
        let phases: Vec<Vec<f32>> = (0..2)
            .map(|p| x.iter().skip(p).step_by(2).copied().collect())
            .collect();
        let table: Vec<(usize, usize, f32)> = (0..33)
            .map(|i| (i % 2, i / 2, ((i as f32) - 16.0).cos() * 0.1))
            .collect();
        let n = 2400 + 7;
        let mut fast = vec![0.0f32; n];
        let mut slow = vec![0.0f32; n];
        kernel::piece(&phases, &table, 64, &mut fast);
        kernel::scalar(&phases, &table, 64, &mut slow);
        assert!(fast
            .iter()
            .zip(&slow)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
        assert!(fast.iter().any(|v| *v != 0.0));
    }

    #[test]
    fn decimation_keeps_a_low_tone_and_removes_a_high_one() {
        let rate = 48000.0;
        let tone = |f: f64| -> Vec<f32> {
            (0..48000)
                .map(|i| (2.0 * std::f64::consts::PI * f * i as f64 / rate).sin() as f32)
                .collect()
        };
        let rms = |v: &[f32]| (v.iter().map(|s| s * s).sum::<f32>() / v.len() as f32).sqrt();
        let (low, r) = decimate(&tone(440.0), rate);
        // 48 kHz -> 16 kHz (factor floor(48000 / 16000) = 3): the filter passes below
        // 0.45 x the new rate (7.2 kHz).
        assert_eq!(r, 16000.0);
        assert_eq!(low.len(), 16000);
        assert!((rms(&low[1000..15000]) - std::f32::consts::FRAC_1_SQRT_2).abs() < 0.01);
        // 12 kHz: above the new Nyquist (8 kHz) and the filter's transition band.
        let (high, _) = decimate(&tone(12000.0), rate);
        assert!(rms(&high[1000..15000]) < 0.01);
    }
}
