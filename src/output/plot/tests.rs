use super::layout::{nearest_nice, nice_step, tick_label};
use super::*;
use crate::scene::load_str;

fn scene(obstacles: &str) -> SceneDef {
    // The robot starts in a corner, clear of the obstacles under test: the validator rejects
    // a robot that starts inside one.
    let text = format!(
        r#"(name: "plot_test", world: (floor: (size: (12.0, 12.0))), obstacles: [{obstacles}],
            robot: (start: (x: -5.0, y: -5.0)))"#
    );
    load_str(&text, Path::new("plot_test.ron")).expect("test scene")
}

fn data<'a>(scene: &'a SceneDef, human: &'a [(f64, f64)], robot: &'a [(f64, f64)]) -> PlotData<'a> {
    PlotData {
        scene,
        human,
        robot,
        dummy_points: &[],
        state_changes: &[],
        title: "",
    }
}

fn px_at(lay: &Layout, x: f64, y: f64) -> (u32, u32) {
    let (px, py) = lay.view.px(x, y);
    (px.floor() as u32, py.floor() as u32)
}

fn is_ink(p: &Rgb<u8>) -> bool {
    p.0.iter().all(|c| *c < 120)
}

/// Pixels of exactly colour `c` along the row and the column through world point (x, y).
fn runs(img: &RgbImage, lay: &Layout, x: f64, y: f64, c: Rgb<u8>) -> (usize, usize) {
    let (px, py) = px_at(lay, x, y);
    let row = (0..img.width())
        .filter(|&i| *img.get_pixel(i, py) == c)
        .count();
    let col = (0..img.height())
        .filter(|&j| *img.get_pixel(px, j) == c)
        .count();
    (row, col)
}

#[test]
fn path_pixels_have_the_path_colours() {
    let sc = scene("");
    let human = [(-2.0, 1.0), (0.0, 1.0), (2.0, 1.0)];
    let robot = [(-2.0, -1.0), (-0.3, -1.0), (0.4, -1.0), (2.0, -1.0)];
    let d = data(&sc, &human, &robot);
    let img = plot_trajectory(&d, 800, 600);
    let lay = Layout::new(&d, 800, 600);
    for x in [-1.0, 0.0, 1.3] {
        let (px, py) = px_at(&lay, x, 1.0);
        assert_eq!(*img.get_pixel(px, py), PERSON_COLOUR, "person at x = {x}");
        let (px, py) = px_at(&lay, x, -1.0);
        assert_eq!(*img.get_pixel(px, py), ROBOT_COLOUR, "robot at x = {x}");
    }
    // Half-way between the paths there is no path.
    let (px, py) = px_at(&lay, 0.5, 0.0);
    assert_ne!(*img.get_pixel(px, py), PERSON_COLOUR);
    assert_ne!(*img.get_pixel(px, py), ROBOT_COLOUR);
}

#[test]
fn obstacle_centres_have_their_colours() {
    let sc = scene(
        "Box(center: (1.0, 2.0), size: (0.6, 0.6, 1.0), yaw_deg: 30.0, color: (0.0, 0.0, 1.0)),
         Cylinder(center: (-1.0, 2.0), radius: 0.3, color: (1.0, 1.0, 0.0)),
         Wall(from: (-2.0, -2.0), to: (2.0, -2.0), thickness: 0.2)",
    );
    let human = [(-2.0, 0.0), (2.0, 0.0)];
    let d = data(&sc, &human, &[]);
    let img = plot_trajectory(&d, 640, 480);
    let lay = Layout::new(&d, 640, 480);
    for (x, y, c) in [
        (1.0, 2.0, [0.0, 0.0, 1.0]),
        (-1.0, 2.0, [1.0, 1.0, 0.0]),
        (0.5, -2.0, crate::scene::OBSTACLE_GREEN),
    ] {
        let (px, py) = px_at(&lay, x, y);
        assert_eq!(*img.get_pixel(px, py), srgb8(c), "obstacle at ({x}, {y})");
    }
    // The wall runs half a thickness past its end (as in world::build), not further.
    let (px, py) = px_at(&lay, 2.08, -2.0);
    assert_eq!(*img.get_pixel(px, py), srgb8(crate::scene::OBSTACLE_GREEN));
    let (px, py) = px_at(&lay, 2.2, -2.0);
    assert_ne!(*img.get_pixel(px, py), srgb8(crate::scene::OBSTACLE_GREEN));
    assert_eq!(srgb8([0.0, 0.8, 0.0]).0, [0, 231, 0]);
}

