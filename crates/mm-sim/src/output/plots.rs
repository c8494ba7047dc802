//! SVG plots of a run (plotters, SVG backend only), the panels of the thesis' figures:
//! `path.svg` (end-effector path vs reference, with the walls), `arm_base.svg` (base
//! position in W and arm reach ρ over time), `rho.svg` (ρ with its band and limits),
//! `force.svg` (measured, true and desired force, and the offset p_f) and `error.svg`
//! (end-effector tracking error).

use super::Trace;
use crate::environment::Environment;
use plotters::prelude::*;
use std::path::Path;

/// One line of a chart.
struct Series<'a> {
    label: &'a str,
    x: &'a [f64],
    y: &'a [f64],
    color: RGBColor,
}

fn range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-6);
    (lo - pad, hi + pad)
}

fn chart(
    path: &Path,
    title: &str,
    xl: &str,
    yl: &str,
    series: &[Series<'_>],
    equal: bool,
) -> Result<(), String> {
    let err = |e: String| format!("{}: {e}", path.display());
    let (mut x0, mut x1) = range(series.iter().flat_map(|s| s.x.iter().copied()));
    let (mut y0, mut y1) = range(series.iter().flat_map(|s| s.y.iter().copied()));
    let (w, h) = (900u32, 500u32);
    if equal {
        // Same scale on both axes (paths): widen the shorter range.
        let sx = (x1 - x0) / w as f64;
        let sy = (y1 - y0) / h as f64;
        if sx > sy {
            let c = 0.5 * (y0 + y1);
            y0 = c - 0.5 * sx * h as f64;
            y1 = c + 0.5 * sx * h as f64;
        } else {
            let c = 0.5 * (x0 + x1);
            x0 = c - 0.5 * sy * w as f64;
            x1 = c + 0.5 * sy * w as f64;
        }
    }
    let root = SVGBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let mut ch = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(e.to_string()))?;
    ch.configure_mesh()
        .x_desc(xl)
        .y_desc(yl)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    for s in series {
        let color = s.color;
        ch.draw_series(LineSeries::new(
            s.x.iter()
                .zip(s.y)
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .map(|(a, b)| (*a, *b)),
            color.stroke_width(2),
        ))
        .map_err(|e| err(e.to_string()))?
        .label(s.label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
    }
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(e.to_string()))?;
    root.present().map_err(|e| err(e.to_string()))
}

const RED: RGBColor = RGBColor(214, 39, 40);
const BLUE: RGBColor = RGBColor(31, 119, 180);
const GREEN: RGBColor = RGBColor(44, 160, 44);
const GREY: RGBColor = RGBColor(120, 120, 120);
const ORANGE: RGBColor = RGBColor(255, 127, 14);

