//! A small SVG chart writer: panels with axes and ticks, polylines, markers, filled polygons,
//! histograms and legends. Dependency-free, deterministic output (figures diff cleanly).

use std::fmt::Write;

/// A colour as an SVG colour string.
pub type Color = &'static str;

/// A qualitative palette (colour-blind friendly, Okabe-Ito).
pub const PALETTE: [Color; 8] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000",
];

enum Item {
    Line {
        pts: Vec<[f64; 2]>,
        color: String,
        width: f64,
        dash: bool,
    },
    Polygon {
        pts: Vec<[f64; 2]>,
        fill: String,
        stroke: String,
        opacity: f64,
    },
    Marker {
        at: [f64; 2],
        color: String,
        r: f64,
    },
    Text {
        at: [f64; 2],
        text: String,
        size: f64,
    },
}

/// One chart panel in data coordinates.
pub struct Panel {
    title: String,
    xlabel: String,
    ylabel: String,
    items: Vec<Item>,
    legend: Vec<(String, String)>,
    equal_aspect: bool,
    xlim: Option<(f64, f64)>,
    ylim: Option<(f64, f64)>,
}

impl Panel {
    /// An empty panel.
    pub fn new(title: &str, xlabel: &str, ylabel: &str) -> Self {
        Self {
            title: title.into(),
            xlabel: xlabel.into(),
            ylabel: ylabel.into(),
            items: Vec::new(),
            legend: Vec::new(),
            equal_aspect: false,
            xlim: None,
            ylim: None,
        }
    }

