//! The Bode figure of a plant with a PI controller: drawn, with the loop's crossovers marked.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use ce150_study::bode;
use linear_analysis::StateSpace;
use linear_analysis::frequency::{self, log_grid};
use linear_analysis::interconnection::{Component, Connection, break_loop, connect};
use nalgebra::DMatrix;

fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

#[test]
fn the_figure_of_a_plant_with_a_pi_controller_is_drawn_with_its_margins() {
    let plant = StateSpace::new(
        names(&["x1", "x2"]),
        names(&["u"]),
        names(&["y"]),
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, -1.0]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    let pi = StateSpace::new(
        names(&["I"]),
        names(&["r", "y"]),
        names(&["u"]),
        DMatrix::zeros(1, 1),
        DMatrix::from_row_slice(1, 2, &[1.0, -1.0]),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_row_slice(1, 2, &[0.5, -0.5]),
    )
    .unwrap();
    let components = vec![
        Component {
            name: "plant".into(),
            model: plant,
        },
        Component {
            name: "controller".into(),
            model: pi,
        },
    ];
    let connections = vec![
        Connection {
            from: (1, 0),
            to: (0, 0),
        },
        Connection {
            from: (0, 0),
            to: (1, 1),
        },
    ];
    let closed = connect(&components, &connections).unwrap();
    let grid = log_grid(1e-2, 1e2);
    let all: Vec<usize> = (0..closed.states.len()).collect();
    let r = closed.input("controller.r").unwrap();
    let y = closed.output("plant.y").unwrap();
    let model_bode = frequency::bode(&closed.restrict(&all, &[r], &[y]), &grid).unwrap();
    let l = break_loop(&components, &connections, 0, (1e-2, 1e2)).unwrap();
    let loop_bode = frequency::bode(&l.transfer, &grid).unwrap();
    let figure = bode::figure("plant + PI", &model_bode, &[(&l, &loop_bode)]);
    assert_eq!(figure.groups.len(), 2);
    let label = &figure.groups[1].lines[0].label;
    assert!(label.contains("GM 6.02 dB at 1.414 rad/s"), "{label}");
    assert_eq!(figure.groups[1].lines[0].marks.len(), 2);
    let dir = tempfile::tempdir().unwrap();
    for name in ["bode.png", "bode.svg"] {
        let path = dir.path().join(name);
        figure.write(&path).unwrap();
        assert!(std::fs::metadata(&path).unwrap().len() > 10_000, "{name}");
    }
    if let Ok(keep) = std::env::var("BODE_FIGURE_OUT") {
        figure.write(std::path::Path::new(&keep)).unwrap();
    }
}
