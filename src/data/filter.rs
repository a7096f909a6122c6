//! Digital Butterworth low-pass design and zero-phase (forward-backward) filtering, matching
//! `scipy.signal.butter(order, cutoff, fs=fs)` and `scipy.signal.filtfilt(b, a, x)` with its default odd
//! padding. Checked against numbers computed with scipy in `tests/data/filter/`.

use nalgebra::{Complex, DMatrix, DVector};

/// Transfer-function coefficients `(b, a)` of a digital low-pass Butterworth filter, highest power first,
/// `a[0] = 1`: the analogue prototype's poles are scaled to the prewarped cut-off
/// `2 fs tan(pi cutoff / fs)` and mapped by the bilinear transform (all zeros at `z = -1`), as
/// `scipy.signal.butter`.
///
/// Errors (as text) unless `1 <= order <= 20` and `0 < cutoff_hz < sample_hz / 2`, all finite.
pub fn butter_lowpass(order: usize, cutoff_hz: f64, sample_hz: f64) -> Result<(Vec<f64>, Vec<f64>), String> {
    if !(1..=20).contains(&order) {
        return Err(format!("filter order {order} is outside 1..=20"));
    }
    if !(sample_hz.is_finite() && sample_hz > 0.0) {
        return Err(format!("sampling rate {sample_hz} Hz is not a positive finite number"));
    }
    let nyquist = sample_hz / 2.0;
    if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < nyquist) {
        return Err(format!(
            "cut-off {cutoff_hz} Hz must lie strictly between 0 and the Nyquist frequency {nyquist} Hz \
             (sampling at {sample_hz} Hz)"
        ));
    }
    let n = order;
    let fs2 = 2.0 * sample_hz;
    let warped = fs2 * (std::f64::consts::PI * cutoff_hz / sample_hz).tan();
    // Analogue prototype poles -exp(i pi m / 2n), m = -n+1, -n+3, ..., n-1, scaled to `warped`.
    let poles: Vec<Complex<f64>> = (0..n)
        .map(|j| {
            let m = -(n as f64) + 1.0 + 2.0 * j as f64;
            -Complex::from_polar(1.0, std::f64::consts::PI * m / (2.0 * n as f64)) * warped
        })
        .collect();
    let fs2c = Complex::new(fs2, 0.0);
    let digital: Vec<Complex<f64>> = poles.iter().map(|&p| (fs2c + p) / (fs2c - p)).collect();
    let denom: Complex<f64> = poles.iter().map(|&p| fs2c - p).product();
    let gain = (Complex::new(warped.powi(n as i32), 0.0) / denom).re;
    // b = gain * (z + 1)^n: binomial coefficients.
    let mut b = vec![0.0; n + 1];
    let mut c = 1.0f64;
    for (k, bk) in b.iter_mut().enumerate() {
        *bk = gain * c;
        c = c * (n - k) as f64 / (k + 1) as f64;
    }
    let a = poly(&digital).into_iter().map(|z| z.re).collect();
    Ok((b, a))
}

/// Coefficients (highest power first, leading 1) of the monic polynomial with these roots, as `numpy.poly`.
fn poly(roots: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let mut c = vec![Complex::new(1.0, 0.0)];
    for &r in roots {
        let mut next = vec![Complex::new(0.0, 0.0); c.len() + 1];
        for (k, &ck) in c.iter().enumerate() {
            next[k] += ck;
            next[k + 1] -= ck * r;
        }
        c = next;
    }
    c
}

/// Steady-state initial conditions of [`lfilter`] for a unit step input, as `scipy.signal.lfilter_zi`.
/// `b` and `a` are normalised by `a[0]` and padded to the same length; the result has one entry fewer.
pub fn lfilter_zi(b: &[f64], a: &[f64]) -> Vec<f64> {
    let (b, a) = normalise(b, a);
    let n = a.len();
    if n < 2 {
        return Vec::new();
    }
    let m = n - 1;
    // I - companion(a)^T: companion's first row is -a[1:], its subdiagonal ones.
    let mut ia = DMatrix::<f64>::identity(m, m);
    for i in 0..m {
        ia[(i, 0)] += a[i + 1];
        if i + 1 < m {
            ia[(i, i + 1)] -= 1.0;
        }
    }
    let rhs = DVector::from_iterator(m, (0..m).map(|i| b[i + 1] - a[i + 1] * b[0]));
    match ia.lu().solve(&rhs) {
        Some(z) => z.iter().copied().collect(),
        None => vec![0.0; m],
    }
}

/// `b` and `a` divided by `a[0]` and zero-padded to a common length.
fn normalise(b: &[f64], a: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = b.len().max(a.len());
    let a0 = a.first().copied().unwrap_or(1.0);
    let mut bn: Vec<f64> = b.iter().map(|x| x / a0).collect();
    let mut an: Vec<f64> = a.iter().map(|x| x / a0).collect();
    bn.resize(n, 0.0);
    an.resize(n, 0.0);
    (bn, an)
}

/// Filter `x` with the IIR filter `(b, a)` (direct form II transposed, as `scipy.signal.lfilter`), starting
/// from the state `zi` (one entry fewer than the longer of `b`, `a`; zeros when empty).
pub fn lfilter(b: &[f64], a: &[f64], x: &[f64], zi: &[f64]) -> Vec<f64> {
    let (b, a) = normalise(b, a);
    let n = a.len();
    let mut z = vec![0.0; n.saturating_sub(1)];
    for (zk, &v) in z.iter_mut().zip(zi) {
        *zk = v;
    }
    let mut y = Vec::with_capacity(x.len());
    for &xi in x {
        let yi = b[0] * xi + z.first().copied().unwrap_or(0.0);
        for k in 0..n.saturating_sub(1) {
            let next = if k + 1 < n - 1 { z[k + 1] } else { 0.0 };
            z[k] = b[k + 1] * xi + next - a[k + 1] * yi;
        }
        y.push(yi);
    }
    y
}

