//! Properties of terrain files and profiles: any edited file is read to a profile or an
//! error with a message (never a panic), and the queries agree with each other on random
//! profiles.

use atv_terrain::{Ground, Point, Profile, RawTerrain, load};
use proptest::prelude::*;

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|text| text.parse().ok())
        .unwrap_or(256);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

const WALL: &str = include_str!("../../../fixtures/terrain/wall-400.json");

/// A random valid profile: x steps of 0 (a face, never twice running) to 800 mm, z within
/// ±600 mm.
fn profiles() -> impl Strategy<Value = Profile> {
    prop::collection::vec((0u8..4, -600.0f64..600.0), 2..12).prop_map(|steps| {
        let mut points = vec![[0.0, 0.0]];
        let mut face = false;
        for (kind, z) in steps {
            let [x, last_z] = points[points.len() - 1];
            let vertical = kind == 0 && !face;
            let dx = if vertical {
                0.0
            } else {
                50.0 + 250.0 * f64::from(kind)
            };
            let z = if vertical && (z - last_z).abs() < 1.0 {
                last_z + 10.0
            } else {
                z
            };
            face = vertical;
            points.push([x + dx, z]);
        }
        Profile::try_from(&RawTerrain {
            name: "random".to_string(),
            points_mm: points,
        })
        .expect("a valid random profile")
    })
}

proptest! {
    #![proptest_config(config())]

    /// The fixture with one character inserted: a profile or an error with a message.
    #[test]
    fn edited_files_never_panic(
        at in 0usize..200,
        ch in prop::sample::select(vec!['[', ']', ',', '"', '-', '1', 'e', '9', ' ', '{', '}', '.']),
    ) {
        let at = at.min(WALL.len());
        let mut text = WALL.to_string();
        if text.is_char_boundary(at) {
            text.insert(at, ch);
        }
        match load(&text) {
            Ok(profile) => prop_assert!(profile.points().len() >= 2),
            Err(error) => prop_assert!(!error.to_string().is_empty()),
        }
    }

    /// A circle resting at D_R(x) touches the ground and does not cut into it: its
    /// nearest ground point is R away (to round-off).
    #[test]
    fn a_circle_at_the_centre_height_touches(
        profile in profiles(),
        x in -0.5f64..4.0,
        radius in 0.01f64..0.3,
    ) {
        let centre = Point::new(x, profile.centre_height(x, radius));
        let near = profile.nearest(centre);
        prop_assert!(
            (near.distance - radius).abs() < 1e-9,
            "distance {} radius {}", near.distance, radius
        );
    }

    /// A level stretch's centre height is the dilated height at every x in it.
    #[test]
    fn level_stretches_are_level(profile in profiles(), x in -0.5f64..4.0, width in 0.0f64..0.5) {
        let radius = 0.108;
        if let Some(level) = profile.level_centre_height(x, x + width, radius) {
            for t in [0.0, 0.25, 0.5, 1.0] {
                let at = profile.centre_height(x + t * width, radius);
                prop_assert!((at - level).abs() < 1e-12, "{at} vs {level}");
            }
        }
    }
}