    /// Keep one metre one metre in both directions (maps of rooms).
    pub fn equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }

    /// Fix the x range.
    pub fn xlim(mut self, lo: f64, hi: f64) -> Self {
        self.xlim = Some((lo, hi));
        self
    }

    /// Fix the y range.
    pub fn ylim(mut self, lo: f64, hi: f64) -> Self {
        self.ylim = Some((lo, hi));
        self
    }

    /// A polyline.
    pub fn line(&mut self, pts: &[[f64; 2]], color: &str, width: f64) -> &mut Self {
        self.items.push(Item::Line {
            pts: pts.to_vec(),
            color: color.into(),
            width,
            dash: false,
        });
        self
    }

    /// A dashed polyline.
    pub fn dashed(&mut self, pts: &[[f64; 2]], color: &str, width: f64) -> &mut Self {
        self.items.push(Item::Line {
            pts: pts.to_vec(),
            color: color.into(),
            width,
            dash: true,
        });
        self
    }

    /// A filled polygon.
    pub fn polygon(&mut self, pts: &[[f64; 2]], fill: &str, stroke: &str, opacity: f64) -> &mut Self {
        self.items.push(Item::Polygon {
            pts: pts.to_vec(),
            fill: fill.into(),
            stroke: stroke.into(),
            opacity,
        });
        self
    }

    /// A round marker.
    pub fn marker(&mut self, at: [f64; 2], color: &str, r: f64) -> &mut Self {
        self.items.push(Item::Marker {
            at,
            color: color.into(),
            r,
        });
        self
    }

    /// A text label at a data position.
    pub fn text(&mut self, at: [f64; 2], text: &str, size: f64) -> &mut Self {
        self.items.push(Item::Text {
            at,
            text: text.into(),
            size,
        });
        self
    }

    /// A histogram of `values` over `bins` bins, drawn as a step outline scaled to a density.
    pub fn histogram(&mut self, values: &[f64], bins: usize, color: &str) -> &mut Self {
        let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        if finite.is_empty() || bins == 0 {
            return self;
        }
        let (lo, hi) = finite
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        let w = ((hi - lo) / bins as f64).max(1e-12);
        let mut counts = vec![0usize; bins];
        for v in &finite {
            counts[(((v - lo) / w) as usize).min(bins - 1)] += 1;
        }
        let scale = 1.0 / (finite.len() as f64 * w);
        let mut pts = vec![[lo, 0.0]];
        for (i, c) in counts.iter().enumerate() {
            let x0 = lo + i as f64 * w;
            pts.push([x0, *c as f64 * scale]);
            pts.push([x0 + w, *c as f64 * scale]);
        }
        pts.push([hi, 0.0]);
        self.polygon(&pts, color, color, 0.35)
    }

    /// Add a legend entry.
    pub fn legend(&mut self, label: &str, color: &str) -> &mut Self {
        self.legend.push((label.into(), color.into()));
        self
    }

    fn bounds(&self) -> ([f64; 2], [f64; 2]) {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut take = |p: &[f64; 2]| {
            if p[0].is_finite() && p[1].is_finite() {
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        };
        for it in &self.items {
            match it {
                Item::Line { pts, .. } | Item::Polygon { pts, .. } => pts.iter().for_each(&mut take),
                Item::Marker { at, .. } | Item::Text { at, .. } => take(at),
            }
        }
        for k in 0..2 {
            if !lo[k].is_finite() {
                (lo[k], hi[k]) = (0.0, 1.0);
            }
            if hi[k] - lo[k] < 1e-12 {
                (lo[k], hi[k]) = (lo[k] - 0.5, hi[k] + 0.5);
            }
        }
        if let Some((a, b)) = self.xlim {
            (lo[0], hi[0]) = (a, b);
        }
        if let Some((a, b)) = self.ylim {
            (lo[1], hi[1]) = (a, b);
        }
        (lo, hi)
    }

    fn render(&self, out: &mut String, x0: f64, y0: f64, w: f64, h: f64) {
        let (ml, mr, mt, mb) = (58.0, 12.0, 26.0, 40.0);
        let (pw, ph) = (w - ml - mr, h - mt - mb);
        let (mut lo, mut hi) = self.bounds();
        let pad = |lo: &mut [f64; 2], hi: &mut [f64; 2], k: usize| {
            let d = 0.04 * (hi[k] - lo[k]);
            lo[k] -= d;
            hi[k] += d;
        };
        if self.xlim.is_none() {
            pad(&mut lo, &mut hi, 0);
        }
        if self.ylim.is_none() {
            pad(&mut lo, &mut hi, 1);
        }
        let (mut sx, mut sy) = (pw / (hi[0] - lo[0]), ph / (hi[1] - lo[1]));
        if self.equal_aspect {
            let s = sx.min(sy);
            (sx, sy) = (s, s);
        }
        let px = |x: f64| x0 + ml + (x - lo[0]) * sx;
        let py = |y: f64| y0 + mt + ph - (y - lo[1]) * sy;
        let _ = writeln!(
            out,
            r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="none" stroke="#888"/>"##,
            x0 + ml,
            y0 + mt,
            pw,
            ph
        );
        let _ = writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" font-size="13" text-anchor="middle">{}</text>"#,
            x0 + ml + pw / 2.0,
            y0 + 16.0,
            esc(&self.title)
        );
        for (k, (a, b)) in [(lo[0], lo[0] + pw / sx), (lo[1], lo[1] + ph / sy)]
            .into_iter()
            .enumerate()
        {
            for t in ticks(a, b) {
                if k == 0 {
                    let x = px(t);
                    let _ = writeln!(
                        out,
                        r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#ccc"/><text x="{x:.1}" y="{:.1}" font-size="10" text-anchor="middle">{}</text>"##,
                        y0 + mt,
                        y0 + mt + ph,
                        y0 + mt + ph + 13.0,
                        fmt_tick(t)
                    );
                } else {
                    let y = py(t);
                    let _ = writeln!(
                        out,
                        r##"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ccc"/><text x="{:.1}" y="{:.1}" font-size="10" text-anchor="end">{}</text>"##,
                        x0 + ml,
                        x0 + ml + pw,
                        x0 + ml - 4.0,
                        y + 3.0,
                        fmt_tick(t)
                    );
                }
            }
        }
        let _ = writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" font-size="11" text-anchor="middle">{}</text>"#,
            x0 + ml + pw / 2.0,
            y0 + h - 8.0,
            esc(&self.xlabel)
        );
        let _ = writeln!(
            out,
            r#"<text transform="translate({:.1},{:.1}) rotate(-90)" font-size="11" text-anchor="middle">{}</text>"#,
            x0 + 14.0,
            y0 + mt + ph / 2.0,
            esc(&self.ylabel)
        );
        let _ = writeln!(
            out,
            r#"<clipPath id="c{:.0}_{:.0}"><rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}"/></clipPath><g clip-path="url(#c{:.0}_{:.0})">"#,
            x0,
            y0,
            x0 + ml,
            y0 + mt,
            pw,
            ph,
            x0,
            y0
        );
        let path = |pts: &[[f64; 2]]| {
            pts.iter()
                .filter(|p| p[0].is_finite() && p[1].is_finite())
                .map(|p| format!("{:.2},{:.2}", px(p[0]), py(p[1])))
                .collect::<Vec<_>>()
                .join(" ")
        };
        for it in &self.items {
            match it {
                Item::Polygon {
                    pts,
                    fill,
                    stroke,
                    opacity,
                } => {
                    let _ = writeln!(
                        out,
                        r#"<polygon points="{}" fill="{fill}" fill-opacity="{opacity}" stroke="{stroke}" stroke-width="1"/>"#,
                        path(pts)
                    );
                }
                Item::Line {
                    pts,
                    color,
                    width,
                    dash,
                } => {
                    let d = if *dash { r#" stroke-dasharray="5,3""# } else { "" };
                    let _ = writeln!(
                        out,
                        r#"<polyline points="{}" fill="none" stroke="{color}" stroke-width="{width}"{d}/>"#,
                        path(pts)
                    );
                }
                Item::Marker { at, color, r } => {
                    let _ = writeln!(
                        out,
                        r#"<circle cx="{:.2}" cy="{:.2}" r="{r}" fill="{color}"/>"#,
                        px(at[0]),
                        py(at[1])
                    );
                }
                Item::Text { at, text, size } => {
                    let _ = writeln!(
                        out,
                        r#"<text x="{:.2}" y="{:.2}" font-size="{size}">{}</text>"#,
                        px(at[0]),
                        py(at[1]),
                        esc(text)
                    );
                }
            }
        }
        let _ = writeln!(out, "</g>");
        for (i, (label, color)) in self.legend.iter().enumerate() {
            let (lx, ly) = (x0 + ml + pw - 150.0, y0 + mt + 14.0 + 15.0 * i as f64);
            let _ = writeln!(
                out,
                r#"<line x1="{lx:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{color}" stroke-width="3"/><text x="{:.1}" y="{:.1}" font-size="11">{}</text>"#,
                ly - 4.0,
                lx + 18.0,
                ly - 4.0,
                lx + 24.0,
                ly,
                esc(label)
            );
        }
    }
}