/// Zero-phase filtering, as `scipy.signal.filtfilt(b, a, x)` with its defaults: the signal is extended at
/// both ends by odd reflection (`2 x[0] - x[k]`) of `padlen = 3 max(len(a), len(b))` samples, filtered
/// forward from the steady state of its first sample, then backward from the steady state of the
/// forward output's last sample, and the padding is cut off.
///
/// Where scipy refuses a signal no longer than `padlen`, this shortens the padding to `x.len() - 1`
/// (what `filtfilt(..., padlen=len(x) - 1)` does). An empty signal gives an empty result.
pub fn filtfilt(b: &[f64], a: &[f64], x: &[f64]) -> Vec<f64> {
    let padlen = 3 * b.len().max(a.len());
    filtfilt_padded(b, a, x, padlen)
}

/// [`filtfilt`] with an explicit padding length (shortened to `x.len() - 1` when longer).
pub fn filtfilt_padded(b: &[f64], a: &[f64], x: &[f64], padlen: usize) -> Vec<f64> {
    let len = x.len();
    if len == 0 {
        return Vec::new();
    }
    let p = padlen.min(len - 1);
    let (first, last) = (x[0], x[len - 1]);
    let mut ext = Vec::with_capacity(len + 2 * p);
    ext.extend((1..=p).rev().map(|k| 2.0 * first - x[k]));
    ext.extend_from_slice(x);
    ext.extend((1..=p).map(|k| 2.0 * last - x[len - 1 - k]));
    let zi = lfilter_zi(b, a);
    let z0: Vec<f64> = zi.iter().map(|z| z * ext[0]).collect();
    let mut y = lfilter(b, a, &ext, &z0);
    y.reverse();
    let z1: Vec<f64> = zi.iter().map(|z| z * y[0]).collect();
    let mut y = lfilter(b, a, &y, &z1);
    y.reverse();
    y[p..p + len].to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dc_gain_is_one_and_nyquist_gain_is_zero() {
        for (order, fc, fs) in [(1, 1.0, 10.0), (2, 0.5, 7.3), (6, 1.0, 10.0), (6, 3.0, 10.0)] {
            let (b, a) = butter_lowpass(order, fc, fs).unwrap();
            let dc = b.iter().sum::<f64>() / a.iter().sum::<f64>();
            assert!((dc - 1.0).abs() < 1e-12, "{order} {fc} {fs}: dc gain {dc}");
            let alt = |c: &[f64]| {
                c.iter()
                    .enumerate()
                    .map(|(k, v)| if k % 2 == 0 { *v } else { -v })
                    .sum::<f64>()
            };
            assert!(alt(&b).abs() < 1e-12);
            assert_eq!(a[0], 1.0);
            assert_eq!(b.len(), order + 1);
        }
    }

    #[test]
    fn bad_settings_are_refused() {
        assert!(butter_lowpass(0, 1.0, 10.0).is_err());
        assert!(butter_lowpass(6, 5.0, 10.0).is_err());
        assert!(butter_lowpass(6, 0.0, 10.0).is_err());
        assert!(butter_lowpass(6, f64::NAN, 10.0).is_err());
        assert!(butter_lowpass(6, 1.0, f64::INFINITY).is_err());
    }

    #[test]
    fn filtfilt_keeps_constants_and_lines_and_handles_short_input() {
        let (b, a) = butter_lowpass(6, 1.0, 10.0).unwrap();
        let c = vec![3.5; 50];
        for y in filtfilt(&b, &a, &c) {
            assert!((y - 3.5).abs() < 1e-9);
        }
        // A straight line passes almost unchanged (odd extension continues it; the step-response initial
        // state leaves a small transient). scipy: y[0] = -2.0000573881776487, max |y - x| = 0.008736.
        let line: Vec<f64> = (0..60).map(|i| 0.25 * i as f64 - 2.0).collect();
        let y = filtfilt(&b, &a, &line);
        assert!((y[0] + 2.0000573881776487).abs() < 1e-12, "{}", y[0]);
        let worst = y.iter().zip(&line).map(|(y, x)| (y - x).abs()).fold(0.0, f64::max);
        assert!((worst - 0.008736).abs() < 1e-6, "{worst}");
        assert!(filtfilt(&b, &a, &[]).is_empty());
        let one = filtfilt(&b, &a, &[2.0]);
        assert!(one.len() == 1 && (one[0] - 2.0).abs() < 1e-9, "{one:?}");
        assert_eq!(filtfilt(&b, &a, &[1.0, 2.0, 4.0]).len(), 3);
    }

    #[test]
    fn lfilter_matches_a_hand_computed_first_order_filter() {
        // y[n] = 0.5 x[n] + 0.5 y[n-1]
        let y = lfilter(&[0.5], &[1.0, -0.5], &[1.0, 1.0, 1.0, 0.0], &[]);
        assert_eq!(y, vec![0.5, 0.75, 0.875, 0.4375]);
        // Steady state for a unit step: y = 1 from the start.
        let zi = lfilter_zi(&[0.5], &[1.0, -0.5]);
        let y = lfilter(&[0.5], &[1.0, -0.5], &[1.0, 1.0], &zi);
        assert!((y[0] - 1.0).abs() < 1e-15 && (y[1] - 1.0).abs() < 1e-15);
    }
}
