//! The figure of a real sign-law run, checked pixel by pixel: the same code path as
//! `orchestrator scenario step --switching sign --plot` (the study run, then the figure of the
//! panels its system's study annotation lists), drawn into memory.
//!
//! - nothing coloured lies outside the panels' plot areas (the lines are clipped to them);
//! - in the panel of u1, in every pixel column left of the legend, the line's band spans the
//!   rows of the smallest and largest u1 of that column's samples (the envelope decimation shows
//!   the chattering as its true band), and no more than the samples next to the column reach.
//!
//! Needs the packaged FMUs and systems (`cargo xtask fmus`); without them it prints a note, unless
//! ORCHESTRATOR_REQUIRE_FMUS is set (as `cargo xtask test` does), then it fails.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;

use ce150_study::plot::{self, RgbFigure, pixel_column};
use ce150_study::run::{self, ControllerChoice, StudyRequest};
use ce150_study::scenarios;
use cosim_master::Silent;

fn packaged_dir() -> Option<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu");
    if dir.join("ce150-fisc.ssp").exists() {
        return Some(dir);
    }
    if std::env::var_os("ORCHESTRATOR_REQUIRE_FMUS").is_some() {
        panic!("{} has no ce150-fisc.ssp", dir.display());
    }
    println!("note: figure pixels skipped: run `cargo xtask fmus`");
    None
}

/// A pixel that carries colour (the palette), not white, grey or black (text, axes, grid,
/// limits).
fn coloured(pixel: &[u8]) -> bool {
    let max = pixel.iter().copied().max().unwrap();
    let min = pixel.iter().copied().min().unwrap();
    max - min > 40
}

#[test]
fn the_sign_law_figure_shows_the_true_band_of_u_inside_its_panels() {
    let Some(fmus) = packaged_dir() else {
        return;
    };
    let request = StudyRequest {
        search_dirs: vec![fmus],
        ..StudyRequest::new(scenarios::scenario("step").unwrap())
    }
    .with_controller(&ControllerChoice {
        name: "fisc".into(),
        variant: Some("sign".into()),
    });
    let study = run::run(&request, &mut Silent).unwrap();
    let columns = |name: &str| study.run.results.column(name);
    let figure = plot::run_figure("step, sign law", &study.layout.panels, &columns, &|name| {
        study.start_value(name)
    })
    .unwrap();
    let RgbFigure {
        pixels,
        size: (width, height),
        panels,
    } = figure.rgb().unwrap();
    let pixel = |x: i32, y: i32| {
        let i = (y as usize * width as usize + x as usize) * 3;
        &pixels[i..i + 3]
    };
    let inside = |x: i32, y: i32| {
        panels.iter().any(|g| {
            let (x0, y0, x1, y1) = g.plot_area;
            (x0..x1).contains(&x) && (y0..y1).contains(&y)
        })
    };
    let outside = (0..height as i32)
        .flat_map(|y| (0..width as i32).map(move |x| (x, y)))
        .filter(|&(x, y)| coloured(pixel(x, y)) && !inside(x, y))
        .count();
    assert_eq!(outside, 0, "coloured pixels outside the plot areas");

    let time = columns("time").unwrap();
    let u = columns("controller.u1").unwrap();
    let g = panels
        .iter()
        .find(|g| g.title.contains("control u1"))
        .unwrap();
    let (x0, y0, x1, y1) = g.plot_area;
    let n = (x1 - x0) as usize;
    // The samples of each pixel column.
    let mut first = vec![usize::MAX; n];
    let mut last = vec![0; n];
    for (i, t) in time.iter().enumerate() {
        let c = pixel_column(*t, g.x_range, n);
        first[c] = first[c].min(i);
        last[c] = last[c].max(i);
    }
    let extremes = |range: std::ops::RangeInclusive<usize>| {
        u[range]
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(*v), hi.max(*v))
            })
    };
    let mut widest: f64 = 0.0;
    // Left of the legend (upper right): the first 60 % of the columns.
    for c in 1..n * 6 / 10 {
        if first[c] == usize::MAX {
            continue;
        }
        let x = x0 + c as i32;
        let (lo, hi) = extremes(first[c]..=last[c]);
        let (outer_lo, outer_hi) =
            extremes(first[c].saturating_sub(1)..=(last[c] + 1).min(u.len() - 1));
        let rows: Vec<i32> = (y0..y1).filter(|&y| coloured(pixel(x, y))).collect();
        assert!(!rows.is_empty(), "column {c}: nothing drawn");
        let (top, bottom) = (f64::from(rows[0]), f64::from(*rows.last().unwrap()));
        assert!(
            top <= g.row_of(hi) + 1.5 && bottom >= g.row_of(lo) - 1.5,
            "column {c}: band {top}..{bottom} does not cover u1 in {lo:.4}..{hi:.4} (rows {:.1}..{:.1})",
            g.row_of(hi),
            g.row_of(lo)
        );
        assert!(
            top >= g.row_of(outer_hi) - 1.5 && bottom <= g.row_of(outer_lo) + 1.5,
            "column {c}: band {top}..{bottom} wider than the data (rows {:.1}..{:.1})",
            g.row_of(outer_hi),
            g.row_of(outer_lo)
        );
        widest = widest.max(bottom - top);
    }
    // The sign law chatters: u1's band (about +-0.03 MU on a 2.4 MU axis) is many pixels high,
    // not the one-pixel line that a law without chattering draws.
    assert!(widest > 8.0, "widest band {widest} px");
}