/// A figure: panels in a grid.
pub struct Figure {
    panels: Vec<Panel>,
    cols: usize,
    panel_size: (f64, f64),
}

impl Figure {
    /// A figure with `cols` panels per row, each `width x height` pixels.
    pub fn new(cols: usize, width: f64, height: f64) -> Self {
        Self {
            panels: Vec::new(),
            cols: cols.max(1),
            panel_size: (width, height),
        }
    }

    /// Add a panel.
    pub fn push(&mut self, p: Panel) {
        self.panels.push(p);
    }

    /// The SVG document.
    pub fn to_svg(&self) -> String {
        let rows = self.panels.len().div_ceil(self.cols).max(1);
        let (w, h) = self.panel_size;
        let (tw, th) = (w * self.cols.min(self.panels.len().max(1)) as f64, h * rows as f64);
        let mut out = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{tw:.0}\" height=\"{th:.0}\" viewBox=\"0 0 {tw:.0} {th:.0}\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
        );
        for (i, p) in self.panels.iter().enumerate() {
            p.render(&mut out, (i % self.cols) as f64 * w, (i / self.cols) as f64 * h, w, h);
        }
        out.push_str("</svg>\n");
        out
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

/// About five round tick values spanning `[a, b]`.
fn ticks(a: f64, b: f64) -> Vec<f64> {
    let span = (b - a).abs();
    if !(span.is_finite() && span > 0.0) {
        return vec![a];
    }
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 6.0)
        .unwrap_or(10.0 * mag);
    let start = (a.min(b) / step).ceil() as i64;
    let end = (a.max(b) / step).floor() as i64;
    (start..=end).map(|k| k as f64 * step).collect()
}

fn fmt_tick(t: f64) -> String {
    let s = format!("{t:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round() {
        assert_eq!(ticks(0.0, 5.0), vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        let t = ticks(0.0, 0.9);
        assert_eq!(t.len(), 5);
        assert!(
            t.iter()
                .zip([0.0, 0.2, 0.4, 0.6, 0.8])
                .all(|(a, b)| (a - b).abs() < 1e-12),
            "{t:?}"
        );
        assert_eq!(fmt_tick(0.30000000000000004), "0.3");
    }

    #[test]
    fn figure_is_well_formed_svg() {
        let mut p = Panel::new("a <b>", "x", "y");
        p.line(&[[0.0, 0.0], [1.0, 1.0]], PALETTE[0], 1.5)
            .marker([0.5, 0.5], PALETTE[1], 3.0)
            .legend("l", PALETTE[0]);
        p.histogram(&[0.0, 0.1, 0.1, 0.9, f64::NAN], 4, PALETTE[2]);
        let mut f = Figure::new(2, 300.0, 200.0);
        f.push(p);
        f.push(Panel::new("empty", "", "").equal_aspect());
        let s = f.to_svg();
        assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
        assert!(s.contains("a &lt;b&gt;") && s.contains("<polyline") && s.contains("<circle"));
        assert_eq!(s.matches("<svg").count(), 1);
    }
}
