//! Known answers of the charts: ranges, labels, legend placement.

use super::*;

#[test]
fn log_ranges_cover_whole_decades_and_drop_nonpositive_values() {
    assert_eq!(range([-2.5, 0.3].into_iter(), true), (-3.0, 1.0));
    assert_eq!(tx(-1.0, true), None);
    assert_eq!(tx(100.0, true), Some(2.0));
    assert_eq!(label(-3.0, true), "1e-3");
    assert_eq!(label(-2.5, true), "");
}

fn panel_with_inset(points: Vec<(f64, f64)>, corner: Corner) -> Panel {
    let inset = Panel {
        curves: vec![Curve {
            points: vec![(1.0, 1.0), (2.0, 2.0)],
            ..Curve::default()
        }],
        ..Panel::default()
    };
    Panel {
        curves: vec![Curve {
            points,
            ..Curve::default()
        }],
        inset: Some((Box::new(inset), corner)),
        ..Panel::default()
    }
}

#[test]
fn an_inset_moves_off_the_data_or_makes_room_above_it() {
    // A rising line: the upper-left corner is free and is kept.
    let rising: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, i as f64)).collect();
    let p = panel_with_inset(rising, Corner::UpperLeft);
    let l = layout(&p, 560, 420, false).unwrap();
    assert_eq!((l.inset, l.covered), (Some(Corner::UpperLeft), 0));
    // A falling line covers the upper left and lower right: another corner is chosen.
    let falling: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, 50.0 - i as f64)).collect();
    let p = panel_with_inset(falling, Corner::UpperLeft);
    let l = layout(&p, 560, 420, false).unwrap();
    assert_eq!(l.covered, 0);
    assert!(
        matches!(l.inset, Some(Corner::UpperRight | Corner::LowerLeft)),
        "{l:?}"
    );
    // Data everywhere: the y axis grows above the data until a corner is free.
    let grid: Vec<(f64, f64)> = (0..400)
        .map(|i| ((i % 20) as f64, (i / 20) as f64))
        .collect();
    let p = panel_with_inset(grid, Corner::LowerRight);
    let l = layout(&p, 560, 420, false).unwrap();
    assert_eq!(l.covered, 0);
    let ((_, _), (_, data_top)) = data_ranges(&p);
    assert!(l.y_top > data_top, "{} {data_top}", l.y_top);
    // The corner of the panel's own legend is never taken, even where it is free.
    let rising: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, i as f64)).collect();
    let mut p = panel_with_inset(rising, Corner::LowerRight);
    p.curves[0].label = "rising".into();
    p.legend = Some(Corner::LowerRight);
    let l = layout(&p, 560, 420, false).unwrap();
    assert_eq!(l.covered, 0);
    assert_eq!(l.legend, Some(Corner::LowerRight));
    assert_ne!(l.inset, Some(Corner::LowerRight));
}

#[test]
fn a_legend_moves_off_the_data() {
    // A falling line through the upper left: the legend asked there goes elsewhere.
    let falling: Vec<(f64, f64)> = (0..50).map(|i| (i as f64, 50.0 - i as f64)).collect();
    let mut p = Panel {
        curves: vec![Curve {
            label: "a long label for a falling line".into(),
            points: falling,
            ..Curve::default()
        }],
        legend: Some(Corner::UpperLeft),
        ..Panel::default()
    };
    let l = layout(&p, 560, 420, false).unwrap();
    assert_eq!(l.covered, 0);
    assert!(
        matches!(l.legend, Some(Corner::UpperRight | Corner::LowerLeft)),
        "{l:?}"
    );
    // Its box is where plotters draws it: at the requested corner of a free panel the
    // drawn SVG's legend rectangle starts 5 pixels in from the plotting area.
    p.curves[0].points = vec![(0.0, 0.0), (1.0, 0.0)];
    let (px, py) = plot_rect(560, 420, &p, false);
    let size = legend_size(&p, false).unwrap().unwrap();
    let b = legend_box(&px, &py, size, Corner::UpperLeft);
    let svg = draw(&[p.clone()], 1, (560, 420)).unwrap();
    let rect = format!(
        r#"<rect x="{}" y="{}" width="{}" height="{}""#,
        b.0, b.1, size.0, size.1
    );
    assert!(svg.contains(&rect), "{rect} not in {svg}");
}

#[test]
fn a_chart_names_its_curves() {
    let p = Panel {
        title: "t".into(),
        x_log: true,
        y_log: true,
        curves: vec![Curve {
            label: "kappa = 1e-5".into(),
            points: vec![(1e-3, 1e-4), (1e-1, 1e-2)],
            ..Curve::default()
        }],
        legend: Some(Corner::UpperLeft),
        ..Panel::default()
    };
    let svg = draw(&[p], 1, (400, 300)).unwrap();
    assert!(svg.contains("kappa = 1e-5"));
    assert!(svg.contains("1e-3"));
}
