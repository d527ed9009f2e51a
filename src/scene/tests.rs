use super::*;

#[test]
fn default_scene_loads() {
    let s = Scene::load(None, &[]).unwrap();
    assert_eq!(s.world.atmosphere.constituents.len(), 2);
    assert_eq!(s.integrator.sampler(), DistanceSamplerKind::ShadowAware);
    assert!((s.star().direction().z - (-5.711f64).to_radians().sin()).abs() < 1e-12);
    assert!((s.star().angular_radius() - 4.65e-3).abs() < 1e-7);
}

#[test]
fn overrides_change_values_and_are_validated() {
    let s = Scene::load(None, &["star.elevation_deg=-12".into(), "render.sampler=nds".into()]).unwrap();
    assert_eq!(s.integrator.sampler(), DistanceSamplerKind::Nds);
    assert!((s.file.star.elevation_deg + 12.0).abs() < 1e-12);
    let e = Scene::load(None, &["star.elevation_deg=120".into()]).unwrap_err().0;
    assert!(
        e.contains("star.elevation_deg") && e.contains("120") && e.contains("-90 and 90"),
        "{e}"
    );
    let e = Scene::load(None, &["render.sampler=magic".into()]).unwrap_err().0;
    assert!(e.contains("magic") && e.contains("shadow-aware"), "{e}");
}

#[test]
fn bad_input_names_file_key_value_and_range() {
    let cases: [(&str, &[&str]); 7] = [
        (
            "planet.radius_m=-5.0",
            &["planet.radius_m", "-5", "between 1000 m and 1e10 m"],
        ),
        (
            "camera.altitude_m=-10.0",
            &["camera.altitude_m", "-10", "above the ground"],
        ),
        ("render.spp=0", &["render.spp", "0", "1 to 2^24"]),
        ("camera.width=0", &["camera.width", "1 to 65536"]),
        ("planet.colour=3", &["unknown field", "colour"]),
        ("star.elevation_deg=\"low\"", &["elevation_deg", "invalid type"]),
        (
            "atmosphere.constituent.0.density.scale_height_m=-1",
            &["scale_height_m", "-1", "positive"],
        ),
    ];
    for (set, wants) in cases {
        let e = Scene::from_str("scene.toml", DEFAULT_SCENE, &[set.to_string()])
            .unwrap_err()
            .0;
        assert!(e.starts_with("scene.toml:"), "{e}");
        for w in wants {
            assert!(e.contains(w), "{set}: message {e:?} lacks {w:?}");
        }
    }
    // The same checks apply to the file's own text.
    let text = DEFAULT_SCENE.replace("[planet]\n", "[planet]\nmoons = 1\n");
    let e = Scene::from_str("bad.toml", &text, &[]).unwrap_err().0;
    assert!(e.starts_with("bad.toml:") && e.contains("moons"), "{e}");
}

#[test]
fn ms_estimator_reaches_the_integrator_and_is_validated() {
    let multiple = |extra: &[&str]| {
        let mut o = vec!["render.integrator=multiple".to_string()];
        o.extend(extra.iter().map(|s| s.to_string()));
        Scene::load(None, &o)
    };
    let star = |s: &Scene| match &s.integrator {
        Integrator::Multiple(m) => m.star_directed,
        Integrator::Single(_) => panic!("single"),
    };
    assert_eq!(star(&multiple(&[]).unwrap()), None);
    assert_eq!(star(&multiple(&["render.ms_estimator=baseline"]).unwrap()), None);
    let s = multiple(&[
        "render.ms_estimator=star-directed",
        "render.star_directed_fraction=0.4",
        "render.star_directed_g=0.8",
    ])
    .unwrap();
    assert_eq!(star(&s), Some(StarLobe { fraction: 0.4, g: 0.8 }));
    assert_eq!(
        star(&multiple(&["render.ms_estimator=star-directed"]).unwrap()),
        Some(StarLobe { fraction: 0.3, g: 0.9 })
    );
    // Not physical content: references are shared with the baseline.
    assert_eq!(s.reference_key(), multiple(&[]).unwrap().reference_key());
    let e = multiple(&["render.ms_estimator=guide"]).unwrap_err().0;
    assert!(
        e.contains("guide") && e.contains("star-directed") && e.contains("twilight"),
        "{e}"
    );
    // The guide: its share and grid reach the integrator; the twilight mixture has both.
    let guide = |s: &Scene| match &s.integrator {
        Integrator::Multiple(m) => m
            .guide
            .as_ref()
            .map(|g| (g.fraction, g.max_depth, g.table.resolution())),
        Integrator::Single(_) => panic!("single"),
    };
    let small = "render.guide_resolution=[4, 6, 8, 3]";
    let g = multiple(&[
        "render.ms_estimator=guided",
        "render.guide_fraction=0.6",
        "render.guide_max_depth=5",
        small,
    ])
    .unwrap();
    let res = crate::guide::GuideResolution {
        altitudes: 4,
        star_angles: 6,
        cosines: 8,
        azimuths: 3,
    };
    assert_eq!((guide(&g), star(&g)), (Some((0.6, 5, res)), None));
    let t = multiple(&["render.ms_estimator=twilight", small]).unwrap();
    assert_eq!(
        (guide(&t), star(&t)),
        (Some((0.5, 2, res)), Some(StarLobe { fraction: 0.3, g: 0.9 }))
    );
    assert_eq!(guide(&multiple(&["render.ms_estimator=star-directed"]).unwrap()), None);
    assert_eq!(g.reference_key(), multiple(&[]).unwrap().reference_key());
    // A rebuilt scene (another seed) shares the table instead of building it again.
    let same = |a: &Scene, b: &Scene| match (&a.integrator, &b.integrator) {
        (Integrator::Multiple(x), Integrator::Multiple(y)) => {
            std::sync::Arc::ptr_eq(&x.guide.as_ref().unwrap().table, &y.guide.as_ref().unwrap().table)
        }
        _ => false,
    };
    assert!(same(&g, &g.with_seed_and_spp(9, 4)));
    for (set, key, allowed) in [
        ("render.guide_fraction=1.0", "render.guide_fraction", "[0, 1)"),
        (
            "render.guide_resolution=[1, 6, 8, 3]",
            "render.guide_resolution",
            "2–128",
        ),
        (
            "render.guide_resolution=[4, 6, 7, 3]",
            "render.guide_resolution",
            "even",
        ),
        (
            "render.guide_resolution=[4, 6, 8, 0]",
            "render.guide_resolution",
            "1–128",
        ),
    ] {
        let e = multiple(&["render.ms_estimator=guided", set]).unwrap_err().0;
        assert!(e.contains(key) && e.contains(allowed), "{set}: {e}");
    }
    let e = multiple(&["render.ms_estimator=twilight", "render.guide_fraction=0.8", small])
        .unwrap_err()
        .0;
    assert!(e.contains("render.guide_fraction") && e.contains("below 0.7"), "{e}");
    for (set, key) in [
        ("render.star_directed_fraction=1.0", "render.star_directed_fraction"),
        ("render.star_directed_fraction=-0.1", "render.star_directed_fraction"),
        ("render.star_directed_g=1.0", "render.star_directed_g"),
        ("render.star_directed_g=-0.5", "render.star_directed_g"),
    ] {
        let e = multiple(&[set]).unwrap_err().0;
        assert!(e.contains(key) && e.contains("[0, 1)"), "{set}: {e}");
    }
}
