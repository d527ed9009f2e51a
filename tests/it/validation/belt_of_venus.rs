//! Earth's shadow and the Belt of Venus in `scenes/belt-of-venus.toml` (Sun at −2°): going up
//! the anti-solar vertical, the red/blue radiance ratio falls to a minimum in the dark segment
//! (the planet's shadow on the air, lit only by the bluish multiply scattered skylight), rises
//! to a maximum in the antitwilight arch (air lit by sunlight reddened on its grazing path),
//! then falls into the blue sky above. Radiances at 650 and 450 nm by the scene's own
//! estimator; each comparison at 4σ of the ratio's standard error (delta method).

use dusk::scene::Scene;

fn ratio(scene: &Scene, elevation: f64, n: u64) -> (f64, f64) {
    let r = dusk::probe::probe(scene, elevation, 180.0, 650.0, n);
    let b = dusk::probe::probe(scene, elevation, 180.0, 450.0, n);
    let q = r.radiance / b.radiance;
    let se = q * ((r.stderr / r.radiance).powi(2) + (b.stderr / b.radiance).powi(2)).sqrt();
    (q, se)
}

#[test]
fn the_dark_segment_lies_below_the_pink_arch() {
    let scene = Scene::load(Some(std::path::Path::new("scenes/belt-of-venus.toml")), &[]).unwrap();
    assert!((scene.star_elevation_deg() + 2.0).abs() < 1e-9);
    let n = 1 << 16;
    let profile: Vec<(f64, (f64, f64))> = [1.0, 2.5, 5.0, 8.0, 11.0, 16.0, 24.0]
        .into_iter()
        .map(|e| (e, ratio(&scene, e, n)))
        .collect();
    for (e, (q, se)) in &profile {
        eprintln!("anti-solar elevation {e:>4}°: red/blue {q:.4} ± {se:.4}");
    }
    let (lo, hi) = profile.iter().enumerate().fold((0, 0), |(lo, hi), (i, p)| {
        (
            if p.1.0 < profile[lo].1.0 { i } else { lo },
            if p.1.0 > profile[hi].1.0 { i } else { hi },
        )
    });
    // The minimum (shadow) below the maximum (arch), the maximum not at the top of the profile.
    assert!(
        lo < hi && hi < profile.len() - 1,
        "min at {lo}, max at {hi}: {profile:?}"
    );
    let sig = |a: (f64, f64), b: (f64, f64)| (b.0 - a.0) / (a.1 * a.1 + b.1 * b.1).sqrt();
    let (min, max, top) = (profile[lo].1, profile[hi].1, profile[profile.len() - 1].1);
    assert!(sig(min, max) > 4.0, "arch {max:?} not redder than shadow {min:?}");
    assert!(
        sig(top, max) > 4.0,
        "arch {max:?} not redder than the sky above {top:?}"
    );
    // And the contrast is large, as in photographs: the arch at least 30 % redder.
    assert!(max.0 > 1.3 * min.0, "{max:?} vs {min:?}");
}
