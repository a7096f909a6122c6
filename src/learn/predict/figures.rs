//! The figures of a prediction, like the paper's Fig. 5-7: the measured and predicted paths
//! ([`paths_svg`]) and the errors against time ([`errors_svg`]), for a few trials spread over the list.

use super::Prediction;
use crate::data::PreparedTrial;
use crate::plot::{Figure, Panel, PALETTE};

/// Trials to draw: up to `max` spread evenly over the list (first and last included).
fn pick(n: usize, max: usize) -> Vec<usize> {
    if n <= max {
        return (0..n).collect();
    }
    let mut v: Vec<usize> = (0..max).map(|k| k * (n - 1) / (max - 1).max(1)).collect();
    v.dedup();
    v
}

/// `paths.svg`: for up to `max_trials` trials (spread over the list), the measured path, the open-loop
/// prediction (dashed) and the prediction with feedback (its windows as separate lines, each starting at
/// the measured pose), like the paper's Fig. 5-7. `trials` are the prepared trials predicted, in order.
pub fn paths_svg(prediction: &Prediction, trials: &[PreparedTrial], max_trials: usize) -> String {
    let mut fig = Figure::new(3, 340.0, 320.0);
    for k in pick(prediction.trials.len().min(trials.len()), max_trials.max(1)) {
        let (p, t) = (&prediction.trials[k], &trials[k]);
        let mut panel = Panel::new(&format!("trial {}", p.trial), "x (m)", "y (m)").equal_aspect();
        let actual: Vec<[f64; 2]> = t.state.iter().map(|s| [s[0], s[1]]).collect();
        panel.line(&actual, PALETTE[7], 1.6).legend("measured", PALETTE[7]);
        panel.marker(actual[0], PALETTE[7], 3.0);
        let open: Vec<[f64; 2]> = p.open_loop.poses.iter().map(|q| [q[0], q[1]]).collect();
        panel.dashed(&open, PALETTE[1], 1.4).legend("open loop", PALETTE[1]);
        if let Some(f) = &p.feedback {
            for seg in f.segments(&t.state) {
                panel.line(&seg, PALETTE[0], 1.2);
                panel.marker(seg[0], PALETTE[0], 2.0);
            }
            panel.legend("feedback", PALETTE[0]);
        }
        fig.push(panel);
    }
    fig.to_svg()
}

/// `errors.svg`: position and heading error against time since the trial's start, for up to
/// `max_trials` trials (spread over the list), open loop (dashed) and with feedback (solid).
pub fn errors_svg(prediction: &Prediction, trials: &[PreparedTrial], max_trials: usize) -> String {
    let mut fig = Figure::new(2, 480.0, 260.0);
    let chosen = pick(prediction.trials.len().min(trials.len()), max_trials.max(1));
    let mut pos = Panel::new(
        "position error (dashed: open loop, solid: feedback)",
        "time since start (s)",
        "m",
    );
    let mut head = Panel::new(
        "heading error (dashed: open loop, solid: feedback)",
        "time since start (s)",
        "rad",
    );
    for (c, &k) in chosen.iter().enumerate() {
        let (p, t) = (&prediction.trials[k], &trials[k]);
        let color = PALETTE[c % 7];
        let time: Vec<f64> = t.time[1..].iter().map(|x| x - t.time[0]).collect();
        let series = |e: &[f64]| -> Vec<[f64; 2]> { time.iter().zip(e).map(|(x, y)| [*x, *y]).collect() };
        pos.dashed(&series(&p.open_loop.position_error), color, 1.0);
        head.dashed(&series(&p.open_loop.heading_error), color, 1.0);
        if let Some(f) = &p.feedback {
            pos.line(&series(&f.position_error), color, 1.2);
            head.line(&series(&f.heading_error), color, 1.2);
        }
        pos.legend(&format!("trial {}", p.trial), color);
    }
    fig.push(pos);
    fig.push(head);
    fig.to_svg()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pick_spreads_and_includes_the_ends() {
        assert_eq!(pick(3, 6), vec![0, 1, 2]);
        assert_eq!(pick(10, 4), vec![0, 3, 6, 9]);
    }
}