#[test]
fn a_unit_square_box_is_square_on_the_image() {
    let sc = scene("Box(center: (0.0, 0.0), size: (1.0, 1.0, 1.0), color: (0.0, 0.0, 1.0))");
    // A path much wider than tall: the scale still has to be the same on both axes.
    let human = [(-6.0, 0.8), (6.0, 0.8)];
    let d = data(&sc, &human, &[]);
    let img = plot_trajectory(&d, 900, 500);
    let lay = Layout::new(&d, 900, 500);
    let (row, col) = runs(&img, &lay, 0.1, -0.1, srgb8([0.0, 0.0, 1.0]));
    assert!(row.abs_diff(col) <= 1, "box is {row} x {col} px");
    assert!(
        // Exact-colour pixels only: the anti-aliased edges take up to a pixel at each side.
        (row as f64 - lay.view.k).abs() <= 2.0,
        "box {row} px, scale {} px/m",
        lay.view.k
    );
}

#[test]
fn ticks_for_a_known_extent() {
    let sc = scene("");
    let robot = [(0.0, 0.0), (4.0, 0.0), (4.0, 2.0)];
    let d = data(&sc, &robot, &robot);
    let lay = Layout::new(&d, 800, 600);
    let step = lay.x_ticks[1].0 - lay.x_ticks[0].0;
    assert!(
        [0.5, 1.0, 2.0].iter().any(|s| (s - step).abs() < 1e-9),
        "step {step}"
    );
    let labels: Vec<&str> = lay.x_ticks.iter().map(|t| t.1.as_str()).collect();
    assert!(labels.contains(&"0") && labels.contains(&"4"), "{labels:?}");
    assert!(lay.y_ticks.iter().any(|t| t.1 == "2"), "{:?}", lay.y_ticks);
    // The label "4" is centred under the tick at x = 4, below the plot.
    let img = plot_trajectory(&d, 800, 600);
    let (px, _) = px_at(&lay, 4.0, 0.0);
    let band = (lay.plot.y1 as u32 + 2)..(lay.plot.y1 as u32 + 40);
    let cols: Vec<u32> = (px.saturating_sub(30)..px + 30)
        .filter(|&x| band.clone().any(|y| is_ink(img.get_pixel(x, y))))
        .filter(|&x| x != px)
        .collect();
    assert!(!cols.is_empty(), "no label under x = 4");
    let mid = (cols[0] + cols[cols.len() - 1]) as f64 / 2.0;
    assert!(
        (mid - px as f64).abs() <= 2.0,
        "label centred at {mid}, tick at {px}"
    );
    // Tick labels format with the decimals the step needs.
    assert_eq!(tick_label(3, 0.5), "1.5");
    assert_eq!(tick_label(-2, 0.5), "-1.0");
    assert_eq!(tick_label(0, 0.5), "0");
    assert_eq!(tick_label(3, 2e11), "6e11");
    assert_eq!(nice_step(0.7), 1.0);
    assert_eq!(nice_step(1.2), 2.0);
    assert_eq!(nice_step(3.0), 5.0);
    assert_eq!(nice_step(0.3), 0.5);
    assert_eq!(nearest_nice(1.4), 1.0);
    assert_eq!(nearest_nice(1.5), 2.0);
    assert_eq!(nearest_nice(3.0), 2.0);
    assert_eq!(nearest_nice(4.0), 5.0);
    assert_eq!(nearest_nice(8.0), 10.0);
}

#[test]
fn legend_holds_text_where_expected() {
    let sc = scene("");
    let human = [(0.0, 0.0), (3.0, 1.0)];
    let marks = [
        (1.0, 0.0, "Follow"),
        (2.0, 0.5, "Avoid"),
        (2.5, 0.5, "Follow"),
    ];
    let d = PlotData {
        state_changes: &marks,
        ..data(&sc, &human, &human)
    };
    let img = plot_trajectory(&d, 800, 600);
    let lay = Layout::new(&d, 800, 600);
    // person, robot, start, end, dummy point, then Follow and Avoid once each, in state order.
    assert_eq!(lay.rows.len(), 7);
    assert_eq!(lay.rows[5].1, "Follow");
    assert!(
        lay.legend.x0 >= lay.plot.x1,
        "legend outside the plot on a wide image"
    );
    let s = i64::from(lay.s);
    for (i, row) in lay.rows.iter().enumerate() {
        let y0 = lay.legend.y0 + 6 * s + i as i64 * (i64::from(GLYPH_H) * s + 3 * s);
        let x0 = lay.legend.x0 + 6 * s + 14 * s + 6 * s;
        let w = i64::from(font::text_width(&row.1, lay.s));
        let ink = (x0..x0 + w)
            .flat_map(|x| (y0..y0 + i64::from(CAP_H) * s).map(move |y| (x, y)))
            .filter(|&(x, y)| is_ink(img.get_pixel(x as u32, y as u32)))
            .count();
        assert!(ink > 10, "legend row {:?} has {ink} text pixels", row.1);
    }
    // The person's legend sample is a red line.
    let y = lay.legend.y0 + 6 * s + i64::from(CAP_H) * s / 2;
    let x = lay.legend.x0 + 6 * s + 7 * s;
    assert_eq!(*img.get_pixel(x as u32, y as u32), PERSON_COLOUR);
}

