//! Convergence diagnostics of MCMC draws: rank-normalised split R-hat and bulk and tail effective
//! sample sizes (Vehtari, Gelman, Simpson, Carpenter and Bürkner 2021), computed exactly as ArviZ
//! computes them (`az.rhat(method="rank")`, `az.ess(method="bulk")`, `az.ess(method="tail")`), so
//! numbers can be compared side by side with PyMC runs.
//!
//! Draws are given per chain: `chains[c][i]` is draw `i` of chain `c`; all chains have one length.
//!
//! ```
//! use pamkit::learn::diagnostics::{ess_bulk, rhat};
//! // two chains that agree: R-hat near 1, ESS near the number of draws for independent draws
//! let a: Vec<f64> = (0..200).map(|i| ((i * 7919) % 200) as f64).collect();
//! let b: Vec<f64> = (0..200).map(|i| ((i * 104729 + 13) % 200) as f64).collect();
//! let chains = [a.as_slice(), b.as_slice()];
//! assert!(rhat(&chains) < 1.05);
//! assert!(ess_bulk(&chains) > 100.0);
//! ```

use statrs::distribution::{ContinuousCDF, Normal};

/// Rank-normalised split R-hat: the larger of the bulk R-hat (of rank-normalised split chains) and the
/// tail R-hat (of the split draws folded about their median). `NaN` for fewer than 2 chains or 4 draws.
pub fn rhat(chains: &[&[f64]]) -> f64 {
    if chains.len() < 2 || !valid(chains, 4) {
        return f64::NAN;
    }
    let split = split_chains(chains);
    let bulk = rhat_basic(&z_scale(&split));
    let median = quantile(&split.concat(), 0.5);
    let folded: Vec<Vec<f64>> = split
        .iter()
        .map(|c| c.iter().map(|x| (x - median).abs()).collect())
        .collect();
    let tail = rhat_basic(&z_scale(&folded));
    bulk.max(tail)
}

/// Bulk effective sample size: the ESS of the rank-normalised split chains.
pub fn ess_bulk(chains: &[&[f64]]) -> f64 {
    if !valid(chains, 4) {
        return f64::NAN;
    }
    ess(&z_scale(&split_chains(chains)))
}

/// Tail effective sample size: the smaller ESS of the indicators of the 5 % and 95 % quantiles.
pub fn ess_tail(chains: &[&[f64]]) -> f64 {
    if !valid(chains, 4) {
        return f64::NAN;
    }
    let all = flatten(chains);
    let (q05, q95) = (quantile(&all, 0.05), quantile(&all, 0.95));
    let ind = |q: f64| -> Vec<Vec<f64>> {
        chains
            .iter()
            .map(|c| c.iter().map(|&x| if x <= q { 1.0 } else { 0.0 }).collect())
            .collect()
    };
    let lo = ess(&split_chains(&as_slices(&ind(q05))));
    let hi = ess(&split_chains(&as_slices(&ind(q95))));
    lo.min(hi)
}

/// The `p`-quantile with linear interpolation between order statistics (numpy's default).
pub fn quantile(values: &[f64], p: f64) -> f64 {
    let mut v: Vec<f64> = values.to_vec();
    v.sort_by(f64::total_cmp);
    quantile_sorted(&v, p)
}

/// [`quantile`] of already sorted values.
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

fn valid(chains: &[&[f64]], min_draws: usize) -> bool {
    !chains.is_empty()
        && chains.iter().all(|c| c.len() == chains[0].len())
        && chains[0].len() >= min_draws
        && chains.iter().all(|c| c.iter().all(|x| x.is_finite()))
}

fn as_slices(v: &[Vec<f64>]) -> Vec<&[f64]> {
    v.iter().map(|c| c.as_slice()).collect()
}

fn flatten(chains: &[&[f64]]) -> Vec<f64> {
    chains.iter().flat_map(|c| c.iter().copied()).collect()
}

/// Each chain split into its first and last halves (the middle draw dropped for odd lengths).
fn split_chains(chains: &[&[f64]]) -> Vec<Vec<f64>> {
    let n = chains[0].len();
    let half = n / 2;
    chains
        .iter()
        .flat_map(|c| [c[..half].to_vec(), c[n - half..].to_vec()])
        .collect()
}

/// Rank-normalise all draws together: `Phi^-1((rank - 3/8) / (S + 1/4))`, ties by average rank.
fn z_scale(chains: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let all: Vec<f64> = chains.iter().flat_map(|c| c.iter().copied()).collect();
    let s = all.len();
    let mut order: Vec<usize> = (0..s).collect();
    order.sort_by(|&a, &b| all[a].total_cmp(&all[b]));
    let mut rank = vec![0.0; s];
    let mut i = 0;
    while i < s {
        let mut j = i;
        while j + 1 < s && all[order[j + 1]] == all[order[i]] {
            j += 1;
        }
        let avg = 0.5 * ((i + 1) + (j + 1)) as f64;
        for &k in &order[i..=j] {
            rank[k] = avg;
        }
        i = j + 1;
    }
    let normal = Normal::standard();
    let mut out = Vec::with_capacity(chains.len());
    let mut k = 0;
    for c in chains {
        out.push(
            (0..c.len())
                .map(|_| {
                    let z = normal.inverse_cdf((rank[k] - 0.375) / (s as f64 + 0.25));
                    k += 1;
                    z
                })
                .collect(),
        );
    }
    out
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn var(x: &[f64], ddof: f64) -> f64 {
    let m = mean(x);
    x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() as f64 - ddof)
}

