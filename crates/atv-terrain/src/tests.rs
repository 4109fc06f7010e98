// Shorthand files hold exact values (sums of whole millimetres): compared exactly.
#![allow(clippy::float_cmp)]

use approx::assert_relative_eq;

use super::*;

fn profile(points_mm: &[[f64; 2]]) -> Profile {
    Profile::try_from(&RawTerrain {
        name: "test".to_string(),
        points_mm: points_mm.to_vec(),
    })
    .expect("a valid test profile")
}

/// A trench 300 mm deep from 1 m to 1.6 m.
fn trench_300() -> Profile {
    profile(&[
        [0.0, 0.0],
        [1000.0, 0.0],
        [1000.0, -300.0],
        [1600.0, -300.0],
        [1600.0, 0.0],
    ])
}

fn problems(text: &str) -> Vec<String> {
    match load(text) {
        Err(TerrainError::Invalid(errors)) => {
            errors.problems().iter().map(ToString::to_string).collect()
        }
        other => panic!("expected validation problems, got {other:?}"),
    }
}

#[test]
fn every_problem_is_listed_with_its_path() {
    let found = problems(
        r#"{"name": "bad\tname", "points_mm": [[0, 0], [500, 0], [400, 10], [400, 10], [400, 20], [1e9, 0]]}"#,
    );
    assert_eq!(
        found,
        [
            "name = \"bad\\tname\": must not contain control characters (tabs, newlines, escapes)",
            "points_mm[5][0] = 1000000000: must be within ±10000000 mm",
        ]
    );
    let found = problems(
        r#"{"name": "t", "points_mm": [[0, 0], [500, 0], [400, 10], [400, 10], [400, 20], [400, 30]]}"#,
    );
    assert_eq!(
        found,
        [
            "points_mm[2][0] = 400: must be ≥ points_mm[1][0] (500): points go left to right",
            "points_mm[3] = [400, 10]: must differ from points_mm[2]: a repeated point",
            "points_mm[4][0] = 400: at most two consecutive points may share an x (one vertical face); points_mm[2] to [4] do",
            "points_mm[5][0] = 400: at most two consecutive points may share an x (one vertical face); points_mm[3] to [5] do",
        ]
    );
    assert_eq!(
        problems(r#"{"name": "t", "points_mm": [[0, 0]]}"#),
        ["points_mm = 1 point(s): must have at least 2 points [x, z]"]
    );
    let message = load(r#"{"name": "t", "points_mm": [[0, 0]]}"#)
        .unwrap_err()
        .to_string();
    assert!(message.starts_with("1 problem in the terrain"), "{message}");
}

#[test]
fn files_are_read_like_vehicle_files() {
    // A byte-order mark is skipped.
    let step = load("\u{feff}{\"name\": \"kerb\", \"points_mm\": [[0, 0], [500, 0], [500, 150]]}")
        .unwrap();
    assert_eq!(step.name(), "kerb");
    assert_relative_eq!(step.points()[2].y, 0.15);
    // Schema errors name the field; syntax errors the line and column.
    let unknown = load(r#"{"name": "t", "points_mm": [[0, 0], [1, 0]], "height_mm": 3}"#)
        .unwrap_err()
        .to_string();
    assert!(unknown.contains("height_mm"), "{unknown}");
    let short = load(r#"{"name": "t", "points_mm": [[0, 0], [1]]}"#)
        .unwrap_err()
        .to_string();
    assert!(short.starts_with("points_mm[1]"), "{short}");
    let syntax = load("{\"name\": \"t\",\n \"points_mm\": [[0, 0],").unwrap_err();
    assert!(matches!(
        syntax,
        TerrainError::Parse(VehicleError::Syntax { line: 2, .. })
    ));
    let trailing = load(r#"{"name": "t", "points_mm": [[0, 0], [1, 0]]} x"#)
        .unwrap_err()
        .to_string();
    assert!(trailing.contains("after the terrain object"), "{trailing}");
    let array = load(r#"["t", [[0, 0], [1, 0]]]"#).unwrap_err().to_string();
    assert!(array.contains("found an array"), "{array}");
}

#[test]
fn fixtures_load() {
    for text in [
        include_str!("../../../fixtures/terrain/flat.json"),
        include_str!("../../../fixtures/terrain/raised-flat.json"),
        include_str!("../../../fixtures/terrain/wall-400.json"),
        include_str!("../../../fixtures/terrain/trench-300.json"),
        include_str!("../../../fixtures/terrain/stairs.json"),
        include_str!("../../../fixtures/terrain/slope-15.json"),
    ] {
        load(text).unwrap();
    }
}

#[test]
fn height_at_follows_the_polyline_and_tops_of_faces() {
    let wall = profile(&[
        [0.0, 0.0],
        [1000.0, 0.0],
        [1000.0, 400.0],
        [1500.0, 400.0],
        [1500.0, 0.0],
    ]);
    assert_relative_eq!(wall.height_at(-5.0), 0.0);
    assert_relative_eq!(wall.height_at(0.999), 0.0);
    assert_relative_eq!(wall.height_at(1.0), 0.4);
    assert_relative_eq!(wall.height_at(1.2), 0.4);
    assert_relative_eq!(wall.height_at(1.5), 0.4);
    assert_relative_eq!(wall.height_at(1.5001), 0.0);
    assert_relative_eq!(wall.height_at(9.0), 0.0);
    let ramp = profile(&[[0.0, 0.0], [1000.0, 500.0]]);
    assert_relative_eq!(ramp.height_at(0.4), 0.2);
    assert_relative_eq!(ramp.height_at(2.0), 0.5);
    let faces: Vec<Face> = wall.vertical_faces().collect();
    assert_eq!(faces.len(), 2);
    assert!(faces[0].rising && !faces[1].rising);
    assert_relative_eq!(faces[1].x, 1.5);
    assert_relative_eq!(faces[1].top, 0.4);
    assert_eq!(wall.segments().count(), 4);
}

#[test]
fn centre_height_is_the_profile_dilated_by_the_circle() {
    let r = 0.108;
    // Flat ground: exactly r (bit for bit, as the flat-ground model has it), and raised
    // ground h + r.
    let flat = profile(&[[0.0, 0.0], [1000.0, 0.0]]);
    for x in [-1.0, 0.0, 0.3, 1.0, 7.0] {
        assert_eq!(flat.centre_height(x, r).to_bits(), r.to_bits());
        assert_eq!(Flat::LEVEL.centre_height(x, r).to_bits(), r.to_bits());
    }
    let raised = profile(&[[0.0, 250.0], [1000.0, 250.0]]);
    assert_relative_eq!(raised.centre_height(0.4, r), 0.25 + r, epsilon = 1e-15);
    // A step up of 200 mm at 1 m: resting on the corner within r of it.
    let step = profile(&[[0.0, 0.0], [1000.0, 0.0], [1000.0, 200.0]]);
    assert_relative_eq!(step.centre_height(0.5, r), r);
    assert_relative_eq!(
        step.centre_height(0.95, r),
        0.2 + (r * r - 0.05 * 0.05).sqrt(),
        epsilon = 1e-15
    );
    assert_relative_eq!(step.centre_height(1.0, r), 0.2 + r);
    assert_relative_eq!(step.centre_height(1.3, r), 0.2 + r);
    // On a 30° slope the centre is r / cos 30° above the surface under it.
    let slope = profile(&[
        [0.0, 0.0],
        [1000.0, 0.0],
        [2000.0, 1000.0 * 30f64.to_radians().tan()],
    ]);
    let x = 1.4;
    let surface = 0.4 * 30f64.to_radians().tan();
    assert_relative_eq!(
        slope.centre_height(x, r),
        surface + r / 30f64.to_radians().cos(),
        epsilon = 1e-15
    );
    // At the foot of the slope the circle already touches the slope line (its tangent
    // point u = x + r sin α lies on the slope): r / cos α, above the level ground's r.
    assert_relative_eq!(
        slope.centre_height(1.0, r),
        r / 30f64.to_radians().cos(),
        epsilon = 1e-15
    );
}

#[test]
fn the_centre_height_slope_is_its_derivative() {
    let r = 0.108;
    let step = profile(&[[0.0, 0.0], [1000.0, 0.0], [1000.0, 200.0]]);
    let ramp = profile(&[[0.0, 0.0], [1000.0, 0.0], [2000.0, 500.0]]);
    let trench = trench_300();
    for ground in [&step, &ramp, &trench] {
        for x in [0.3, 0.93, 0.95, 1.05, 1.3, 1.55, 1.64, 1.7, 2.5] {
            let (height, slope) = ground.centre_height_and_slope(x, r);
            // The same bits as the height alone.
            assert_eq!(height.to_bits(), ground.centre_height(x, r).to_bits());
            let h = 1e-7;
            let difference =
                (ground.centre_height(x + h, r) - ground.centre_height(x - h, r)) / (2.0 * h);
            assert_relative_eq!(slope, difference, epsilon = 1e-6, max_relative = 1e-6);
        }
    }
    // Level: 0; the ramp: its rise over run; about the step's corner the circle's slope.
    assert_eq!(step.centre_height_and_slope(0.5, r).1, 0.0);
    assert_eq!(ramp.centre_height_and_slope(1.5, r).1, 0.5);
    let dx: f64 = 0.05;
    assert_relative_eq!(
        step.centre_height_and_slope(1.0 - dx, r).1,
        dx / (r * r - dx * dx).sqrt(),
        max_relative = 1e-12
    );
    assert_eq!(Flat::LEVEL.centre_height_and_slope(3.0, r), (r, 0.0));
}

#[test]
fn level_stretches_are_told_from_edges() {
    let r = 0.108;
    let trench = trench_300();
    assert_eq!(trench.level_centre_height(0.2, 0.5, r), Some(r));
    assert_eq!(trench.level_centre_height(0.2, 0.95, r), None);
    let bottom = trench.level_centre_height(1.2, 1.4, r).unwrap();
    assert_relative_eq!(bottom, -0.3 + r, epsilon = 1e-15);
    assert_eq!(trench.level_centre_height(1.2, 1.5, r), None);
    assert_eq!(trench.level_centre_height(1.8, 9.0, r), Some(r));
    assert_eq!(Flat::LEVEL.level_centre_height(-1.0, 1.0, r), Some(r));
}

#[test]
fn nearest_points_and_penetration() {
    let wall = profile(&[
        [0.0, 0.0],
        [1000.0, 0.0],
        [1000.0, 400.0],
        [1500.0, 400.0],
        [1500.0, 0.0],
    ]);
    // Above and in front of the top corner: nearest is the corner, normal along the offset.
    let near = wall.nearest(Point::new(0.97, 0.44));
    assert_relative_eq!(near.point.x, 1.0);
    assert_relative_eq!(near.point.y, 0.4);
    assert_relative_eq!(near.distance, 0.05, epsilon = 1e-15);
    assert_relative_eq!(near.normal.x, -0.6, epsilon = 1e-12);
    assert_relative_eq!(near.normal.y, 0.8, epsilon = 1e-12);
    assert_relative_eq!(near.penetration(0.108), 0.058, epsilon = 1e-15);
    // Facing the wall: nearest is on the face, normal pointing back (−x).
    let near = wall.nearest(Point::new(0.9, 0.2));
    assert_relative_eq!(near.distance, 0.1, epsilon = 1e-15);
    assert_relative_eq!(near.normal.x, -1.0);
    // Inside the wall: negative distance, normal out of the ground.
    let near = wall.nearest(Point::new(1.2, 0.35));
    assert_relative_eq!(near.distance, -0.05, epsilon = 1e-15);
    assert_relative_eq!(near.normal.y, 1.0);
    // Beyond the ends, the flat continuation.
    let near = wall.nearest(Point::new(-3.0, 0.2));
    assert_relative_eq!(near.point.x, -3.0);
    assert_relative_eq!(near.distance, 0.2);
    // A shifted ground moves every answer along x.
    let shifted = Shifted {
        ground: &wall,
        offset: 0.25,
    };
    assert_relative_eq!(shifted.height_at(1.3), 0.4);
    assert_relative_eq!(shifted.height_at(1.2), 0.0);
    assert_relative_eq!(shifted.nearest(Point::new(1.22, 0.44)).point.x, 1.25);
}

#[test]
fn shorthands_make_the_obstacles() {
    let file = |obstacle: Obstacle| obstacle.terrain(DEFAULT_AT_MM).unwrap().points_mm;
    assert_eq!(
        file(Obstacle::StepUp { height_mm: 200.0 }),
        [[0.0, 0.0], [1000.0, 0.0], [1000.0, 200.0]]
    );
    assert_eq!(
        file(Obstacle::StepDown { height_mm: 150.0 }),
        [[0.0, 0.0], [1000.0, 0.0], [1000.0, -150.0]]
    );
    assert_eq!(
        file(Obstacle::Wall {
            height_mm: 400.0,
            width_mm: 500.0
        }),
        [
            [0.0, 0.0],
            [1000.0, 0.0],
            [1000.0, 400.0],
            [1500.0, 400.0],
            [1500.0, 0.0]
        ]
    );
    assert_eq!(
        file(Obstacle::Trench {
            width_mm: 300.0,
            depth_mm: 250.0
        }),
        [
            [0.0, 0.0],
            [1000.0, 0.0],
            [1000.0, -250.0],
            [1300.0, -250.0],
            [1300.0, 0.0]
        ]
    );
    assert_eq!(
        file(Obstacle::Stairs {
            rise_mm: 170.0,
            run_mm: 290.0,
            count: 2
        }),
        [
            [0.0, 0.0],
            [1000.0, 0.0],
            [1000.0, 170.0],
            [1290.0, 170.0],
            [1290.0, 340.0]
        ]
    );
    let slope = file(Obstacle::Slope {
        angle_deg: 30.0,
        length_mm: 1000.0,
    });
    assert_relative_eq!(slope[2][0], 1000.0 + 866.025_403_784_438_6, epsilon = 1e-9);
    assert_relative_eq!(slope[2][1], 500.0, epsilon = 1e-9);
    // Starting at once: no leading flat point.
    assert_eq!(
        Obstacle::StepUp { height_mm: 200.0 }
            .terrain(0.0)
            .unwrap()
            .points_mm,
        [[0.0, 0.0], [0.0, 200.0]]
    );
    // Every one is a valid profile.
    for obstacle in [
        Obstacle::StepUp { height_mm: 1.0 },
        Obstacle::Stairs {
            rise_mm: 170.0,
            run_mm: 290.0,
            count: 12,
        },
        Obstacle::Slope {
            angle_deg: -20.0,
            length_mm: 3000.0,
        },
    ] {
        Profile::try_from(&obstacle.terrain(0.0).unwrap()).unwrap();
    }
}

#[test]
fn shorthand_sizes_are_checked() {
    let problems = |obstacle: Obstacle, at_mm: f64| -> Vec<String> {
        obstacle
            .terrain(at_mm)
            .unwrap_err()
            .problems()
            .iter()
            .map(ToString::to_string)
            .collect()
    };
    assert_eq!(
        problems(
            Obstacle::Wall {
                height_mm: -4.0,
                width_mm: f64::NAN
            },
            -1.0
        ),
        [
            "height_mm = -4: must be > 0",
            "width_mm = NaN: must be a finite number",
            "at_mm = -1: must be in [0, 100000] mm"
        ]
    );
    assert_eq!(
        problems(
            Obstacle::Stairs {
                rise_mm: 100.0,
                run_mm: 200.0,
                count: 0
            },
            0.0
        ),
        ["count = 0: must be between 1 and 1000"]
    );
    assert_eq!(
        problems(
            Obstacle::Slope {
                angle_deg: 90.0,
                length_mm: 1e6
            },
            0.0
        ),
        [
            "length_mm = 1000000: must be ≤ 100000 mm",
            "angle_deg = 90: must be a number in (-90, 90) degrees, not 0 (negative: downhill)"
        ]
    );
}

#[test]
fn uniform_grounds_are_told_apart() {
    assert_eq!(Flat::LEVEL.uniform_height(), Some(0.0));
    let raised = load(include_str!("../../../fixtures/terrain/raised-flat.json")).unwrap();
    assert_eq!(raised.uniform_height(), Some(0.25));
    let wall = load(include_str!("../../../fixtures/terrain/wall-400.json")).unwrap();
    assert_eq!(wall.uniform_height(), None);
    let shifted = Shifted {
        ground: &raised,
        offset: 3.0,
    };
    assert_eq!(shifted.uniform_height(), Some(0.25));
    assert_eq!(wall.vertices_between(0.5, 1.2), [1.0, 1.1]);
    assert_eq!(
        Shifted {
            ground: &wall,
            offset: 1.0
        }
        .vertices_between(1.5, 2.2),
        [2.0, 2.1]
    );
}

#[test]
fn an_obstacle_smaller_than_a_millimetre_is_refused_by_name() {
    let trench = crate::Obstacle::Trench {
        width_mm: 1e-300,
        depth_mm: 100.0,
    };
    let error = trench.terrain(1000.0).expect_err("too narrow");
    assert!(
        error
            .to_string()
            .contains("width_mm = 1e-300: must be ≥ 1 mm"),
        "{error}"
    );
}