#[test]
fn narrow_images_put_the_legend_inside() {
    let sc = scene("");
    let human = [(0.0, 0.0), (3.0, 1.0)];
    let d = data(&sc, &human, &[]);
    let lay = Layout::new(&d, 200, 400);
    assert!(lay.legend.x1 <= lay.plot.x1 && lay.legend.x0 >= lay.plot.x0);
}

#[test]
fn degenerate_input_does_not_panic() {
    // Validation rejects a zero-length wall and NaN sizes; the plot must cope with them anyway.
    // (The far box is out of the coordinate bound since issue 14: it is moved after loading.)
    let mut sc = scene("Box(center: (1.0, 3.0)), Wall(from: (0.0, 0.0), to: (1.0, 0.0))");
    if let ObstacleDef::Box(b) = &mut sc.obstacles[0] {
        b.center[0] = 1e12;
    }
    let mut zero = sc.obstacles[1].clone();
    if let ObstacleDef::Wall(w) = &mut zero {
        w.to = w.from;
    }
    let mut nan_box = sc.obstacles[0].clone();
    if let ObstacleDef::Box(b) = &mut nan_box {
        b.size[0] = f64::NAN;
    }
    sc.obstacles.extend([zero, nan_box]);
    let nan = [
        (f64::NAN, 0.0),
        (1.0, f64::NAN),
        (f64::INFINITY, 2.0),
        (1.0, 1.0),
        (f64::NAN, f64::NAN),
    ];
    let huge = [
        (-1e300, -1e300),
        (1e300, 1e300),
        (f64::MAX, -f64::MAX),
        (0.0, 0.0),
    ];
    let far = [(1e15, 1e15), (1e15 + 1.0, 1e15), (1e17, 1e17)];
    let same = [(2.0, 2.0); 50];
    let marks = [
        (f64::NAN, 0.0, "Search"),
        (0.0, 0.0, ""),
        (1e300, 0.0, "Avoid"),
        (0.0, 1.0, "?x"),
    ];
    let cases: [&[(f64, f64)]; 6] = [&[], &[(1.0, 2.0)], &same, &nan, &huge, &far];
    for h in cases {
        for r in cases {
            let d = PlotData {
                dummy_points: h,
                state_changes: &marks,
                ..data(&sc, h, r)
            };
            for (w, ht) in [(640, 480), (1, 1), (0, 0), (9, 300), (3000, 40)] {
                let img = plot_trajectory(&d, w, ht);
                assert_eq!((img.width(), img.height()), (w, ht));
            }
        }
    }
    // The NaN-riddled path still draws its one good point as its start marker.
    let empty = scene("");
    let d = data(&empty, &nan, &[]);
    let img = plot_trajectory(&d, 640, 480);
    let lay = Layout::new(&d, 640, 480);
    let (px, py) = px_at(&lay, 1.0, 1.0);
    assert_eq!(*img.get_pixel(px, py), PERSON_COLOUR);
}