/// Classic R-hat of (already split) chains.
fn rhat_basic(chains: &[Vec<f64>]) -> f64 {
    let n = chains[0].len() as f64;
    let means: Vec<f64> = chains.iter().map(|c| mean(c)).collect();
    let within = chains.iter().map(|c| var(c, 1.0)).sum::<f64>() / chains.len() as f64;
    let between = n * var(&means, 1.0);
    ((between / within + n - 1.0) / n).sqrt()
}

/// Autocovariance at lag `t` with the 1/n normalisation, of a centred chain.
fn autocov(centered: &[f64], t: usize) -> f64 {
    let n = centered.len();
    if t >= n {
        return 0.0;
    }
    centered[..n - t]
        .iter()
        .zip(&centered[t..])
        .map(|(a, b)| a * b)
        .sum::<f64>()
        / n as f64
}

/// Effective sample size with Geyer's initial monotone sequence, over chains of equal length.
fn ess(chains: &[Vec<f64>]) -> f64 {
    let all: Vec<f64> = chains.iter().flat_map(|c| c.iter().copied()).collect();
    let (min, max) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    if max - min < 1e-15 {
        return all.len() as f64;
    }
    let m = chains.len();
    let n = chains[0].len();
    let centered: Vec<Vec<f64>> = chains
        .iter()
        .map(|c| {
            let mu = mean(c);
            c.iter().map(|x| x - mu).collect()
        })
        .collect();
    let mean_acov = |t: usize| centered.iter().map(|c| autocov(c, t)).sum::<f64>() / m as f64;
    let nf = n as f64;
    let mean_var = mean_acov(0) * nf / (nf - 1.0);
    let mut var_plus = mean_var * (nf - 1.0) / nf;
    if m > 1 {
        let means: Vec<f64> = chains.iter().map(|c| mean(c)).collect();
        var_plus += var(&means, 1.0);
    }
    let mut rho = vec![0.0; n];
    let mut rho_even = 1.0;
    rho[0] = rho_even;
    let mut rho_odd = 1.0 - (mean_var - mean_acov(1)) / var_plus;
    if n > 1 {
        rho[1] = rho_odd;
    }
    let mut t = 1;
    while t + 3 < n && rho_even + rho_odd > 0.0 {
        rho_even = 1.0 - (mean_var - mean_acov(t + 1)) / var_plus;
        rho_odd = 1.0 - (mean_var - mean_acov(t + 2)) / var_plus;
        if rho_even + rho_odd >= 0.0 {
            rho[t + 1] = rho_even;
            rho[t + 2] = rho_odd;
        }
        t += 2;
    }
    let max_t = t as isize - 2;
    if rho_even > 0.0 && max_t + 1 >= 0 && ((max_t + 1) as usize) < n {
        rho[(max_t + 1) as usize] = rho_even;
    }
    let mut t = 1isize;
    while t <= max_t - 2 {
        let (a, b) = ((t + 1) as usize, (t + 2) as usize);
        let (c, d) = ((t - 1) as usize, t as usize);
        if rho[a] + rho[b] > rho[c] + rho[d] {
            rho[a] = (rho[c] + rho[d]) / 2.0;
            rho[b] = rho[a];
        }
        t += 2;
    }
    let total = (m * n) as f64;
    let upto = (max_t + 1).max(0) as usize;
    let mut tau = -1.0 + 2.0 * rho[..upto.min(n)].iter().sum::<f64>();
    if upto < n {
        tau += rho[upto];
    }
    let tau = tau.max(1.0 / total.log10());
    if rho.iter().any(|r| r.is_nan()) {
        return f64::NAN;
    }
    total / tau
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_matches_numpy_linear() {
        let v = [3.0, 1.0, 2.0, 4.0];
        assert_eq!(quantile(&v, 0.5), 2.5);
        assert!((quantile(&v, 0.05) - 1.15).abs() < 1e-12);
    }

    #[test]
    fn shifted_chain_raises_rhat() {
        let a: Vec<f64> = (0..400).map(|i| ((i * 37) % 101) as f64 / 100.0).collect();
        let b: Vec<f64> = a.iter().map(|x| x + 2.0).collect();
        assert!(rhat(&[&a, &b]) > 1.5);
        assert!(rhat(&[&a, &a[..].iter().rev().copied().collect::<Vec<_>>()]) < 1.02);
    }

    #[test]
    fn constant_and_short_inputs() {
        let c = vec![1.0; 50];
        assert_eq!(ess_bulk(&[&c, &c]), 100.0);
        assert!(rhat(&[&[1.0, 2.0]]).is_nan());
        assert!(rhat(&[&[1.0, 2.0, 3.0, 4.0, 5.0]]).is_nan());
        assert!(rhat(&[&[1.0, 2.0, 3.0, 4.0, 5.0]]).is_nan());
        assert!(ess_tail(&[&[1.0, f64::NAN, 2.0, 3.0]]).is_nan());
    }
}
