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
        ("planet.radius_m=-5.0", &["planet.radius_m", "-5", "positive"]),
        (
            "camera.altitude_m=-10.0",
            &["camera.altitude_m", "-10", "above the ground"],
        ),
        ("render.spp=0", &["render.spp", "0", "at least 1"]),
        ("camera.width=0", &["camera.width", "at least 1"]),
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