#[test]
fn the_view_fits_the_paths_not_the_floor() {
    let sc = scene("Box(center: (5.5, 5.5), size: (0.5, 0.5, 1.0)), Box(center: (1.5, 0.5))");
    let human = [(0.0, 0.0), (2.0, 1.0)];
    let d = data(&sc, &human, &[]);
    let lay = Layout::new(&d, 800, 600);
    let (x0, x1) = lay.view.x_range(&lay.plot);
    // Shows the near box (1.5, 0.5), not the far corner box at 5.5 nor the 12 m floor.
    assert!(x0 > -2.5 && x1 < 5.0, "x range {x0}..{x1}");
    let (y0, y1) = lay.view.y_range(&lay.plot);
    assert!(y0 > -3.0 && y1 < 4.5, "y range {y0}..{y1}");
    // Without paths, the obstacles; without those, the floor.
    let lay = Layout::new(&data(&sc, &[], &[]), 800, 600);
    assert!(lay.view.x_range(&lay.plot).1 > 5.75);
    let empty = scene("");
    let lay = Layout::new(&data(&empty, &[], &[]), 800, 600);
    assert!(lay.view.y_range(&lay.plot).1 >= 6.0);
}

#[test]
fn save_png_round_trips_and_names_the_path_on_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    let sc = scene("Box(center: (1.0, 1.0))");
    let human = [(0.0, 0.0), (2.0, 1.0)];
    let img = plot_trajectory(&data(&sc, &human, &human), 320, 240);
    let path = dir.path().join("trajectory.png");
    save_png(&img, &path).expect("save");
    let back = image::open(&path).expect("read back").to_rgb8();
    assert_eq!(back, img);
    // Only the PNG is left: the temporary file was renamed away.
    assert_eq!(std::fs::read_dir(dir.path()).expect("list").count(), 1);
    let bad = dir.path().join("no/such/folder/trajectory.png");
    let err = save_png(&img, &bad).expect_err("missing folder");
    assert!(
        err.to_string().contains("no/such/folder/trajectory.png"),
        "{err}"
    );
}

/// A synthetic run round the default scene's obstacles, written to the temp folder for a look:
/// `cargo test --release --lib render_example_png -- --ignored`.
#[test]
#[ignore = "writes an example PNG for a person to look at"]
fn render_example_png() {
    let sc = load_str(crate::scene::DEFAULT_SCENE, Path::new("default.ron")).expect("default");
    let way = [
        (1.8, 0.0),
        (4.5, 0.0),
        (7.0, 1.0),
        (7.0, 3.2),
        (1.0, 3.2),
        (0.0, 1.0),
    ];
    let mut human = Vec::new();
    for w in way.windows(2) {
        for i in 0..100 {
            let t = i as f64 / 100.0;
            human.push((
                w[0].0 + t * (w[1].0 - w[0].0),
                w[0].1 + t * (w[1].1 - w[0].1),
            ));
        }
    }
    // The robot trails by 60 samples, cut across the corners and swings out round a box.
    let robot: Vec<(f64, f64)> = (0..human.len())
        .map(|i| {
            let (x, y) = human[i.saturating_sub(60)];
            let wob = 0.25 * (i as f64 / 40.0).sin();
            if i < 60 {
                (x * i as f64 / 60.0, 0.0)
            } else {
                (x + 0.1 * wob, y - 0.2 + wob * 0.3)
            }
        })
        .collect();
    let dummy = [(4.4, 2.4), (6.2, -0.6)];
    let marks = [
        (0.0, 0.0, "Search"),
        (0.3, 0.0, "Follow"),
        (4.0, 2.2, "Avoid"),
        (4.5, 2.6, "Follow"),
        (6.0, -0.5, "Avoid"),
        (6.6, 0.4, "Reacquire"),
        (6.9, 1.0, "Follow"),
    ];
    let d = PlotData {
        scene: &sc,
        human: &human,
        robot: &robot,
        dummy_points: &dummy,
        state_changes: &marks,
        title: "default - synthetic run (0.8 m/s)",
    };
    let dir = std::env::temp_dir();
    for (w, h, name) in [
        (800, 600, "followbot_plot_example.png"),
        (400, 300, "followbot_plot_small.png"),
        (360, 480, "followbot_plot_narrow.png"),
    ] {
        let img = plot_trajectory(&d, w, h);
        save_png(&img, &dir.join(name)).expect("save");
    }
    let mut sheet = RgbImage::from_pixel(700, 120, Rgb([255, 255, 255]));
    let all: String = (' '..='~').chain(['°', '\u{2603}']).collect();
    let chars: Vec<char> = all.chars().collect();
    for (i, chunk) in chars.chunks(48).enumerate() {
        let line: String = chunk.iter().collect();
        font::draw_text(
            &mut sheet,
            4,
            4 + 30 * i as i64,
            &line,
            2,
            Rgb([0, 0, 0]),
            font::Dir::Right,
        );
    }
    save_png(&sheet, &dir.join("followbot_font_sheet.png")).expect("save");
}