/// Writes the SVG plots of `trace` into `dir`.
///
/// # Errors
/// File or drawing errors, as text naming the file.
pub fn write_plots(dir: &Path, name: &str, trace: &Trace, env: &Environment) -> Result<(), String> {
    let t = trace.series("t");
    let ee = ["ee_x", "ee_y", "ee_z"].map(|c| trace.series(c));
    let rf = ["ref_x", "ref_y", "ref_z"].map(|c| trace.series(c));
    // The path plane: the two axes along which the reference moves most.
    let spread = |v: &[f64]| {
        let (a, b) = range(v.iter().copied());
        b - a
    };
    let mut axes = [0usize, 1, 2];
    axes.sort_by(|&a, &b| spread(&rf[b]).total_cmp(&spread(&rf[a])));
    let (ia, ib) = (axes[0].min(axes[1]), axes[0].max(axes[1]));
    let names = ["x [m]", "y [m]", "z [m]"];
    // Walls: their trace in the path plane, drawn as segments across the plot range.
    let mut wall_lines: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
    let (a0, a1) = range(ee[ia].iter().chain(rf[ia].iter()).copied());
    let (b0, b1) = range(ee[ib].iter().chain(rf[ib].iter()).copied());
    // Draw walls across the path's extent plus a margin, so a wall crossing a straight
    // path (zero extent in one axis) is still a visible segment.
    let pad = 0.25 * (a1 - a0).max(b1 - b0).max(1e-3);
    let (a0, a1, b0, b1) = (a0 - pad, a1 + pad, b0 - pad, b1 + pad);
    for w in env.walls() {
        let n = w.normal();
        let p = w.point();
        let (na, nb) = (n[ia], n[ib]);
        // In the plane: na (a − pa) + nb (b − pb) + n_c (c − pc) = 0 at c = mean of the path.
        let ic = 3 - ia - ib;
        let c_mean = ee[ic].iter().sum::<f64>() / ee[ic].len().max(1) as f64;
        let k = n.dot(&p) - n[ic] * c_mean;
        if nb.abs() > na.abs() {
            let f = |a: f64| (k - na * a) / nb;
            wall_lines.push((vec![a0, a1], vec![f(a0), f(a1)]));
        } else if na.abs() > 1e-12 {
            let f = |b: f64| (k - nb * b) / na;
            wall_lines.push((vec![f(b0), f(b1)], vec![b0, b1]));
        }
    }
    let mut series = vec![
        Series {
            label: "desired",
            x: &rf[ia],
            y: &rf[ib],
            color: RED,
        },
        Series {
            label: "actual",
            x: &ee[ia],
            y: &ee[ib],
            color: BLUE,
        },
    ];
    for (x, y) in &wall_lines {
        series.push(Series {
            label: "wall",
            x,
            y,
            color: GREY,
        });
    }
    chart(
        &dir.join("path.svg"),
        &format!("{name}: end-effector path"),
        names[ia],
        names[ib],
        &series,
        true,
    )?;

    let rho = trace.series("rho");
    let bx = trace.series("base_x");
    let by = trace.series("base_y");
    chart(
        &dir.join("arm_base.svg"),
        &format!("{name}: arm and base"),
        "t [s]",
        "[m]",
        &[
            Series {
                label: "arm reach rho (w.r.t. base)",
                x: &t,
                y: &rho,
                color: RED,
            },
            Series {
                label: "base x (world)",
                x: &t,
                y: &bx,
                color: BLACK,
            },
            Series {
                label: "base y (world)",
                x: &t,
                y: &by,
                color: GREY,
            },
        ],
        false,
    )?;
    let band_lo = trace.series("band_lo");
    let band_hi = trace.series("band_hi");
    let lo = trace.series("rho_lo");
    let hi = trace.series("rho_hi");
    chart(
        &dir.join("rho.svg"),
        &format!("{name}: redundancy parameter"),
        "t [s]",
        "rho [m]",
        &[
            Series {
                label: "rho",
                x: &t,
                y: &rho,
                color: BLUE,
            },
            Series {
                label: "band low",
                x: &t,
                y: &band_lo,
                color: GREEN,
            },
            Series {
                label: "band high",
                x: &t,
                y: &band_hi,
                color: GREEN,
            },
            Series {
                label: "rho_min",
                x: &t,
                y: &lo,
                color: GREY,
            },
            Series {
                label: "rho_max",
                x: &t,
                y: &hi,
                color: GREY,
            },
        ],
        false,
    )?;
    let norm = |cols: [&str; 3]| -> Vec<f64> {
        let s = cols.map(|c| trace.series(c));
        (0..t.len())
            .map(|k| (s[0][k].powi(2) + s[1][k].powi(2) + s[2][k].powi(2)).sqrt())
            .collect()
    };
    let fm = norm(["f_meas_x", "f_meas_y", "f_meas_z"]);
    let ft = norm(["f_true_x", "f_true_y", "f_true_z"]);
    let fd = norm(["f_d_x", "f_d_y", "f_d_z"]);
    chart(
        &dir.join("force.svg"),
        &format!("{name}: contact force |f|"),
        "t [s]",
        "[N]",
        &[
            Series {
                label: "desired",
                x: &t,
                y: &fd,
                color: RED,
            },
            Series {
                label: "measured",
                x: &t,
                y: &fm,
                color: ORANGE,
            },
            Series {
                label: "true",
                x: &t,
                y: &ft,
                color: BLUE,
            },
        ],
        false,
    )?;
    let pf = norm(["p_f_x", "p_f_y", "p_f_z"]);
    let err = trace.series("ee_err");
    chart(
        &dir.join("error.svg"),
        &format!("{name}: end-effector error and force offset"),
        "t [s]",
        "[m]",
        &[
            Series {
                label: "|p_WE - p_ref|",
                x: &t,
                y: &err,
                color: BLUE,
            },
            Series {
                label: "|p_f|",
                x: &t,
                y: &pf,
                color: RED,
            },
        ],
        false,
    )
}
